#!/usr/bin/env python3
"""The SLAM along a template's desired path with one walker, and without it: where a walker moves the pose.

Usage: analysis/walker_replay.py [--trajectory LRU] [--walker 2] [--start 30] [--end 52] [--every 0.2]
                                [--no-backend] [--no-ground-motion-check]

Renders the stereo pair at the camera rate along the desired path (no controller: the same views in
both runs) from --start to --end s, with only walker --walker of the scenario's three
(`disturbances.walkers: 3`, seed 0), then without any. For each run it prints, every --every s, the
SLAM's position error against the truth, its tracked points, how many of them were made on the walker
(ts_drake.slam.system's test: seen from the true pose, inside the walker's box as it stood then), and
their median depth (from the true pose), and the median depth of the others (the static scene) and
how many of those are within 3 m. --no-backend switches the local bundle adjustment off, to see
whether an error enters through the tracking or through the map. --no-ground-motion-check turns the
tracking's ground robot's motion check off (slam.estimator.ground_motion_check: ORB-SLAM2's tracking,
as before the check existed).
"""

import argparse
from pathlib import Path

import numpy as np

from ts_drake.scenario import load_scenario, world_sdf
from ts_drake.sensors.camera import left_camera_pose, robot_pose_transform
from ts_drake.slam.bundle_adjustment import BackEndConfig
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.estimator import SlamConfig, StereoSlam
from ts_drake.slam.evaluation import points_on_walkers
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.views import CameraViews
from ts_drake.world.walkers import walker_paths

ROOT = Path(__file__).resolve().parents[1]


def replay(scenario, walkers, times, backend=True, ground_motion_check=True):
    """[(time, position error m, tracked ids, true T_MC)] of the SLAM along the desired path, and the
    estimator."""
    g = make_trajectory(scenario.trajectory)
    config = SlamConfig(backend=BackEndConfig(enabled=backend), ground_motion_check=ground_motion_check)
    X_RC = left_camera_pose(scenario.camera).GetAsMatrix4()
    views = CameraViews(world_sdf(scenario), walkers=walkers)
    slam = StereoSlam(stereo_rig(scenario.camera), config, camera_mount=X_RC)
    X_MW = np.linalg.inv(robot_pose_transform(g.pose(times[0])).GetAsMatrix4() @ X_RC)
    out = []
    for k, t in enumerate(times):
        views.set_time(t)
        views.set_pose(g.pose(t))
        result = slam.process(k, t, views.color(), views.color("right"))
        truth = X_MW @ robot_pose_transform(g.pose(t)).GetAsMatrix4() @ X_RC
        out.append((t, float(np.linalg.norm(result.T_MC[:3, 3] - truth[:3, 3])), result.ids.copy(), truth))
    return out, slam


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory", default="LRU")
    parser.add_argument("--walker", type=int, default=2)
    parser.add_argument("--start", type=float, default=30.0)
    parser.add_argument("--end", type=float, default=52.0)
    parser.add_argument("--every", type=float, default=0.2)
    parser.add_argument("--no-backend", action="store_true", help="no local bundle adjustment")
    parser.add_argument("--no-ground-motion-check", action="store_true", help="without the ground motion check")
    args = parser.parse_args()
    scenario = load_scenario(None, f"{{trajectory: {{name: {args.trajectory}}}, disturbances: {{walkers: 3}}}}")
    g = make_trajectory(scenario.trajectory)
    walker = walker_paths(g, floor_plan(world_sdf(scenario)), 3, scenario.random_seed)[args.walker]
    print(f"walker {args.walker}: walks from {walker.crossing_time - walker.reach:.2f} to "
          f"{walker.crossing_time + walker.reach:.2f} s, across the path at {walker.centre.round(2)}")
    times = np.arange(args.start, args.end, 1.0 / scenario.camera.rate_hz)
    poses = np.array([g.pose(t) for t in times])
    step = max(1, round(args.every * scenario.camera.rate_hz))
    for walkers in ([walker], []):
        frames, slam = replay(scenario, walkers, times, backend=not args.no_backend,
                              ground_motion_check=not args.no_ground_motion_check)
        made, on = points_on_walkers(slam, left_camera_pose(scenario.camera).GetAsMatrix4(), times, poses, [walker])
        walker_ids = set(made[on >= 0].tolist())
        shifts = 100 * np.array(slam.off_ground_shifts or [np.nan])
        print(f"\n{'with' if walkers else 'without'} the walker: {len(walker_ids)} map points made on it, "
              f"{slam.off_ground_poses} first poses off the ground, solved again {len(slam.off_ground_shifts)} "
              f"times, {np.median(shifts):.2f} cm (median; 90th percentile {np.percentile(shifts, 90):.2f}) from them")
        print("| t s | error cm | tracked | on the walker | their median depth m | static median depth m | "
              "static within 3 m |")
        print("|---|---|---|---|---|---|---|")
        for t, error, ids, truth in frames[::step]:
            mine = np.array([int(i) in walker_ids for i in ids], bool)
            T_CM = np.linalg.inv(truth)
            depth = (slam.map.points.position[ids] @ T_CM[:3, :3].T + T_CM[:3, 3])[:, 2]
            static = depth[~mine]
            print(f"| {t:.2f} | {100 * error:.2f} | {len(ids)} | {int(mine.sum())} | "
                  f"{np.median(depth[mine]) if mine.any() else float('nan'):.2f} | "
                  f"{np.median(static) if len(static) else float('nan'):.2f} | {int(np.sum(static < 3.0))} |")


if __name__ == "__main__":
    main()
