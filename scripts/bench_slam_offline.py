#!/usr/bin/env python3
"""The SLAM alone on pre-rendered frames: per-stage medians and a fingerprint of its output.

Usage: scripts/bench_slam_offline.py [--trajectory LRU] [--frames 450] [--renderer vtk]
                                     [--frames-file out/slam_frames_LRU_450_vtk.npz]

Renders the stereo pair along g*(t) of the template at the camera rate (the first --frames
frames; cached in --frames-file, so later runs skip the rendering), then runs the stereo SLAM
on them with nothing else sharing the process. Prints the median ms per frame of detection
(ORB on both images), stereo matching, tracking and the total, the back end's mean per frame,
and a hash of every frame's pose, tracked ids and pixels: a change to the estimator that
should not alter its results must leave the hash as it was.
"""

import argparse
import hashlib
import sys
from pathlib import Path

import cv2
import numpy as np

from ts_drake.scenario import load_scenario, world_sdf
from ts_drake.sensors.camera import RENDER_ENGINES, CameraConfig, left_camera_pose
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.estimator import StereoSlam
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.world.views import CameraViews

ROOT = Path(__file__).resolve().parents[1]


def render_frames(trajectory, frames, renderer, path):
    """Grey stereo frames at the camera rate along g*(t), saved to `path`."""
    scenario = load_scenario(None, f"{{trajectory: {{name: {trajectory}}}, camera: {{renderer: {renderer}}}}}")
    g = make_trajectory(scenario.trajectory)
    times = np.arange(frames) / scenario.camera.rate_hz
    views = CameraViews(world_sdf(scenario), scenario.camera)
    left = np.zeros((frames, scenario.camera.height, scenario.camera.width), np.uint8)
    right = np.zeros_like(left)
    for i, pose in enumerate(g.poses_at(times)):
        views.set_pose(pose)
        left[i] = cv2.cvtColor(views.color("left"), cv2.COLOR_RGB2GRAY)
        right[i] = cv2.cvtColor(views.color("right"), cv2.COLOR_RGB2GRAY)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, left=left, right=right, times=times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory", default="LRU")
    parser.add_argument("--frames", type=int, default=450)
    parser.add_argument("--renderer", default="vtk", choices=RENDER_ENGINES)
    parser.add_argument("--frames-file", type=Path)
    args = parser.parse_args()
    path = args.frames_file or ROOT / "out" / f"slam_frames_{args.trajectory}_{args.frames}_{args.renderer}.npz"
    if not path.exists():
        print(f"rendering {args.frames} frames along {args.trajectory} into {path}", file=sys.stderr)
        render_frames(args.trajectory, args.frames, args.renderer, path)
    frames = dict(np.load(path))
    camera = CameraConfig()
    slam = StereoSlam(stereo_rig(camera), seed=0, camera_mount=left_camera_pose(camera).GetAsMatrix4())
    stages, digest = {}, hashlib.sha256()
    for i, t in enumerate(frames["times"]):
        result = slam.process(i, float(t), frames["left"][i], frames["right"][i])
        for stage, seconds in result.timings.items():
            stages.setdefault(stage, []).append(seconds)
        for array in (result.T_MC, result.ids, result.uv):
            digest.update(np.ascontiguousarray(array).tobytes())
    n = len(frames["times"])
    medians = ", ".join(f"{k} {1e3 * np.median(stages[k]):.2f}" for k in ("detection", "stereo", "tracking", "total"))
    print(f"{n} frames along {args.trajectory} ({args.renderer}), median ms per frame: {medians}; back end "
          f"{1e3 * np.sum(stages.get('backend', [0.0])) / n:.2f} ms mean per frame; mean total "
          f"{1e3 * np.mean(stages['total']):.2f} ms; output hash {digest.hexdigest()[:16]}")


if __name__ == "__main__":
    main()
