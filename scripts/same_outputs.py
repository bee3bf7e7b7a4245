#!/usr/bin/env python3
"""Runs a set of identical-output runs (the SLAM's, or the wiring's) and compares two such sets, file by file.

Usage:
  scripts/same_outputs.py run OUT [--set slam|wiring] [--only NAME ...]   # the runs, with the code of the cwd
  scripts/same_outputs.py compare REFERENCE CANDIDATE [--set ...]         # byte-identical metrics.json (timing
                                                                          # keys aside) and TUM files

A refactoring or a speed-up must leave these runs as they were: the same scenario and seed give the same
metrics.json, less the keys that time the run, and the same desired, actual and estimate TUM files, byte for
byte. Two sets:
- `slam` (8 runs), for the SLAM: stereo and RGB-D, the pose-based and the servo methods, the SLAM pose and
  the exact pose for replenishment, both image sizes, walkers and a blackout;
- `wiring` (13 runs), for the diagram's wiring: every method, rendered cameras without an estimator,
  RGB-D, both image sizes, exact features with and without a replenishment horizon (the eleven runs of
  the first restructuring), the commanded motion prior, motion blur and walkers.
The runs use the ts_drake of the current folder (`python -m` puts it first on the path): to make a
reference from another commit, `git worktree add /tmp/ref COMMIT`, then from /tmp/ref run
`/path/to/.venv/bin/python /path/to/scripts/same_outputs.py run /path/to/out/same_outputs/ref`. Each run takes
one to seven minutes on 2 cores; the set about 25.
"""

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# name -> (scenario text, seed[, scenario file]). Outputs the comparison does not read (replay, plots, MCAP)
# are off.
SLAM_RUNS = {
    "slam_SS": ("{method: slam, trajectory: {name: SS}}", 0),
    "slam_LRU_seed4": ("{method: slam, trajectory: {name: LRU}}", 4),
    "ts_STS": ("{method: ts, trajectory: {name: STS}}", 0),
    "ts_LRU": ("{method: ts, trajectory: {name: LRU}}", 0),
    "ts_po_LRU_320": ("{method: ts_po, trajectory: {name: LRU}, camera: {width: 320, height: 240}}", 0),
    "slam_SWT_rgbd_320": ("{method: slam, trajectory: {name: SWT}, camera: {mode: rgbd, width: 320, height: 240}}",
                          0),
    "ts_STT_walkers": ("{method: ts, trajectory: {name: STT}, disturbances: {walkers: 3}}", 0),
    "slam_SST_blackout": ("{method: slam, trajectory: {name: SST}, disturbances: {blackouts: [[8, 10]]}}", 0),
}
WIRING_RUNS = {
    "po_SS": ("{method: po, trajectory: {name: SS}}", 0),
    "po_SS_cameras_160": ("{method: po, trajectory: {name: SS}, camera: {enabled: 'on', width: 160, height: 120, "
                          "pixel_noise_std: 2}}", 0),
    "ro_LZZ": ("{method: ro, trajectory: {name: LZZ}}", 0),
    "slam_SS": ("{method: slam, trajectory: {name: SS}}", 0),
    "slam_SWT_rgbd_320_seed2": ("{method: slam, trajectory: {name: SWT}, camera: {mode: rgbd, width: 320, "
                                "height: 240}}", 2),
    "ts_STS": ("{method: ts, trajectory: {name: STS}}", 0),
    "vs_plus_SS": ("{method: vs_plus, trajectory: {name: SS}}", 0),
    "ts_po_LRU_320": ("{method: ts_po, trajectory: {name: LRU}, camera: {width: 320, height: 240}}", 0),
    "ts_exact_STT": ("{}", 0, "diagrams/ts_exact_features.yaml"),
    "ts_po_exact_LRU": ("{method: ts_po, trajectory: {name: LRU}, servo: {features: ground_truth}}", 0),
    "ts_exact_SS_horizon2_seed3": ("{method: ts, trajectory: {name: SS}, servo: {features: ground_truth}, "
                                   "replenishment: {horizon_s: 2.0}}", 3),
    # Beyond the eleven: the commanded motion prior (the command into the SLAM), motion blur (the robot's twist
    # into the camera consumer) and walkers (given to the SLAM for its metrics).
    "ts_plus_SS": ("{method: ts_plus, trajectory: {name: SS}}", 0),
    "ts_SS_motion_blur_walkers": ("{method: ts, trajectory: {name: SS}, disturbances: {motion_blur: true, "
                                  "walkers: 2}}", 1),
}
SETS = {"slam": SLAM_RUNS, "wiring": WIRING_RUNS}
TUM_FILES = ("desired.tum", "actual.tum", "estimate.tum")


def is_timing(key):
    """Whether a metrics.json key times the run (wall clock), and so differs between any two runs."""
    return ("wall" in key or "_ms" in key or key.endswith("_s_total") or key.startswith("render_")
            or key == "real_time_factor")


def run(out, runs, only):
    out.mkdir(parents=True, exist_ok=True)
    for name, (text, seed, *file) in runs.items():
        if only and name not in only:
            continue
        print(f"{name}: {' '.join(file)} {text} --seed {seed}", flush=True)
        merged = text[:-1] + (", " if text != "{}" else "") + "outputs: {replay: false, plots: false, mcap: false}}"
        code = subprocess.call([sys.executable, "-m", "ts_drake.cli", "run", *file, "--quiet", "--scenario-text",
                                merged, "--seed", str(seed), "--out", str(out / name)], env=os.environ.copy())
        print(f"{name}: exit status {code}", flush=True)


def compare(reference, candidate, runs):
    """Prints one line per run; returns whether every run is identical."""
    same = True
    for name in runs:
        a, b = reference / name, candidate / name
        if not (a / "metrics.json").exists() or not (b / "metrics.json").exists():
            print(f"{name}: missing in {'reference' if not (a / 'metrics.json').exists() else 'candidate'}")
            same = False
            continue
        ma, mb = (json.loads((d / "metrics.json").read_text()) for d in (a, b))
        keys = sorted(k for k in set(ma) | set(mb) if not is_timing(k))
        differ = [k for k in keys if ma.get(k) != mb.get(k)]
        tums = [f for f in TUM_FILES if (a / f).exists() or (b / f).exists()]
        tum_differ = [f for f in tums if not ((a / f).exists() and (b / f).exists()
                                              and (a / f).read_bytes() == (b / f).read_bytes())]
        ok = not differ and not tum_differ
        same &= ok
        detail = "identical" if ok else "DIFFERENT: " + ", ".join(
            [f"{k} {ma.get(k)} -> {mb.get(k)}" for k in differ[:6]] + tum_differ)
        print(f"{name}: {len(keys)} metrics, {len(tums)} TUM files: {detail}")
    return same


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("out", type=Path)
    r.add_argument("--only", nargs="*", default=[], help="only these runs of the set")
    c = sub.add_parser("compare")
    c.add_argument("reference", type=Path)
    c.add_argument("candidate", type=Path)
    for p in (r, c):
        p.add_argument("--set", default="slam", choices=list(SETS), help="which set of runs")
    args = parser.parse_args()
    runs = SETS[args.set]
    if args.command == "run":
        unknown = sorted(set(args.only) - set(runs))
        if unknown:
            parser.error(f"--only: {', '.join(unknown)} not in --set {args.set} ({', '.join(runs)})")
        run(args.out, runs, args.only)
    else:
        sys.exit(0 if compare(args.reference, args.candidate, runs) else 1)


if __name__ == "__main__":
    main()
