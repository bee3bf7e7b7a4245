#!/usr/bin/env python3
"""Render time per camera frame along a template, and the cost of the closed loop with cameras.

Usage: scripts/bench_render.py [--trajectory LRU] [--frames 200] [--width 640 --height 480]
                               [--renderers vtk gl moderngl] [--cost | --fidelity | --sharpness]

Prints medians, for each render engine: a stereo colour pair, and an RGB-D colour + depth
pair, rendered at poses spread along the template; then a PO run with the cameras on
(rendered inside the diagram at the camera rate) and its wall time per simulated second.
Each engine runs in a fresh process (GLX and EGL contexts do not mix in one process).

--cost says where the time of one colour image goes instead, for each of --renderers: the
same views with the engine's default lights, with one and three of them, with the world's
textures cut to 128 x 128 texels or removed, without the walls (the floor and ceiling alone:
every pixel drawn exactly once), looking at nothing (outside the world: the fixed cost of a
render), with one llvmpipe thread, and at a quarter of the pixels.

--fidelity checks the images of each of --renderers instead: along every template, a view
every 0.5 m, both cameras: the fewest and median ORB keypoints (the SLAM's FAST threshold and
pyramid, uncapped: the front end keeps at most 800) and the darkest and brightest mean grey level.

--sharpness compares how sharp the images of each of --renderers are, with each of --anisotropy for
moderngl: along every template, a view every 2 m, both cameras: the median variance of the grey image's
Laplacian (VTK's bilinear textures without mipmaps are the reference) and the median ORB keypoints.
"""

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from ts_drake.child_process import in_fresh_process
from ts_drake.scenario import load_scenario, world_sdf
from ts_drake.sensors.camera import RENDER_ENGINES, CameraConfig
from ts_drake.simulation import run
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.world.views import CameraViews

ROOT = Path(__file__).resolve().parents[1]


def median_ms(samples):
    return 1e3 * float(np.median(samples))


def render_seconds(views, poses, render):
    """Wall seconds of `render()` at each pose, after one untimed render (the first loads the textures)."""
    views.set_pose(poses[0])
    render()
    samples = []
    for pose in poses:
        views.set_pose(pose)
        start = time.perf_counter()
        render()
        samples.append(time.perf_counter() - start)
    return samples


def pair_render(views, mode):
    """A call that renders one frame of the rig: the stereo colour pair, or RGB-D colour and depth."""
    def render():
        views.color()
        views.color("right") if mode == "stereo" else views.depth()

    return render


def bench(args, renderer):
    size = f"width: {args.width}, height: {args.height}, renderer: {renderer}"
    scenario = load_scenario(None, f"{{trajectory: {{name: {args.trajectory}}}, camera: {{{size}}}}}")
    g = make_trajectory(scenario.trajectory)
    poses = g.poses_at(np.linspace(0, g.duration, args.frames))

    for mode in ("stereo", "rgbd"):
        views = CameraViews(world_sdf(scenario), CameraConfig(mode=mode, width=args.width, height=args.height,
                                                              renderer=renderer))
        samples = render_seconds(views, poses, pair_render(views, mode))
        what = "stereo colour pair" if mode == "stereo" else "RGB-D colour + depth"
        print(f"{renderer}: {what} {args.width}x{args.height}: median {median_ms(samples):.1f} ms/frame "
              f"(p90 {1e3 * np.percentile(samples, 90):.1f} ms) over {len(samples)} frames")

    scenario = load_scenario(None, f"{{method: po, trajectory: {{name: {args.trajectory}}}, "
                                   f"camera: {{enabled: 'on', {size}}}, outputs: {{replay: false, plots: false}}}}")
    m = run(scenario, progress=True).metrics
    print(f"{renderer}: PO closed loop with stereo rendering at {scenario.camera.rate_hz:g} Hz: "
          f"render {m['render_ms_median']:.1f} ms/frame (median of {m['frames']}), "
          f"{m['wall_time_s'] / m['sim_time_s']:.2f} wall s per sim s")


