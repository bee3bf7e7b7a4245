#!/usr/bin/env python3
"""Time of the trajectory-servoing law (eq. 13) per control step against the number of features.

Usage: scripts/bench_servo_law.py [--features 50 100 200 300] [--repeats 2000]

The features are real: exact projections of wall points seen along STT, with
the desired set from the pose 0.2 s earlier, so ids, pixels and depths are
those of a control step. Prints the median and 90th percentile per count.
"""

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from ts_drake.diagram import make_trajectory  # noqa: E402
from ts_drake.features.ground_truth import visible_features, wall_points  # noqa: E402
from ts_drake.scenario import load_scenario  # noqa: E402
from ts_drake.sensors.camera import intrinsic_matrix, left_camera_pose  # noqa: E402
from ts_drake.servo.law import trajectory_servoing_law  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--features", type=int, nargs="+", default=[50, 100, 200, 300])
    parser.add_argument("--repeats", type=int, default=2000)
    args = parser.parse_args()
    scenario = load_scenario(None, "{trajectory: {name: STT}}")
    camera = scenario.camera
    g = make_trajectory(scenario)
    points = wall_points(20000, seed=0)
    K, X_RC = intrinsic_matrix(camera), left_camera_pose(camera)
    tracked = visible_features(points, g.pose(5.0), camera)
    desired = visible_features(points, g.pose(4.8), camera)
    print(f"{len(tracked)} features visible; law time per step [ms]:")
    print("| features | median | p90 |\n|---|---|---|")
    for n in args.features:
        rng = np.random.default_rng(n)
        keep = np.sort(rng.choice(len(tracked), size=min(n, len(tracked)), replace=False))
        ids, uv, depth = tracked.ids[keep], tracked.uv[keep], tracked.depth[keep]
        seconds = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            command = trajectory_servoing_law(ids, uv, depth, desired.ids, desired.uv, desired.depth, 0.3, 0.1, K,
                                              X_RC, 7.0)
            seconds.append(time.perf_counter() - start)
        ms = 1e3 * np.array(seconds)
        print(f"| {command.matched} | {np.median(ms):.3f} | {np.percentile(ms, 90):.3f} |")


if __name__ == "__main__":
    main()
