#!/usr/bin/env python3
"""The depth errors of each feature pool's points against the rendered depth, and the along-track error
of the segment that pool served (docs/ts_plus.md, linear velocity with the SLAM's features).

Usage: analysis/pool_depth_errors.py [--seed 101] [--scenario-text YAML]

Runs the scenario (default: `ts` with `servo.linear_velocity` on SS), then, for each pool, renders
the left depth image at the true pose of the pool's image and compares it with the depth of the
pool's SLAM points at their pixels. A pool whose depths are short by dZ makes the regulated v hold
the robot dZ ahead of g*(t) (the image of a point at depth Z - d matches S* from Z + dZ - d* when
d = d* - dZ). A pool posed at a believed pose that lies e ahead of the true one holds the robot e
behind. So the median along-track error of a segment should be about minus the sum of the two, the
median depth error of its pool and its pose error along the desired heading (both printed, and the
predicted offset). Development seeds only (100 and up).
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from ts_drake.scenario import load_scenario, world_sdf
from ts_drake.se2 import along_track_offsets
from ts_drake.sensors.camera import project_camera_points
from ts_drake.sensors.faults import servo_intrinsics
from ts_drake.simulation import run
from ts_drake.world.views import CameraViews

ROOT = Path(__file__).resolve().parents[1]

DEFAULT = ("{method: ts, trajectory: {name: SS}, servo: {linear_velocity: true}, "
           "outputs: {replay: false, mcap: false, plots: false}}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=101)
    parser.add_argument("--scenario-text", default=DEFAULT)
    args = parser.parse_args()
    if args.seed < 100:
        sys.exit("pool_depth_errors: development seeds only (100 and up)")
    s = load_scenario(None, args.scenario_text, args.seed)
    log = run(s, progress=True).log
    views = CameraViews(world_sdf(s), s.camera)
    heading = np.unwrap(log.desired[:, 2])
    along = along_track_offsets(log.actual, log.desired)
    pools = log.loop.supervisor.pools
    print("| pool | served s | points | median depth error cm | pool pose error along cm | predicted along cm | "
          "median along-track error cm |")
    print("|---|---|---|---|---|---|---|")
    for i, pool in enumerate(pools):
        start = pool.time
        end = pools[i + 1].time if i + 1 < len(pools) else log.times[-1]
        true_pose = np.array([np.interp(start, log.times, log.actual[:, j]) for j in range(3)])
        views.set_pose(true_pose)
        depth = views.depth("left")
        u, v, _ = project_camera_points(s.camera, pool.p_C, servo_intrinsics(s))  # as the SLAM measured them
        u = np.clip(np.floor(u).astype(int), 0, s.camera.width - 1)
        v = np.clip(np.floor(v).astype(int), 0, s.camera.height - 1)
        true = depth[v, u]
        seen = np.isfinite(true)
        error = pool.p_C[seen, 2] - true[seen]
        at_truth = np.array([[*true_pose[:2], np.interp(start, log.times, heading)]])  # with the desired heading
        pose_along = along_track_offsets(np.asarray(pool.pose)[None, :2], at_truth)[0]  # believed - true
        settled = (log.times > start + 1.0) & (log.times < end)  # after the first second of the segment
        predicted = -np.median(error) - pose_along  # each moves the equilibrium by minus itself
        print(f"| {i} | {start:.2f}-{end:.2f} | {seen.sum()} | {100 * np.median(error):.2f} | "
              f"{100 * pose_along:.2f} | {100 * predicted:.2f} | {100 * np.median(along[settled]):.2f} |")


if __name__ == "__main__":
    main()
