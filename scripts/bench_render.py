#!/usr/bin/env python3
"""Render time per camera frame along a template, and the cost of the closed loop with cameras.

Usage: scripts/bench_render.py [--trajectory LRU] [--frames 200] [--width 640 --height 480]
                               [--renderers vtk gl]

Prints medians, for each render engine: a stereo colour pair, and an RGB-D colour + depth
pair, rendered at poses spread along the template; then a PO run with the cameras on
(rendered inside the diagram at the camera rate) and its wall time per simulated second.
Each engine runs in a fresh process (GLX and EGL contexts do not mix in one process).
"""

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from ts_drake.child_process import in_fresh_process  # noqa: E402
from ts_drake.scenario import load_scenario, world_sdf  # noqa: E402
from ts_drake.sensors.camera import RENDER_ENGINES, CameraConfig  # noqa: E402
from ts_drake.simulation import run  # noqa: E402
from ts_drake.trajectory.desired import make_trajectory  # noqa: E402
from ts_drake.world.views import CameraViews  # noqa: E402


def median_ms(samples):
    return 1e3 * float(np.median(samples))


def bench(args, renderer):
    size = f"width: {args.width}, height: {args.height}, renderer: {renderer}"
    scenario = load_scenario(None, f"{{trajectory: {{name: {args.trajectory}}}, camera: {{{size}}}}}")
    g = make_trajectory(scenario.trajectory)
    poses = g.poses_at(np.linspace(0, g.duration, args.frames))

    for mode in ("stereo", "rgbd"):
        views = CameraViews(world_sdf(scenario), CameraConfig(mode=mode, width=args.width, height=args.height,
                                                              renderer=renderer))
        views.set_pose(poses[0])
        views.color()  # the first render loads the textures
        samples = []
        for pose in poses:
            views.set_pose(pose)
            start = time.perf_counter()
            views.color()
            views.color("right") if mode == "stereo" else views.depth()
            samples.append(time.perf_counter() - start)
        what = "stereo colour pair" if mode == "stereo" else "RGB-D colour + depth"
        print(f"{renderer}: {what} {args.width}x{args.height}: median {median_ms(samples):.1f} ms/frame "
              f"(p90 {1e3 * np.percentile(samples, 90):.1f} ms) over {len(samples)} frames")

    scenario = load_scenario(None, f"{{method: po, trajectory: {{name: {args.trajectory}}}, "
                                   f"camera: {{enabled: 'on', {size}}}, outputs: {{replay: false, plots: false}}}}")
    m = run(scenario, progress=True).metrics
    print(f"{renderer}: PO closed loop with stereo rendering at {scenario.camera.rate_hz:g} Hz: "
          f"render {m['render_ms_median']:.1f} ms/frame (median of {m['frames']}), "
          f"{m['wall_time_s'] / m['sim_time_s']:.2f} wall s per sim s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory", default="LRU")
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--renderers", nargs="+", choices=RENDER_ENGINES, default=["vtk"])
    args = parser.parse_args()
    for renderer in args.renderers:
        in_fresh_process(bench, args, renderer)


if __name__ == "__main__":
    main()
