#!/usr/bin/env python3
"""SLAM benchmark: closed-loop `slam` runs on the long templates, with drift, ATE, lifetime and timing.

Usage: scripts/bench_slam.py [--templates LRU LLU LST LZZ] [--seeds 3] [--jobs 1]
                             [--scenario-text YAML] [--out out/bench_slam]
       scripts/bench_slam.py --from-csv out/bench/results.csv [--out DIR]

Each (template, seed) is one closed-loop run of the paper's `slam` baseline at
the scenario's camera settings (default 640x480 stereo at 30 Hz) in its own
worker process. Prints per-run drift (final error / path length), ATE (RMS
position error, no alignment), mean feature lifetime, tracking losses and the
per-frame SLAM time (rendering excluded) as medians by stage: detection (ORB on
both images), stereo matching, tracking, back end (per keyframe). With
--jobs 2 the two runs share the two cores, which inflates the timings; use
--jobs 1 for timing figures. --from-csv tabulates the `slam` rows of a results.csv instead
(a `ts-drake bench` folder's, or this script's), without running anything.
"""

import argparse
import csv
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from ts_drake.bench.executors import run_trials  # noqa: E402
from ts_drake.bench.store import BenchError, read_csv  # noqa: E402
from ts_drake.bench.trials import Trial  # noqa: E402
from ts_drake.trajectory.templates import LONG  # noqa: E402

COLUMNS = (("trajectory", "template", "{}"), ("seed", "seed", "{}"), ("slam_drift_pct", "drift %", "{:.2f}"),
           ("slam_ate_cm", "ATE cm", "{:.1f}"), ("slam_max_jump_cm", "max jump cm", "{:.1f}"),
           ("slam_max_jump_time_s", "at t s", "{:.2f}"), ("feature_lifetime_frames", "lifetime fr", "{:.1f}"),
           ("tracking_lost", "losses", "{}"), ("relocalisations", "relocalised", "{}"),
           ("slam_ms_median", "SLAM ms", "{:.1f}"),
           ("slam_detection_ms_median", "detect ms", "{:.1f}"), ("slam_stereo_ms_median", "stereo ms", "{:.1f}"),
           ("slam_tracking_ms_median", "track ms", "{:.1f}"),
           ("slam_backend_ms_per_keyframe", "BA ms/kf", "{:.0f}"), ("keyframes", "kfs", "{}"),
           ("ale_cm", "ALE cm", "{:.2f}"), ("te_cm", "TE cm", "{:.2f}"), ("failed", "failed", "{}"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--templates", nargs="+", default=list(LONG))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--scenario-text", default="")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "bench_slam")
    parser.add_argument("--from-csv", type=Path, help="tabulate the slam rows of this results.csv; run nothing")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.from_csv:
        rows = [r for r in read_csv(args.from_csv) if r["method"] == "slam" and r["trajectory"] in args.templates]
        for r in rows:
            r["seed"], r["tracking_lost"] = int(r["seed"]), int(r["tracking_lost"])
            r["relocalisations"], r["keyframes"] = int(r["relocalisations"]), int(r["keyframes"])
    else:
        trials = [Trial("slam", name, seed, args.scenario_text) for name in args.templates
                  for seed in range(args.seeds)]
        rows = list(run_trials(trials, args.jobs))
        keys = sorted({k for r in rows for k in r})
        with open(args.out / "results.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, keys)
            writer.writeheader()
            writer.writerows(rows)
    lines = ["| " + " | ".join(c[1] for c in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        lines.append("| " + " | ".join(fmt.format(r.get(k, float("nan"))) for k, _, fmt in COLUMNS) + " |")
    med = {k: float(np.median([r[k] for r in rows])) for k, _, fmt in COLUMNS[2:-1]}
    lines.append("| median | | " + " | ".join(fmt.format(med[k]) for k, _, fmt in COLUMNS[2:-1]) + " | |")
    lines.append("")
    lines.append(f"max drift {max(r['slam_drift_pct'] for r in rows):.2f} % of path length; "
                 f"runs with a tracking loss: {sum(r['tracking_lost'] > 0 for r in rows)} of {len(rows)}; "
                 f"failed runs: {sum(r['failed'] for r in rows)}")
    table = "\n".join(lines) + "\n"
    (args.out / "table.md").write_text(table)
    print(table)


if __name__ == "__main__":
    try:
        main()
    except BenchError as e:  # a crashed trial: one line, exit status 2
        sys.exit(f"{Path(__file__).name}: error: {e}")
