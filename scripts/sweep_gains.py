#!/usr/bin/env python3
"""A controller's feedback gain against ALE, TE and ACS, with the wheel slip on and off.

Usage: scripts/sweep_gains.py [--method po] [--gains 0.5 1 2 4] [--suite short] [--seeds 5]
                              [--jobs 2] [--scenario-text YAML] [--out out/sweep_gains]
                              [--from-csv RESULTS_CSV]

The gain k is eq. (14)'s k_y = k_theta for the pose-controlled methods (`po`, `ro`, `slam`) and
eq. (13)'s lambda for the servo methods (`ts`, `ts_po`, `vs_plus`; with --scenario-text
"{servo: {features: ground_truth}}" they servo on exact features and need no rendering).
Analysis only: the baselines keep the paper's gains (k = 1; lambda = 7 short, 5 long). Every
(k, slip, template, seed) is one trial in its own worker process; results.csv, table.md (means
over templates and seeds) and ale_vs_gain.png go into --out. "slip off" sets plant.slip_std to 0,
so the plant does exactly what is commanded. --from-csv remakes table.md and the plot from an
earlier results.csv.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np  # noqa: E402

from ts_drake.bench.executors import run_trials  # noqa: E402
from ts_drake.bench.store import BenchError  # noqa: E402
from ts_drake.bench.trials import Trial  # noqa: E402
from ts_drake.methods import METHODS  # noqa: E402
from ts_drake.trajectory.templates import LONG, SHORT  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

FIELDS = ("method", "k", "slip", "trajectory", "seed", "ale_cm", "te_cm", "acs", "length_m", "failed", "failure_reason")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="po")
    parser.add_argument("--gains", type=float, nargs="+", default=[0.5, 1.0, 2.0, 4.0])
    parser.add_argument("--suite", choices=("short", "long", "all"), default="short")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--scenario-text", default="", help="YAML layered over every trial's scenario")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "sweep_gains")
    parser.add_argument("--from-csv", type=Path, help="tabulate and plot this results.csv instead of running")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    templates = {"short": SHORT, "long": LONG, "all": SHORT + LONG}[args.suite]
    if args.from_csv:
        with open(args.from_csv) as f:
            rows = [{**r, "k": float(r["k"]), "failed": r["failed"] == "True",
                     **{key: float(r[key]) for key in ("ale_cm", "te_cm", "acs")}} for r in csv.DictReader(f)]
        args.method = rows[0]["method"]
        report(args, templates, sorted({r["k"] for r in rows}), rows)
        return
    combos = [(k, slip) for k in args.gains for slip in ("on", "off")]
    trials, keys = [], []
    for k, slip in combos:
        gain = f"pose_controller: {{k_y: {k}, k_theta: {k}}}" if METHODS[args.method].controller == "pose" \
            else f"servo: {{gain: {k}}}"
        text = f"{{{gain}{', plant: {slip_std: 0.0}' if slip == 'off' else ''}}}"
        for name in templates:
            for seed in range(args.seeds):
                trials.append(Trial(args.method, name, seed, (text, args.scenario_text)))
                keys.append((k, slip))
    rows = [{"k": k, "slip": slip, **row} for (k, slip), row in zip(keys, run_trials(trials, args.jobs))]
    with open(args.out / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    report(args, templates, args.gains, rows)


def report(args, templates, gains, rows):
    """table.md and ale_vs_gain.png in args.out from the rows."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    combos = [(k, slip) for k in gains for slip in ("on", "off")]
    seeds = f"seeds 0-{len({int(r['seed']) for r in rows}) - 1}"
    lines = [f"{args.method} on {args.suite} ({', '.join(templates)}), {seeds}"
             f"{'; ' + args.scenario_text if args.scenario_text else ''}; means.", "",
             "| k | slip | ALE cm | TE cm | ACS | failed |", "|---|---|---|---|---|---|"]
    for k, slip in combos:
        mine = [r for r in rows if r["k"] == k and r["slip"] == slip]
        lines.append(f"| {k:g} | {slip} | {np.mean([r['ale_cm'] for r in mine]):.3f} | "
                     f"{np.mean([r['te_cm'] for r in mine]):.2f} | {np.mean([r['acs'] for r in mine]):.3f} | "
                     f"{sum(r['failed'] for r in mine)} of {len(mine)} |")
    text = "\n".join(lines) + "\n"
    (args.out / "table.md").write_text(text)
    print(text)
    fig, ax = plt.subplots(figsize=(6, 4))
    for slip, style in (("on", "o-"), ("off", "s--")):
        ax.plot(gains, [np.mean([r["ale_cm"] for r in rows if r["k"] == k and r["slip"] == slip]) for k in gains],
                style, label=f"slip {slip}")
    ax.set_xlabel("gain (po: k_y = k_theta; servo: lambda) [1/s]")
    ax.set_ylabel("ALE [cm], mean")
    ax.set_xscale("log")
    ax.set_title(f"{args.method} on {args.suite}, {seeds}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out / "ale_vs_gain.png", dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    try:
        main()
    except BenchError as e:  # a crashed trial: one line, exit status 2
        sys.exit(f"{Path(__file__).name}: error: {e}")
