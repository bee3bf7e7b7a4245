#!/usr/bin/env python3
"""A bench's terminal errors (TE) split along and across the desired path, per suite and method.

Usage: analysis/terminal_error_split.py BENCH_DIR [--methods ts ts_plus]

BENCH_DIR is a `ts-drake bench` folder (results.csv and paths/*.npz, as in docs/results/protocol/); in one of
the disturbance suite or the ablation, each condition or variant has its own row.
For every completed trial the last pose's error, actual - desired, is split along the desired heading
(+: ahead) and across it (+: to the left). The table gives the means of |along| and |across| and
along-track's share of the summed squared TE. A servo law that holds v = v* (the paper's TS) does not
regulate the along-track error, so where that share is large, only a law that regulates v can lower TE.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from ts_drake.bench.rows import completed, methods_of, select, suites_of
from ts_drake.bench.store import read_csv
from ts_drake.bench.trials import Trial
from ts_drake.se2 import along_track_offsets, lateral_offsets

ROOT = Path(__file__).resolve().parents[1]


def terminal_split(desired, actual):
    """(along, across) of the last pose's position error in metres; poses are N x 3 (x, y, yaw)."""
    last_desired, last_actual = np.asarray(desired)[-1:], np.asarray(actual)[-1:]
    return float(along_track_offsets(last_actual, last_desired)[0]), float(lateral_offsets(last_actual,
                                                                                             last_desired)[0])


def trial_key(row):
    """The trial's file stem, the bench's own (Trial.key): TEMPLATE-METHOD-SEED, then -CONDITION in a folder of
    the disturbance suite or the ablation."""
    return Trial(row["method"], row["trajectory"], int(row["trial"]), condition=row.get("condition") or "").key


def split_table(rows, paths_dir, methods=None):
    """Markdown lines, one row per (suite, method, condition), and the largest |TE - hypot(along, across)| in cm
    (the paths' last sample against results.csv's TE; 0 when they are the same pose)."""
    body, mismatch = [], 0.0
    conditions = list(dict.fromkeys(r.get("condition") or "" for r in rows))
    for suite, templates in suites_of(rows).items():
        for method in methods or methods_of(rows):
            mine = completed(select(rows, method, templates))
            for condition in conditions:
                done = [r for r in mine if (r.get("condition") or "") == condition]
                if not done:
                    continue
                along, across, te = [], [], []
                for r in done:
                    file = paths_dir / f"{trial_key(r)}.npz"
                    if not file.is_file():
                        sys.exit(f"terminal_error_split: {file} not found (every completed trial of BENCH_DIR "
                                 "needs its path)")
                    path = np.load(file)
                    a, c = terminal_split(path["desired"], path["actual"])
                    along.append(100 * a)
                    across.append(100 * c)
                    te.append(r["te_cm"])
                    mismatch = max(mismatch, abs(np.hypot(along[-1], across[-1]) - r["te_cm"]))
                along, across, te = np.array(along), np.array(across), np.array(te)
                label = f"{method} ({condition})" if condition else method
                body.append(f"| {suite} | {label} | {len(done)} | {np.mean(te):.2f} | {np.mean(np.abs(along)):.2f} | "
                            f"{np.mean(along):+.2f} | {np.mean(np.abs(across)):.2f} | "
                            f"{np.sum(along ** 2) / np.sum(te ** 2):.2f} |")
    header = ["| suite | method | trials | TE cm | mean abs along cm | mean along cm (+: ahead) | mean abs across cm | "
              "along's share of TE^2 |", "|---|---|---|---|---|---|---|---|"]
    return header + body, mismatch


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bench_dir", type=Path)
    parser.add_argument("--methods", nargs="+", help="only these methods (default: every method of the folder)")
    args = parser.parse_args()
    csv_path = args.bench_dir / "results.csv"
    if not csv_path.is_file():
        sys.exit(f"terminal_error_split: {csv_path} not found (BENCH_DIR: a `ts-drake bench` folder)")
    lines, mismatch = split_table(read_csv(csv_path), args.bench_dir / "paths", args.methods)
    print("\n".join(lines))
    print(f"\nlargest |TE - hypot(along, across)|: {mismatch:.2g} cm (the paths' last pose against results.csv)")


if __name__ == "__main__":
    main()
