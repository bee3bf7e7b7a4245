"""The VS+ feature tracker: ORB matched between consecutive stereo frames, with no map.

Each frame's features with stereo depth are matched to the previous frame's
within a pixel window (mutual best Hamming distance), and the matches are
checked geometrically by PnP RANSAC of the previous frame's stereo points
against the new pixels, so that the tracker is as good as frame-to-frame
tracking gets. A matched feature keeps its id; every other feature gets a new
one. A feature missed in one frame therefore loses its id for good: with no map
there is nothing to find it again by, which is what makes the paper's VS+ fail.
"""

import time
from dataclasses import dataclass, field

import numpy as np

from ts_drake.checks import positive
from ts_drake.ranges import closed
from ts_drake.slam.camera_model import gray_image
from ts_drake.slam.frontend import FrontEnd, FrontEndConfig
from ts_drake.slam.pose_optimization import estimate_pose
from ts_drake.slam.search import match_by_projection


@dataclass
class FrameTrackerConfig:
    # ORB front end and stereo matching (the SLAM's settings by default).
    frontend: FrontEndConfig = field(default_factory=FrontEndConfig)
    # Search window around a feature's pixel in the previous image [px]; at 30 Hz the
    # image moves about 6 px per frame turning at 0.5 rad/s.
    search_radius_px: float = 15.0
    # Largest Hamming distance of a match.
    max_hamming: int = 64
    # Reprojection bound of a PnP RANSAC inlier [px].
    inlier_threshold_px: float = 2.5
    # Delay from an image's capture to the publication of its features [s] (as the SLAM's).
    latency: float = 0.028
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"search_radius_px": closed(1, 1000, " px"), "max_hamming": closed(0, 256),
              "inlier_threshold_px": closed(0.1, 100, " px"), "latency": closed(0, 1, " s")}


def check_frame_tracker(f: FrameTrackerConfig):
    """ConfigError naming the field (`frame_tracker.`) for a bad value."""
    positive(f.search_radius_px, "frame_tracker.search_radius_px", " [px]")
    positive(f.inlier_threshold_px, "frame_tracker.inlier_threshold_px", " [px]")


@dataclass(frozen=True)
class TrackedFrame:
    """The tracker's output for one frame (OpenCV pixel convention)."""

    ids: np.ndarray
    uv: np.ndarray  # N x 2
    depth: np.ndarray
    p_C: np.ndarray  # N x 3, from stereo
    matched: int  # features that kept their id from the previous frame
    seconds: float


class FrameToFrameTracker:
    def __init__(self, rig, config: FrameTrackerConfig | None = None, seed=0):
        self.rig = rig
        self.config = config or FrameTrackerConfig()
        self.seed = seed
        self.frontend = FrontEnd(rig, self.config.frontend)
        self.reset()

    def reset(self):
        self._previous = None  # (ids, uv, descriptors, p_C) of the last frame
        self._next_id = 0
        self.track_frames = np.zeros(0, np.int64)  # frames each id was tracked for, indexed by id

    def process(self, left, right=None, depth=None):
        start = time.perf_counter()
        left = gray_image(left, "left", self.rig)
        right = None if right is None else gray_image(right, "right", self.rig)
        features = self.frontend.process(left, right, depth)
        keep = np.nonzero(np.isfinite(features.depth))[0]
        uv, descriptors, z = features.uv[keep], features.descriptors[keep], features.depth[keep]
        p_C = self.rig.backproject(uv[:, 0], uv[:, 1], z)
        ids = np.full(len(keep), -1, int)
        matched = 0
        if self._previous is not None and len(keep):
            prev_ids, prev_uv, prev_descriptors, prev_p_C = self._previous
            fi, pi = self._match(features, keep, prev_uv, prev_descriptors, prev_p_C)
            ids[fi] = prev_ids[pi]
            matched = len(fi)
        fresh = ids < 0
        ids[fresh] = np.arange(self._next_id, self._next_id + fresh.sum())
        self._next_id += int(fresh.sum())
        self.track_frames = np.concatenate([self.track_frames, np.zeros(int(fresh.sum()), np.int64)])
        self.track_frames[ids] += 1  # ids are unique within a frame
        self._previous = (ids, uv, descriptors, p_C)
        return TrackedFrame(ids, uv, z, p_C, matched, time.perf_counter() - start)

    def _match(self, features, keep, prev_uv, prev_descriptors, prev_p_C):
        """(indices into the kept features, indices into the previous frame) of the verified matches."""
        cfg = self.config
        subset = _Subset(features.uv[keep], features.descriptors[keep])
        fi, pi = match_by_projection(subset, prev_uv, prev_descriptors,
                                     cfg.search_radius_px, cfg.max_hamming)
        if len(fi) < 6:
            return fi, pi
        # The previous frame's points seen from the new camera: the identity is a good guess at 30 Hz.
        _, inliers = estimate_pose(self.rig, prev_p_C[pi], subset.uv[fi], np.eye(4), cfg.inlier_threshold_px,
                                   seed=self.seed)
        if inliers is None:
            return fi[:0], pi[:0]
        return fi[inliers], pi[inliers]


@dataclass(frozen=True)
class _Subset:
    uv: np.ndarray
    descriptors: np.ndarray

    def __len__(self):
        return len(self.uv)
