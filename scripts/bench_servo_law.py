#!/usr/bin/env python3
"""Time of the trajectory-servoing law (eq. 13) per control step against the number of features.

Usage: scripts/bench_servo_law.py [--features 50 100 200 300] [--repeats 2000]

The features are real (see ts_drake.bench.perf.law_ms); prints the median and
90th percentile per count, for the paper's law and for TS+'s with every option
on (linear velocity, smoothing, latency compensation and each weighting).
`ts-drake bench-perf` reports the same figures.
"""

import argparse

from ts_drake.bench.perf import TS_PLUS_LAWS, law_ms


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--features", type=int, nargs="+", default=[50, 100, 200, 300])
    parser.add_argument("--repeats", type=int, default=2000)
    args = parser.parse_args()
    print("law time per step [ms]:\n| features | median | p90 |\n|---|---|---|")
    for n, (median, p90) in law_ms(args.features, args.repeats).items():
        print(f"| {n} | {median:.3f} | {p90:.3f} |")
    print("\nTS+ law, every option on [ms]:\n| weighting | features | median | p90 |\n|---|---|---|---|")
    for weighting, options in TS_PLUS_LAWS.items():
        for n, (median, p90) in law_ms(args.features, args.repeats, options).items():
            print(f"| {weighting} | {n} | {median:.3f} | {p90:.3f} |")


if __name__ == "__main__":
    main()
