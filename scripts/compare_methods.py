#!/usr/bin/env python3
"""Methods side by side on the templates: per-template means of ALE, TE and ACS, servo figures, the paper's table.

Usage: scripts/compare_methods.py [--methods po slam ts vs_plus] [--suite short|long|all] [--seeds 5]
                                  [--templates ...] [--jobs 2] [--scenario-text YAML] [--out out/compare]

Each trial runs in its own worker process (Drake's Python systems are never
freed in-process); trial k of every method uses seed k. Each finished trial is
appended to results.csv at once; table.md is written at the end and printed.
`ts-drake bench` (issue 6) will be the general harness.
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
          "wall_time_s", "failed", "failure_reason", "servo_distance_m", "nf_min", "nf_mean", "control_ms_median",
          "feature_lifetime_frames", "slam_ate_cm", "slam_drift_pct", "tracking_lost", "slam_ms_median",
          "tracker_ms_median", "servo_gain", "pools", "replenishments", "replenishments_per_m", "pose_queries_per_m")

# The paper's Tables I and II (simulation, mean of 5 trials, cm) and its ACS, for the side-by-side columns.
PAPER = {  # template: {method: (ALE, TE)}
    "SS": {"po": (0.70, 1.06), "slam": (0.84, 1.53), "ts": (0.88, 2.05)},
    "SWT": {"po": (0.71, 1.24), "slam": (1.35, 2.23), "ts": (1.23, 2.87)},
    "SST": {"po": (0.55, 2.07), "slam": (1.64, 3.33), "ts": (0.82, 2.47)},
    "STS": {"po": (0.86, 1.97), "slam": (1.68, 4.14), "ts": (0.91, 2.18)},
    "STT": {"po": (0.75, 4.34), "slam": (1.21, 4.99), "ts": (0.96, 2.42)},
    "LRU": {"po": (0.53, 8.57), "slam": (3.88, 10.66), "ts": (4.00, 6.42), "ts_po": (1.47, 4.15)},
    "LLU": {"po": (0.86, 5.54), "slam": (8.21, 29.48), "ts": (5.18, 15.75), "ts_po": (1.61, 4.02)},
    "LST": {"po": (1.13, 6.01), "slam": (5.03, 7.60), "ts": (3.00, 1.76), "ts_po": (2.03, 6.61)},
    "LZZ": {"po": (1.06, 7.83), "slam": (7.54, 9.28), "ts": (5.90, 9.00), "ts_po": (5.04, 12.21)},
}
PAPER_ACS = {"short": {"po": 0.174, "slam": 0.174, "ts": 1.300},
             "long": {"po": 0.151, "slam": 0.148, "ts": 0.565, "ts_po": 0.518}}


def _mean(rows, key):
    values = [float(r[key]) for r in rows if r.get(key) not in (None, "")]
    return np.mean(values) if values else np.nan


def table(rows, methods, names, seeds, scenario_text):
    lines = [f"Mean over seeds 0-{seeds - 1}{'; ' + scenario_text if scenario_text else ''}; failed trials: "
             f"{sum(r['failed'] for r in rows)} of {len(rows)}. Paper: Tables I-II of Feng et al. 2022 "
             "(simulation, 5 trials).", ""]
    paper = [m for m in methods if any(m in PAPER[n] for n in names)]
    header = ["template"] + [f"{m.upper()} ALE" for m in methods] + [f"paper {m.upper()} ALE" for m in paper]
    header += [f"{m.upper()} TE" for m in methods] + [f"paper {m.upper()} TE" for m in paper]
    lines += ["ALE and TE in cm; a failed trial's metrics cover its run up to the failure.", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    suites = {f"avg {s}": [n for n in names if TEMPLATES[n].suite == s] for s in ("short", "long")}
    suites = {k: v for k, v in suites.items() if v}
    for name in [*names, *suites]:
        group = suites.get(name, [name])
        cells = []
        for index, key in ((0, "ale_cm"), (1, "te_cm")):
            for m in methods:
                mine = [r for r in rows if r["method"] == m and r["trajectory"] in group]
                failed = sum(r["failed"] for r in mine)
                cells.append(f"{_mean(mine, key):.2f}" + (f" ({failed}/{len(mine)} failed)" if failed else ""))
            for m in paper:
                values = [PAPER[n][m][index] for n in group if m in PAPER[n]]
                cells.append(f"{np.mean(values):.2f}" if len(values) == len(group) else "")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")

    suite = {TEMPLATES[n].suite for n in names}
    paper_acs = PAPER_ACS[suite.pop()] if len(suite) == 1 else {}
    lines += ["", "| method | ACS | paper ACS | failed | servo distance m | of path m | nF min | nF mean | "
              "feature lifetime frames | replenishments per m | pose queries per m | control ms (median) |",
              "|" + "---|" * 12]
    for m in methods:
        mine = [r for r in rows if r["method"] == m]
        cells = [f"{_mean(mine, 'acs'):.3f}", f"{paper_acs.get(m, '')}", f"{sum(r['failed'] for r in mine)} of {len(mine)}"]
        for key, fmt in (("servo_distance_m", "{:.2f}"), ("length_m", "{:.2f}"), ("nf_min", "{:.1f}"),
                         ("nf_mean", "{:.1f}"), ("feature_lifetime_frames", "{:.1f}"),
                         ("replenishments_per_m", "{:.2f}"), ("pose_queries_per_m", "{:.1f}"),
                         ("control_ms_median", "{:.3f}")):
            value = _mean(mine, key)
            cells.append("" if np.isnan(value) else fmt.format(value))
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    failed = [r for r in rows if r["failed"]]
    if failed:
        lines += ["", "Failed trials (their metrics cover the run up to the failure and are in the means):"]
        lines += [f"- {r['method']} {r['trajectory']} seed {r['seed']}: {r['failure_reason']}" for r in failed]
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--methods", nargs="+", default=["po", "slam", "ts", "vs_plus"])
    parser.add_argument("--suite", choices=("all", "short", "long"), default="short")
    parser.add_argument("--templates", nargs="+", help="only these templates")
    parser.add_argument("--scenario-text", default="", help="YAML layered over every trial's scenario")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "compare")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    names = [n for n, t in TEMPLATES.items() if args.suite in ("all", t.suite)
             and (not args.templates or n in args.templates)]
    trials = [Trial(m, name, seed, args.scenario_text) for name in names for seed in range(args.seeds)
              for m in args.methods]
    rows = []
    with open(args.out / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS, extrasaction="ignore")
        writer.writeheader()
        for row in run_trials(trials, args.jobs, ordered=False):
            rows.append(row)
            writer.writerow(row)
            f.flush()
    order = {(t.method, t.trajectory, t.seed): i for i, t in enumerate(trials)}
    rows.sort(key=lambda r: order[(r["method"], r["trajectory"], r["seed"])])
    text = table(rows, args.methods, names, args.seeds, args.scenario_text)
    (args.out / "table.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
