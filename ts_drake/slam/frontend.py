"""Front end: ORB features spread as ORB-SLAM2 spreads them (orb.py), stereo matching along rows with a
depth-edge check, or the RGB-D depth lookup (stereo_matching.py): a frame's Features."""

import time
from dataclasses import dataclass

import cv2

from ts_drake.ranges import Range, closed, positive
from ts_drake.slam.camera_model import StereoRig
from ts_drake.slam.frame import Features
from ts_drake.slam.orb import OrbExtractor
from ts_drake.slam.stereo_matching import depth_from_image, stereo_match


@dataclass
class FrontEndConfig:
    # ORB: features per image, pyramid scale factor and levels (paper: 800, 1.15, 12).
    n_features: int = 800
    scale_factor: float = 1.15
    n_levels: int = 12
    # FAST threshold of the ORB detector.
    fast_threshold: int = 12
    # Distribution (ORB-SLAM2's): corners the detector offers per feature of a level's quota, from
    # which a quadtree keeps the strongest of each cell; and the radius [px at the level's scale]
    # within which a corner duplicates one kept on a finer level.
    candidates_per_feature: int = 5
    duplicate_px: float = 1.5
    # Stereo: row tolerance at level 0 [px], Hamming threshold, depth range [m].
    stereo_row_tolerance: float = 2.0
    stereo_max_hamming: int = 75
    min_depth: float = 0.25
    max_depth: float = 20.0
    # Sub-pixel refinement (Lucas-Kanade from the descriptor match): half window [px],
    # largest accepted drift off the row [px] and largest shift from the match [px].
    refine_half_window: int = 7
    refine_max_row_drift: float = 0.5
    refine_max_shift: float = 3.0
    # Largest left -> right -> left round-trip error of an accepted match [px].
    refine_max_round_trip: float = 0.2
    # Depth-edge check: the refinement is repeated with this half window [px] (0: no check), and
    # the match is rejected when the two disagree by more than refine_max_window_disagreement [px]
    # (a window that straddles a depth edge is pulled towards the other surface; a small one less).
    refine_check_half_window: int = 3
    refine_max_window_disagreement: float = 0.5
    # The range of each number (ts_drake/ranges.py).
    RANGES = {
        "n_features": closed(1, 20000), "scale_factor": Range(1, 2, low_open=True), "n_levels": closed(1, 32),
        "fast_threshold": closed(1, 254), "candidates_per_feature": closed(1, 100),
        "duplicate_px": closed(0, 100, " px"),
        "stereo_row_tolerance": closed(0, 100, " px"), "stereo_max_hamming": closed(0, 256),
        "min_depth": closed(0.01, 100, " m"), "max_depth": positive(1000, " m"),
        "refine_half_window": closed(1, 50, " px"), "refine_max_row_drift": closed(0, 100, " px"),
        "refine_max_shift": closed(0, 100, " px"), "refine_max_round_trip": closed(0, 100, " px"),
        "refine_check_half_window": closed(0, 50, " px"), "refine_max_window_disagreement": closed(0, 100, " px"),
    }


class FrontEnd:
    """ORB on one image (RGB-D) or both (stereo), then depth: one call per frame."""

    def __init__(self, rig: StereoRig, config: FrontEndConfig):
        self.rig, self.config = rig, config
        self.extractor = OrbExtractor(config)

    def process(self, left_gray, right_gray=None, depth_image=None):
        """Features of the left image with stereo (or RGB-D) depth; `timings` has the stage seconds."""
        start = time.perf_counter()
        if right_gray is not None:
            # The two images already take the two cores: OpenCV's own threads would only contend with them (16.3
            # against 13.2 ms a pair after a render, docs/performance.md). Its results do not depend on them.
            threads = cv2.getNumThreads()
            cv2.setNumThreads(1)
            try:
                left, right = self.extractor.extract(left_gray, right_gray)
            finally:
                cv2.setNumThreads(threads)
            detected = time.perf_counter()
            u_right, depth = stereo_match(left_gray, right_gray, left, right, self.rig, self.config)
        else:
            (left,) = self.extractor.extract(left_gray)
            detected = time.perf_counter()
            u_right, depth = depth_from_image(left[0], depth_image, self.rig, self.config)
        self.timings = {"detection": detected - start, "stereo": time.perf_counter() - detected}
        uv, octave, descriptors = left
        return Features(uv.astype(float), octave, descriptors, u_right, depth)