def left_view_ms(poses, world, config, lights=None, env=None):
    """Median ms of one left colour image at `poses`, with the first `lights` of the engine's (None: all), in
    a fresh process: `env` is set before the render engine starts."""
    os.environ.update(env or {})
    from ts_drake.sensors.camera import make_render_engine, room_lights

    chosen = None if lights is None else room_lights(camera_fill=config.renderer != "gl")[:lights]
    if config.renderer == "moderngl":
        views = CameraViews(world, config, lights=chosen)
    else:
        views = CameraViews(world, config, make_render_engine(config.renderer, chosen))
    return median_ms(render_seconds(views, poses, views.color))


def world_copy(world_sdf, folder, name):
    """A copy of the world's folder in `folder`/`name`; returns (its SDF, its folder)."""
    copy = Path(folder) / name
    shutil.copytree(Path(world_sdf).parent, copy)
    return copy / Path(world_sdf).name, copy


def with_small_textures(world_sdf, folder, texels=128):
    """A copy of the world in `folder` whose textures are cut to `texels` x `texels`."""
    import cv2

    sdf, copy = world_copy(world_sdf, folder, "small_textures")
    for png in (copy / "textures").glob("*.png"):
        cv2.imwrite(str(png), cv2.resize(cv2.imread(str(png)), (texels, texels), interpolation=cv2.INTER_AREA))
    return sdf


def without_textures(world_sdf, folder):
    """A copy of the world whose materials have no texture maps (white, lit the same)."""
    sdf, copy = world_copy(world_sdf, folder, "untextured")
    mtl = copy / "building.mtl"
    mtl.write_text("".join(line for line in mtl.read_text().splitlines(True) if not line.startswith("map_Kd")))
    return sdf


def without_walls(world_sdf, folder):
    """A copy of the world with its floor and ceiling only: each pixel is drawn once, with no overdraw."""
    sdf, copy = world_copy(world_sdf, folder, "no_walls")
    obj, lines, wall = copy / "building.obj", [], False
    for line in obj.read_text().splitlines(True):
        wall = line.split()[1].startswith("wall") if line.startswith("usemtl") else wall
        if not (wall and line.startswith("f ")):
            lines.append(line)
    obj.write_text("".join(lines))
    return sdf


