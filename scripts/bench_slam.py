#!/usr/bin/env python3
"""Two bench folders' SLAM runs side by side: slam.md's table of the first, and each pair by template and seed.

Usage: scripts/bench_slam.py FIRST/results.csv [--against OTHER/results.csv] [--templates ...] [--out DIR]

The runs themselves are `ts-drake bench --suite slam` (its slam.md is the table for one folder). --against
pairs the `slam` rows with another results.csv's by template and seed (for example the same runs with another
render engine) and writes comparison.md: drift, ATE and feature lifetime of each pair, the medians, the median
paired difference with a Wilcoxon signed-rank test, and whether the first is no worse on the three (drift and
ATE medians no higher, lifetime median no shorter); comparison.png plots the pairs.
"""

import argparse
import sys
from pathlib import Path

from ts_drake.bench.slam_report import comparison, comparison_plot, read_slam_rows, slam_table
from ts_drake.bench.store import BenchError
from ts_drake.trajectory.templates import LONG


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, help="a bench folder's results.csv")
    parser.add_argument("--against", type=Path, help="pair its slam rows with this results.csv's")
    parser.add_argument("--templates", nargs="+", default=list(LONG))
    parser.add_argument("--out", type=Path, default=Path("out") / "bench_slam")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rows = read_slam_rows(args.results, args.templates)
    table = slam_table(rows)
    (args.out / "table.md").write_text(table)
    print(table)
    if args.against:
        other_rows = read_slam_rows(args.against, args.templates)
        names = (args.results.parent.name, args.against.parent.name)
        text = comparison(rows, other_rows, *names)
        (args.out / "comparison.md").write_text(text)
        comparison_plot(rows, other_rows, *names, args.out / "comparison.png")
        print(text)


if __name__ == "__main__":
    try:
        main()
    except BenchError as e:
        sys.exit(f"{Path(__file__).name}: error: {e}")
