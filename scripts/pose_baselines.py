#!/usr/bin/env python3
"""PO and RO on every template and seed: a table of mean ALE, TE and ACS.

Usage: scripts/pose_baselines.py [--seeds 3] [--jobs 2] [--methods po ro] [--suite all|short|long]
                                 [--scenario-text YAML] [--out out/pose_baselines]

Each trial runs in its own worker process (Drake's Python systems are never
freed in-process). Writes results.csv and table.md into --out and prints the
table. `ts-drake bench` (issue 6) will be the general harness.
"""

import argparse
import csv
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from ts_drake.trajectory.templates import TEMPLATES  # noqa: E402
from ts_drake.trials import Trial, run_trials  # noqa: E402

FIELDS = ("method", "trajectory", "seed", "ale_cm", "te_cm", "acs", "ance", "length_m", "sim_time_s",
          "wall_time_s", "failed", "failure_reason")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--methods", nargs="+", default=["po", "ro"])
    parser.add_argument("--suite", choices=("all", "short", "long"), default="all")
    parser.add_argument("--scenario-text", default="", help="YAML layered over every trial's scenario")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "pose_baselines")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    names = [n for n, t in TEMPLATES.items() if args.suite in ("all", t.suite)]
    trials = [Trial(m, name, seed, args.scenario_text) for name in names for m in args.methods
              for seed in range(args.seeds)]
    rows = list(run_trials(trials, args.jobs))
    with open(args.out / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)

    header = "| template | " + " | ".join(f"{m.upper()} {k}" for k in ("ALE cm", "TE cm", "ACS") for m in args.methods) + " |"
    lines = [f"Mean over seeds 0-{args.seeds - 1}{'; ' + args.scenario_text if args.scenario_text else ''}; failed trials: "
             f"{sum(r['failed'] for r in rows)} of {len(rows)}.", "", header,
             "|" + "---|" * (1 + 3 * len(args.methods))]
    averages = {f"avg {suite}": [n for n in names if TEMPLATES[n].suite == suite] for suite in ("short", "long")}
    averages = {k: v for k, v in averages.items() if v}
    for name in [*names, *averages]:
        group = averages.get(name, [name])
        cells = []
        for key in ("ale_cm", "te_cm", "acs"):
            for m in args.methods:
                values = [r[key] for r in rows if r["method"] == m and r["trajectory"] in group]
                cells.append(f"{np.mean(values):.3f}" if key == "acs" else f"{np.mean(values):.2f}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    failed = [r for r in rows if r["failed"]]
    if failed:
        lines += ["", "Failed trials (their metrics cover the run up to the failure and are in the means):"]
        lines += [f"- {r['method']} {r['trajectory']} seed {r['seed']}: {r['failure_reason']}" for r in failed]
    table = "\n".join(lines) + "\n"
    (args.out / "table.md").write_text(table)
    print(table)
    wall = [r["wall_time_s"] / r["sim_time_s"] for r in rows if r["method"] == "po"]
    if wall:
        print(f"PO wall time per simulated second (no rendering, no replay): median {np.median(wall):.3f} s")


if __name__ == "__main__":
    main()