def cost(args):
    scenario = load_scenario(None, f"{{trajectory: {{name: {args.trajectory}}}}}")
    g = make_trajectory(scenario.trajectory)
    poses = g.poses_at(np.linspace(0, g.duration, args.frames))
    nowhere = poses + [1000.0, 1000.0, 0.0]  # outside the world: nothing within the far clip
    world = world_sdf(scenario)
    print(f"one left colour image, {args.width} x {args.height} unless stated, median over {args.frames} "
          f"views along {args.trajectory}:")
    with tempfile.TemporaryDirectory() as folder:
        # The changed worlds serve every engine: made once.
        small, untextured, no_walls = (make(world, folder) for make in (with_small_textures, without_textures,
                                                                         without_walls))
        for renderer in args.renderers:
            full = CameraConfig(width=args.width, height=args.height, renderer=renderer)
            quarter = CameraConfig(width=args.width // 2, height=args.height // 2, renderer=renderer)
            variants = [("the default lights", (poses, world, full)),
                        ("one light", (poses, world, full, 1)),
                        ("three lights", (poses, world, full, 3)),
                        ("textures 128 x 128", (poses, small, full)),
                        ("no textures", (poses, untextured, full)),
                        ("no walls (floor and ceiling only)", (poses, no_walls, full)),
                        ("looking at nothing", (nowhere, world, full)),
                        ("one llvmpipe thread", (poses, world, full, None, {"LP_NUM_THREADS": "1"})),
                        (f"{quarter.width} x {quarter.height}", (poses, world, quarter))]
            for name, variant in variants:
                print(f"  {renderer}, {name}: {in_fresh_process(left_view_ms, *variant):.1f} ms", flush=True)


def fidelity_rows(renderer, spacing=0.5):
    """Per template: (name, views, fewest and median ORB keypoints, lowest and highest mean grey) of both cameras."""
    import cv2

    from ts_drake.slam.frontend import FrontEndConfig
    from ts_drake.trajectory.templates import TEMPLATES

    orb_config = FrontEndConfig()
    orb = cv2.ORB_create(nfeatures=10**6, scaleFactor=orb_config.scale_factor,
                         nlevels=orb_config.n_levels, fastThreshold=orb_config.fast_threshold)
    views = CameraViews(world_sdf(load_scenario(None, "")), CameraConfig(renderer=renderer))
    rows = []
    for name in TEMPLATES:
        g = make_trajectory(load_scenario(None, f"{{trajectory: {{name: {name}}}}}").trajectory)
        counts, greys = [], []
        for pose in g.poses_every(spacing):
            views.set_pose(pose)
            for side in ("left", "right"):
                grey = cv2.cvtColor(views.color(side), cv2.COLOR_RGB2GRAY)
                counts.append(len(orb.detect(grey)))
                greys.append(grey.mean())
        rows.append((name, len(counts) // 2, min(counts), float(np.median(counts)), min(greys), max(greys)))
    return rows


def sharpness_rows(renderer, anisotropy, spacing=2.0):
    """(views, median Laplacian variance, median ORB keypoints) of both cameras along every template."""
    import cv2

    from ts_drake.slam.frontend import FrontEndConfig
    from ts_drake.trajectory.templates import TEMPLATES

    orb_config = FrontEndConfig()
    orb = cv2.ORB_create(nfeatures=10**6, scaleFactor=orb_config.scale_factor,
                         nlevels=orb_config.n_levels, fastThreshold=orb_config.fast_threshold)
    config = CameraConfig(renderer=renderer, texture_anisotropy=anisotropy)
    views = CameraViews(world_sdf(load_scenario(None, "")), config)
    laplacian, counts = [], []
    for name in TEMPLATES:
        g = make_trajectory(load_scenario(None, f"{{trajectory: {{name: {name}}}}}").trajectory)
        for pose in g.poses_every(spacing):
            views.set_pose(pose)
            for side in ("left", "right"):
                grey = cv2.cvtColor(views.color(side), cv2.COLOR_RGB2GRAY)
                laplacian.append(cv2.Laplacian(grey, cv2.CV_64F).var())
                counts.append(len(orb.detect(grey)))
    return len(counts), float(np.median(laplacian)), float(np.median(counts))


def sharpness(args):
    print("| renderer | texture anisotropy | images | median Laplacian variance | median ORB keypoints |")
    print("|---|---|---|---|---|")
    for renderer in args.renderers:
        for anisotropy in (args.anisotropy if renderer == "moderngl" else [1.0]):
            n, lap, orb = in_fresh_process(sharpness_rows, renderer, anisotropy)
            shown = f"{anisotropy:g}" if renderer == "moderngl" else "-"
            print(f"| {renderer} | {shown} | {n} | {lap:.0f} | {orb:.0f} |", flush=True)


def fidelity(args):
    print("| renderer | template | views | fewest ORB keypoints | median | darkest mean grey | brightest |")
    print("|---|---|---|---|---|---|---|")
    for renderer in args.renderers:
        for name, n, fewest, median, dark, bright in in_fresh_process(fidelity_rows, renderer):
            print(f"| {renderer} | {name} | {n} | {fewest} | {median:.0f} | {dark:.0f} | {bright:.0f} |", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory", default="LRU")
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--renderers", nargs="+", choices=RENDER_ENGINES, default=["vtk"])
    parser.add_argument("--cost", action="store_true", help="where one image's render time goes")
    parser.add_argument("--fidelity", action="store_true", help="ORB keypoints and brightness along every template")
    parser.add_argument("--sharpness", action="store_true", help="Laplacian variance along every template")
    parser.add_argument("--anisotropy", nargs="+", type=float, default=[1.0],
                        help="moderngl's camera.texture_anisotropy values for --sharpness")
    args = parser.parse_args()
    if args.cost or args.fidelity or args.sharpness:
        (cost if args.cost else fidelity if args.fidelity else sharpness)(args)
        return
    for renderer in args.renderers:
        in_fresh_process(bench, args, renderer)


if __name__ == "__main__":
    main()
