#!/usr/bin/env python3
"""The power analysis behind docs/analysis_plan.md: for each paired claim, the spread of its (template, seed)
differences in a protocol run, the seeds per template that detect a given difference, and the difference that
a given number of seeds detects.

Usage: analysis/power.py [RESULTS_CSV] [--alpha 0.005] [--power 0.8] [--seeds 10]

The test is the plan's primary one, a two-sided paired t-test over templates x seeds pairs, at --alpha (Holm's
strictest level in a family of ten: 0.05 / 10); the power is the noncentral t's. The differences' standard
deviation is taken within templates (each template's mean difference removed), as the pairs are.
"""

import argparse
from pathlib import Path

import numpy as np
from scipy import optimize, stats

from ts_drake.bench.protocol import templates_of
from ts_drake.bench.rows import completed
from ts_drake.bench.store import read_csv

ROOT = Path(__file__).resolve().parents[1]
CLAIMS = (("ts", "slam"), ("ts_po", "ts"), ("ts", "po"), ("ts_po", "po"), ("ts_plus", "ts"))
SMALLEST = {"short": 0.1, "long": 0.5}  # cm of ALE: the smallest difference worth reporting (the plan says why)


def read_ale(path):
    """{(template, method, seed): ALE cm} of the completed trials."""
    return {(r["trajectory"], r["method"], int(r["seed"])): r["ale_cm"] for r in completed(read_csv(Path(path)))}


def within_template_sd(ale, templates, a, b):
    """(pairs, mean difference, the standard deviation of a - b within templates)."""
    residuals, mean = [], []
    for t in templates:
        d = [ale[t, a, s] - ale[t, b, s] for (tt, m, s) in ale if tt == t and m == a and (t, b, s) in ale]
        residuals += list(np.asarray(d) - np.mean(d))
        mean += d
    dof = len(residuals) - len(templates)
    return len(mean), float(np.mean(mean)), float(np.sqrt(np.sum(np.square(residuals)) / dof))


def power(n, effect, alpha):
    """Power of the two-sided paired t-test of n pairs for a standardised effect (difference / sd)."""
    t = stats.t.ppf(1 - alpha / 2, n - 1)
    nc = effect * np.sqrt(n)
    # The far tail is negligible where scipy's noncentral t cannot evaluate it (it returns NaN there).
    return stats.nct.sf(t, n - 1, nc) + np.nan_to_num(stats.nct.cdf(-t, n - 1, nc))


def pairs_needed(effect, alpha, target):
    n = 3
    while power(n, effect, alpha) < target:
        n += 1
    return n


def detectable(n, sd, alpha, target):
    """The smallest difference n pairs detect with the target power."""
    return optimize.brentq(lambda d: power(n, d / sd, alpha) - target, 1e-6, 10 * sd / np.sqrt(n))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="?",
                        default=str(ROOT / "docs" / "results" / "protocol_timing" / "results.csv"))
    parser.add_argument("--alpha", type=float, default=0.005, help="the test's level (default: 0.05 / 10)")
    parser.add_argument("--power", type=float, default=0.8)
    parser.add_argument("--seeds", type=int, default=10, help="seeds per template for the detectable difference")
    args = parser.parse_args()
    ale = read_ale(args.results)
    print(f"| suite | claim | pairs now | mean difference cm | sd within templates cm | smallest worth reporting cm "
          f"| seeds per template for it | detectable with {args.seeds} seeds cm |")
    print("|---|---|---|---|---|---|---|---|")
    for suite in ("short", "long"):
        templates = templates_of(suite)
        for a, b in CLAIMS:
            n, mean, sd = within_template_sd(ale, templates, a, b)
            delta = SMALLEST[suite]
            seeds = int(np.ceil(pairs_needed(delta / sd, args.alpha, args.power) / len(templates)))
            print(f"| {suite} | {a} - {b} | {n} | {mean:+.3f} | {sd:.3f} | {delta:g} | {seeds} | "
                  f"{detectable(args.seeds * len(templates), sd, args.alpha, args.power):.2f} |")


if __name__ == "__main__":
    main()
