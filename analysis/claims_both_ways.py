#!/usr/bin/env python3
"""The analysis plan's claims answered both ways: at the paper's gains (the reproduction's folder) and at each
method's chosen gain (the fair comparison's), one markdown table, as README.md and docs/results.md show it.

Usage: analysis/claims_both_ways.py REPRODUCTION_FOLDER FAIR_FOLDER
"""

import argparse
from pathlib import Path

from ts_drake.bench.claims import both_ways_lines
from ts_drake.bench.store import read_csv


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("reproduction", type=Path, help="the bench folder of --suite all at the paper's gains")
    parser.add_argument("fair", type=Path, help="the bench folder of --suite fair")
    args = parser.parse_args()
    rows = []
    for folder in (args.reproduction, args.fair):
        if not (folder / "results.csv").is_file():
            parser.error(f"{folder} holds no results.csv")
        rows.append(read_csv(folder / "results.csv"))
    print("\n".join(both_ways_lines(*rows)))


if __name__ == "__main__":
    main()
