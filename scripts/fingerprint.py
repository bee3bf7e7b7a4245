#!/usr/bin/env python3
"""Hashes of each stage's output for fixed inputs: the same bits on two processors, or the stage that differs.

Usage: scripts/fingerprint.py [--renderers vtk moderngl] [--save] [--compare]

Stages, each on inputs that do not depend on the stage before where that can be had:
- render/<engine>: the colour images (both cameras) and the left depth image of ten fixed views along LRU;
- orb/textures: the SLAM's ORB keypoints and descriptors of the world's first ten texture images (committed
  files, the same on every machine);
- orb/<engine>: the same of the rendered views' grey images;
- slam/<engine>: the SLAM's poses, track ids and keypoints over a 2 s run (60 stereo frames along LRU).

--save writes the record to docs/results/fingerprints/<processor>.json (it names the CPU); --compare prints,
for each committed record of another processor, the stages whose hashes differ from this machine's.
"""

import argparse
import hashlib
import json
import re
from pathlib import Path

import cv2
import numpy as np

from ts_drake.bench.provenance import commit, cpu_model
from ts_drake.child_process import in_fresh_process
from ts_drake.sensors.camera import RENDER_ENGINES

ROOT = Path(__file__).resolve().parents[1]

RECORDS = ROOT / "docs" / "results" / "fingerprints"
TEXTURES = ROOT / "models" / "world" / "corridors" / "textures"
VIEWS = 10
SLAM_FRAMES = 60


def digest(*arrays):
    h = hashlib.sha256()
    for array in arrays:
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()[:16]


def orb_digest(grays):
    from ts_drake.slam.frontend import FrontEndConfig
    from ts_drake.slam.orb import OrbExtractor

    extractor = OrbExtractor(FrontEndConfig())
    return digest(*[a for gray in grays for a in extractor.extract(gray)[0]])


def texture_stage():
    paths = sorted(TEXTURES.glob("*.png"))[:VIEWS]
    return {"orb/textures": orb_digest([cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in paths])}


def engine_stages(renderer):
    """The render, ORB and SLAM hashes of one engine (run in a fresh process: one GL context kind each)."""
    from ts_drake.scenario import load_scenario, world_sdf
    from ts_drake.sensors.camera import left_camera_pose
    from ts_drake.slam.camera_model import stereo_rig
    from ts_drake.slam.estimator import StereoSlam
    from ts_drake.trajectory.desired import make_trajectory
    from ts_drake.world.views import CameraViews

    scenario = load_scenario(None, f"{{trajectory: {{name: LRU}}, camera: {{renderer: {renderer}}}}}")
    g = make_trajectory(scenario.trajectory)
    views = CameraViews(world_sdf(scenario), scenario.camera)
    images, greys = [], []
    for pose in g.poses_at(np.linspace(0.0, g.duration, VIEWS, endpoint=False)):
        views.set_pose(pose)
        left, right = views.color("left"), views.color("right")
        images += [left, right, views.depth("left")]
        greys.append(cv2.cvtColor(left, cv2.COLOR_RGB2GRAY))
    times = np.arange(SLAM_FRAMES) / scenario.camera.rate_hz
    camera = scenario.camera
    slam = StereoSlam(stereo_rig(camera), seed=0, camera_mount=left_camera_pose(camera).GetAsMatrix4())
    outputs = []
    for i, (t, pose) in enumerate(zip(times, g.poses_at(times))):
        views.set_pose(pose)
        left, right = (cv2.cvtColor(views.color(side), cv2.COLOR_RGB2GRAY) for side in ("left", "right"))
        result = slam.process(i, float(t), left, right)
        outputs += [result.T_MC, result.ids, result.uv]
    return {f"render/{renderer}": digest(*images), f"orb/{renderer}": orb_digest(greys),
            f"slam/{renderer}": digest(*outputs), f"device/{renderer}": views.render_device}


def slug(text):
    return re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--renderers", nargs="+", choices=RENDER_ENGINES, default=["vtk", "moderngl"])
    parser.add_argument("--save", action="store_true", help="write docs/results/fingerprints/<processor>.json")
    parser.add_argument("--compare", action="store_true", help="the stages that differ from other processors")
    args = parser.parse_args()
    stages = texture_stage()
    for renderer in args.renderers:
        stages.update(in_fresh_process(engine_stages, renderer))
    record = {"cpu": cpu_model(), "commit": commit(), "stages": stages}
    print(f"processor: {record['cpu']} (commit {record['commit']})")
    for stage, value in stages.items():
        print(f"  {stage:18s} {value}")
    if args.save:
        RECORDS.mkdir(parents=True, exist_ok=True)
        path = RECORDS / f"{slug(record['cpu'])}.json"
        path.write_text(json.dumps(record, indent=2) + "\n")
        print(f"saved {path.relative_to(ROOT)}")
    if args.compare:
        for path in sorted(RECORDS.glob("*.json")):
            other = json.loads(path.read_text())
            if other["cpu"] == record["cpu"]:
                continue
            differ = [s for s in stages if not s.startswith("device/") and s in other["stages"]
                      and other["stages"][s] != stages[s]]
            same = [s for s in stages if not s.startswith("device/") and other["stages"].get(s) == stages[s]]
            print(f"against {other['cpu']} (commit {other['commit']}): differ: {', '.join(differ) or 'none'}; "
                  f"same: {', '.join(same) or 'none'}")


if __name__ == "__main__":
    main()
