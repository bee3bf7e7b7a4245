#!/usr/bin/env python3
"""The stereo pair the SLAM receives, side by side at half size: the picture of the world in docs/results.md.

Usage: analysis/stereo_pair.py [--trajectory LRU] [--time 30] [--out docs/images/stereo_pair.png]

The robot stands on the desired path at --time (no controller), in the default scenario's world and camera.
"""

import argparse
from pathlib import Path

import cv2
import numpy as np

from ts_drake.scenario import load_scenario, world_sdf
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.world.views import CameraViews

ROOT = Path(__file__).resolve().parents[1]
GAP_PX = 4  # white between the two images


def stereo_pair(template, t):
    """The left and right RGB images at g*(t) of `template`, side by side at half size."""
    scenario = load_scenario(None, f"{{trajectory: {{name: {template}}}}}")
    views = CameraViews(world_sdf(scenario), scenario.camera)
    views.set_pose(make_trajectory(scenario.trajectory).pose(t))
    half = [cv2.resize(views.color(side), None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
            for side in ("left", "right")]
    gap = np.full((half[0].shape[0], GAP_PX, 3), 255, np.uint8)
    return np.hstack([half[0], gap, half[1]])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory", default="LRU", help="the template (default: LRU)")
    parser.add_argument("--time", type=float, default=30.0, help="the time on g*(t) [s] (default: 30)")
    parser.add_argument("--out", default=str(ROOT / "docs" / "images" / "stereo_pair.png"), help="the PNG")
    args = parser.parse_args()
    cv2.imwrite(args.out, cv2.cvtColor(stereo_pair(args.trajectory, args.time), cv2.COLOR_RGB2BGR))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
