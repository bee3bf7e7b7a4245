#!/usr/bin/env python3
"""The SLAM front end against the rendered truth: distinct keypoints and stereo disparity errors.

Usage: scripts/bench_frontend.py [--spacing 0.5] [--templates STT LRU ...] [--views-file out/...npz]
                                 [--scenario-text "{slam: {estimator: {frontend: {n_features: 1000}}}}"]

Renders the left and right colour images and the left depth image at a pose every --spacing
metres along every template (cached in --views-file, so a later run, on another version of the
front end, sees the same pixels), runs the front end on each pair and prints, per template and
in all:

- keypoints per view, and distinct ones: keypoints with no other keypoint within 1.5 px;
- stereo matches per view (and distinct ones), and the fraction of them whose disparity is off
  by more than 1 px against the rendered depth, overall and for matches near a depth edge (a
  disparity step of more than 1 px inside the 15 x 15 window around the keypoint: the
  Lucas-Kanade refinement's window then straddles the edge).

The errors are ts_drake.slam.frontend_truth's: the smallest within the keypoint's precision
(scale^octave px, at least 1) of its pixel, so a keypoint on an occluding contour is right when
it matches either surface; the last column takes the keypoint's own pixel alone. Matches next to
pixels beyond the far clip (no true depth) are left out; the "no truth" column counts them.
"""

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

from ts_drake.scenario import load_scenario, world_sdf
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.frontend import FrontEnd
from ts_drake.slam.frontend_truth import OFF_PX, disparity_errors, distinct_count
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.trajectory.templates import TEMPLATES
from ts_drake.world.views import CameraViews

ROOT = Path(__file__).resolve().parents[1]

COLUMNS = ("keypoints", "distinct", "matches", "distinct matches", "errors", "centre", "edge")


def render_views(templates, spacing, path):
    """Grey left/right images and left depth at a pose every `spacing` m of each template, saved to `path`."""
    scenario = load_scenario(None, "")
    views = CameraViews(world_sdf(scenario), scenario.camera)
    left, right, depth, names = [], [], [], []
    for name in templates:
        g = make_trajectory(load_scenario(None, f"{{trajectory: {{name: {name}}}}}").trajectory)
        for pose in g.poses_every(spacing):
            views.set_pose(pose)
            left.append(cv2.cvtColor(views.color("left"), cv2.COLOR_RGB2GRAY))
            right.append(cv2.cvtColor(views.color("right"), cv2.COLOR_RGB2GRAY))
            depth.append(views.depth("left"))
        names += [name] * (len(left) - len(names))
        print(f"rendered {name}: {names.count(name)} views", file=sys.stderr, flush=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, left=np.array(left), right=np.array(right), depth=np.array(depth),
                        names=np.array(names))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spacing", type=float, default=0.5, help="metres of path between views")
    parser.add_argument("--templates", nargs="+", default=list(TEMPLATES), choices=list(TEMPLATES))
    parser.add_argument("--views-file", type=Path)
    parser.add_argument("--scenario-text", default="",
                        help="scenario overrides (the front end's: slam.estimator.frontend)")
    args = parser.parse_args()
    path = args.views_file or ROOT / "out" / f"frontend_views_{'_'.join(args.templates)}_{args.spacing}.npz"
    if not path.exists():
        render_views(args.templates, args.spacing, path)
    views = np.load(path)
    scenario = load_scenario(None, args.scenario_text)
    rig = stereo_rig(scenario.camera)
    front_end = FrontEnd(rig, scenario.slam.estimator.frontend)
    rows = {}
    for left, right, depth, name in zip(views["left"], views["right"], views["depth"], views["names"]):
        features = front_end.process(left, right)
        errors, centre_errors, near_edge = disparity_errors(features, depth, rig.fx_baseline,
                                                            front_end.config)
        row = rows.setdefault(str(name), {key: [] for key in COLUMNS})
        row["keypoints"].append(len(features))
        row["distinct"].append(distinct_count(features.uv))
        row["matches"].append(len(errors))
        row["distinct matches"].append(distinct_count(features.uv[np.isfinite(features.u_right)]))
        row["errors"].append(errors)
        row["centre"].append(centre_errors)
        row["edge"].append(near_edge)
    print("| template | views | keypoints (median) | distinct | stereo matches | distinct | off > 1 px "
          "| near an edge | off > 1 px near an edge | off > 1 px elsewhere | off > 1 px at the keypoint's own pixel "
          "| no truth |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    everything = {key: [] for key in COLUMNS}
    for name, row in list(rows.items()) + [("all", everything)]:
        if name != "all":
            for key, values in row.items():
                everything[key] += values
        errors, edge = np.concatenate(row["errors"]), np.concatenate(row["edge"])
        known = np.isfinite(errors)
        errors, edge = errors[known], edge[known]
        off = errors > OFF_PX
        centre_off = np.concatenate(row["centre"])[known] > OFF_PX
        print(f"| {name} | {len(row['keypoints'])} | {np.median(row['keypoints']):.0f} "
              f"| {np.median(row['distinct']):.0f} | {np.median(row['matches']):.0f} "
              f"| {np.median(row['distinct matches']):.0f} | {100 * off.mean():.1f} % "
              f"| {100 * edge.mean():.1f} % | {100 * off[edge].mean():.1f} % | {100 * off[~edge].mean():.1f} % "
              f"| {100 * centre_off.mean():.1f} % | {100 * (1 - known.mean()):.1f} % |", flush=True)


if __name__ == "__main__":
    main()
