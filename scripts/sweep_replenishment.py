#!/usr/bin/env python3
"""The replenishment threshold tau and segment horizon against ALE, TE and replenishments per metre.

Usage: scripts/sweep_replenishment.py [--method ts] [--taus 5 10 20] [--horizons none 2]
                                      [--templates LRU] [--seeds 1] [--jobs 2]
                                      [--scenario-text YAML] [--out out/sweep_replenishment]

Every (tau, horizon, template, seed) is one trial in its own worker process;
results.csv and table.md (means over templates and seeds) go into --out.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from ts_drake.bench.executors import run_trials
from ts_drake.bench.store import BenchError
from ts_drake.bench.trials import Trial

ROOT = Path(__file__).resolve().parents[1]

FIELDS = ("tau", "horizon_s", "trajectory", "seed", "ale_cm", "te_cm", "acs", "replenishments",
          "replenishments_per_m", "nf_min", "nf_mean", "servo_distance_m", "length_m", "failed", "failure_reason")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="ts")
    parser.add_argument("--taus", type=int, nargs="+", default=[5, 10, 20])
    parser.add_argument("--horizons", nargs="+", default=["none", "2"], help="seconds, or none (whole trajectory)")
    parser.add_argument("--templates", nargs="+", default=["LRU"])
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--scenario-text", default="", help="YAML layered over every trial's scenario")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "sweep_replenishment")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    combos = [(tau, None if h == "none" else float(h)) for tau in args.taus for h in args.horizons]
    trials, keys = [], []
    for tau, horizon in combos:
        text = f"{{replenishment: {{threshold: {tau}, horizon_s: {'null' if horizon is None else horizon}}}}}"
        for name in args.templates:
            for seed in range(args.seeds):
                trials.append(Trial(args.method, name, seed, (text, args.scenario_text)))
                keys.append((tau, horizon))
    rows = []
    for key, row in zip(keys, run_trials(trials, args.jobs)):
        rows.append({"tau": key[0], "horizon_s": key[1] if key[1] is not None else "none", **row})
    with open(args.out / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    lines = [f"{args.method} on {', '.join(args.templates)}, seeds 0-{args.seeds - 1}"
             f"{'; ' + args.scenario_text if args.scenario_text else ''}; means.", "",
             "| tau | horizon s | ALE cm | TE cm | ACS | replenishments per m | nF min | failed |",
             "|---|---|---|---|---|---|---|---|"]
    for tau, horizon in combos:
        mine = [r for r in rows if r["tau"] == tau and r["horizon_s"] == (horizon if horizon is not None else "none")]
        lines.append(f"| {tau} | {horizon if horizon is not None else 'whole'} | "
                     f"{np.mean([r['ale_cm'] for r in mine]):.2f} | {np.mean([r['te_cm'] for r in mine]):.2f} | "
                     f"{np.mean([r['acs'] for r in mine]):.3f} | "
                     f"{np.mean([r['replenishments_per_m'] for r in mine]):.2f} | "
                     f"{min(r['nf_min'] for r in mine)} | {sum(r['failed'] for r in mine)} of {len(mine)} |")
    text = "\n".join(lines) + "\n"
    (args.out / "table.md").write_text(text)
    print(text)


if __name__ == "__main__":
    try:
        main()
    except BenchError as e:  # a crashed trial: one line, exit status 2
        sys.exit(f"{Path(__file__).name}: error: {e}")
