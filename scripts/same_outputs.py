#!/usr/bin/env python3
"""Runs the SLAM's identical-output set and compares two such sets, file by file.

Usage:
  scripts/same_outputs.py run OUT [--only NAME ...]      # the runs, with the code on PYTHONPATH (or this checkout)
  scripts/same_outputs.py compare REFERENCE CANDIDATE    # byte-identical metrics.json (timing keys aside) and TUM files

A refactoring or a speed-up of the SLAM must leave these runs as they were: the same scenario and seed
give the same metrics.json, less the keys that time the run, and the same desired, actual and estimate TUM
files, byte for byte. The set covers each SLAM path: stereo and RGB-D, the pose-based and the servo
methods, the SLAM pose and the exact pose for replenishment, both image sizes, walkers and a blackout.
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

# name -> (scenario text, seed). Outputs the comparison does not read (replay, plots, MCAP) are off.
RUNS = {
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
TUM_FILES = ("desired.tum", "actual.tum", "estimate.tum")


def is_timing(key):
    """Whether a metrics.json key times the run (wall clock), and so differs between any two runs."""
    return ("wall" in key or "_ms" in key or key.endswith("_s_total") or key.startswith("render_")
            or key == "real_time_factor")


def run(out, only):
    out.mkdir(parents=True, exist_ok=True)
    for name, (text, seed) in RUNS.items():
        if only and name not in only:
            continue
        print(f"{name}: {text} --seed {seed}", flush=True)
        merged = f"{text[:-1]}, outputs: {{replay: false, plots: false, mcap: false}}}}"
        code = subprocess.call([sys.executable, "-m", "ts_drake.cli", "run", "--quiet", "--scenario-text", merged,
                                "--seed", str(seed), "--out", str(out / name)], env=os.environ.copy())
        print(f"{name}: exit status {code}", flush=True)


def compare(reference, candidate):
    """Prints one line per run; returns whether every run is identical."""
    same = True
    for name in RUNS:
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
    r.add_argument("--only", nargs="*", default=[], choices=list(RUNS))
    c = sub.add_parser("compare")
    c.add_argument("reference", type=Path)
    c.add_argument("candidate", type=Path)
    args = parser.parse_args()
    if args.command == "run":
        run(args.out, args.only)
    else:
        sys.exit(0 if compare(args.reference, args.candidate) else 1)


if __name__ == "__main__":
    main()
