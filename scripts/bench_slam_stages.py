#!/usr/bin/env python3
"""Each compiled or restructured SLAM stage against the implementation it replaced, on the same inputs.

Usage: scripts/bench_slam_stages.py [--frames-file out/slam_frames_LRU_450_vtk.npz] [--every 5]

On pre-rendered frames of LRU (scripts/bench_slam_offline.py makes them), times per call, median ms:
the feature distribution (numpy, as first written, against compiled), ORB on one image (one OpenCV call
over the pyramid, then the compiled distribution and the descriptors, against level by level on one pyramid),
ORB on the stereo pair with OpenCV's own threads on and off, the projection search (scipy's KD-tree
against compiled) and motion-only bundle adjustment (numpy against compiled), the last two on the
inputs the estimator gives them along the frames. Each pair must give the same output; the script
checks that too. The replaced implementations are the tests' references (tests/reference_*.py).
"""

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the replaced code: tests/reference_*.py

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import reference_distribution  # noqa: E402
import reference_pose_optimization  # noqa: E402
import reference_search  # noqa: E402

from ts_drake.sensors.camera_config import CameraConfig, left_camera_mount_matrix  # noqa: E402
from ts_drake.slam import pose_optimization, search  # noqa: E402
from ts_drake.slam.camera_model import stereo_rig  # noqa: E402
from ts_drake.slam.distribution import distribute  # noqa: E402
from ts_drake.slam.estimator import StereoSlam  # noqa: E402


def one_orb_call(orb, extractor, gray):
    """ORB on one image as first computed: one OpenCV call over the pyramid, the (compiled) distribution, then
    the descriptors of the kept corners."""
    config = extractor.config
    keypoints = orb.detect(gray, None)
    keep = distribute(keypoints, extractor.quotas, config.scale_factor, config.duplicate_px)
    keypoints, descriptors = orb.compute(gray, [keypoints[i] for i in keep])
    return cv2.KeyPoint_convert(keypoints), np.array([k.octave for k in keypoints], int), descriptors


def timed(fn, *args):
    start = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - start


def same(a, b):
    """Equal outputs: arrays, or tuples and lists of them."""
    if isinstance(a, (tuple, list)):
        return isinstance(b, (tuple, list)) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return np.array_equal(a, b)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames-file", type=Path, default=ROOT / "out" / "slam_frames_LRU_450_vtk.npz")
    parser.add_argument("--every", type=int, default=5, help="use every n-th frame for the ORB stages")
    args = parser.parse_args()
    if not args.frames_file.exists():
        sys.exit(f"no {args.frames_file}: run scripts/bench_slam_offline.py first, which renders it")
    frames = dict(np.load(args.frames_file))
    camera = CameraConfig()
    slam = StereoSlam(stereo_rig(camera), seed=0, camera_mount=left_camera_mount_matrix(camera))
    config, extractor = slam.config.frontend, slam.frontend.extractor
    times = {name: ([], []) for name in ("distribution (one image)", "ORB (one image)", "ORB (stereo pair)",
                                         "projection search", "motion-only bundle adjustment")}
    identical = {name: True for name in times}
    orb = cv2.ORB_create(nfeatures=config.candidates_per_feature * config.n_features,
                         scaleFactor=config.scale_factor, nlevels=config.n_levels, fastThreshold=config.fast_threshold)

    def record(name, before, after):
        (a, ta), (b, tb) = before, after
        times[name][0].append(ta)
        times[name][1].append(tb)
        identical[name] &= same(a, b)

    for i in range(0, len(frames["times"]), args.every):
        left, right = frames["left"][i], frames["right"][i]
        keypoints = orb.detect(left, None)
        dist_args = (keypoints, extractor.quotas, config.scale_factor, config.duplicate_px)
        record("distribution (one image)", timed(reference_distribution.distribute, *dist_args),
               timed(distribute, *dist_args))
        record("ORB (one image)", timed(one_orb_call, orb, extractor, left),
               timed(extractor._one, extractor._orbs[0], left))
        threads = cv2.getNumThreads()
        both = timed(extractor.extract, left, right)
        cv2.setNumThreads(1)
        one = timed(extractor.extract, left, right)
        cv2.setNumThreads(threads)
        record("ORB (stereo pair)", both, one)

    # The tracking stages on the inputs the estimator gives them, frame after frame.
    original_search, original_refine = search.match_by_projection, pose_optimization.refine_pose_stereo
    tracking = sys.modules["ts_drake.slam.tracking"]

    def both_searches(*call):
        result = timed(original_search, *call)
        record("projection search", timed(reference_search.match_by_projection, *call), result)
        return result[0]

    def both_refinements(*call):
        result = timed(original_refine, *call)
        record("motion-only bundle adjustment", timed(reference_pose_optimization.refine_pose_stereo, *call), result)
        return result[0]

    tracking.match_by_projection, tracking.refine_pose_stereo = both_searches, both_refinements
    for i, t in enumerate(frames["times"]):
        slam.process(i, float(t), frames["left"][i], frames["right"][i])
    print(f"{len(frames['times'])} frames along {args.frames_file.stem}; median ms per call")
    print("| stage | before | after | same output |\n|---|---|---|---|")
    for name, (before, after) in times.items():
        print(f"| {name} | {1e3 * np.median(before):.2f} | {1e3 * np.median(after):.2f} | "
              f"{'yes' if identical[name] else 'NO'} |")
    print("(ORB (stereo pair): before with OpenCV's own threads, after without them)")


if __name__ == "__main__":
    main()
