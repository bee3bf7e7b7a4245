"""Front end: ORB features with spatial bucketing, stereo matching along rows, depth.

Stereo matching follows ORB-SLAM2: candidates on the same row band of the
rectified right image within the disparity range, best Hamming distance, then
sub-pixel refinement of the match. ORB-SLAM2 refines by SAD with a parabola
fit; on these rendered images that locks to whole pixels (about 0.3 px median
error), so the refinement here is one-dimensional-in-effect Lucas-Kanade, which
is unbiased to about 0.05 px.
"""

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import cv2
import numpy as np

from ts_drake.slam.camera_model import StereoRig


@dataclass
class FrontEndConfig:
    # ORB: features per image, pyramid scale factor and levels (paper: 800, 1.15, 12).
    n_features: int = 800
    scale_factor: float = 1.15
    n_levels: int = 12
    # FAST threshold of the ORB detector.
    fast_threshold: int = 12
    # Bucketing grid: at most n_features / (cols * rows) features per cell, the rest
    # of the budget goes to the strongest remaining features anywhere.
    grid_cols: int = 8
    grid_rows: int = 6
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


@dataclass
class Features:
    """Keypoints of one left image (OpenCV pixel convention)."""

    uv: np.ndarray  # N x 2
    octave: np.ndarray  # N
    descriptors: np.ndarray  # N x 32 uint8
    u_right: np.ndarray  # N, NaN without a stereo match (RGB-D: a virtual right coordinate)
    depth: np.ndarray  # N, NaN without depth

    def __len__(self):
        return len(self.uv)


def _bucket(keypoints, width, height, config):
    """Indices of the keypoints kept: the strongest per grid cell, then the strongest overall."""
    if not keypoints:
        return np.zeros(0, int)
    pts = cv2.KeyPoint_convert(keypoints).astype(float)
    response = np.fromiter((k.response for k in keypoints), float, len(keypoints))
    col = np.minimum((pts[:, 0] * config.grid_cols / width).astype(int), config.grid_cols - 1)
    row = np.minimum((pts[:, 1] * config.grid_rows / height).astype(int), config.grid_rows - 1)
    cell = row * config.grid_cols + col
    order = np.lexsort((-response, cell))  # by cell, strongest first
    sorted_cells = cell[order]
    starts = np.searchsorted(sorted_cells, sorted_cells, side="left")
    rank = np.arange(len(order)) - starts
    quota = max(1, config.n_features // (config.grid_cols * config.grid_rows))
    kept = order[rank < quota]
    rest = order[rank >= quota]
    rest = rest[np.argsort(-response[rest], kind="stable")]
    return np.concatenate([kept, rest[: max(0, config.n_features - len(kept))]])


class OrbExtractor:
    """ORB on one or two images (the two in parallel threads: OpenCV releases the GIL)."""

    def __init__(self, config: FrontEndConfig, width, height):
        self.config = config
        self.width, self.height = width, height
        self._orbs = [cv2.ORB_create(nfeatures=2 * config.n_features, scaleFactor=config.scale_factor,
                                     nlevels=config.n_levels, fastThreshold=config.fast_threshold)
                      for _ in range(2)]
        self._pool = ThreadPoolExecutor(2)

    def _one(self, orb, gray):
        keypoints = orb.detect(gray, None)
        keep = _bucket(keypoints, self.width, self.height, self.config)
        keypoints, descriptors = orb.compute(gray, [keypoints[i] for i in keep])
        if descriptors is None or not keypoints:
            return np.zeros((0, 2), np.float32), np.zeros(0, int), np.zeros((0, 32), np.uint8)
        uv = cv2.KeyPoint_convert(keypoints)
        octave = np.array([k.octave for k in keypoints], int)
        return uv, octave, descriptors

    def extract(self, *grays):
        if len(grays) == 1:
            return [self._one(self._orbs[0], grays[0])]
        futures = [self._pool.submit(self._one, orb, g) for orb, g in zip(self._orbs, grays)]
        return [f.result() for f in futures]


def hamming(a, b):
    """Row-wise Hamming distances between descriptor arrays (N x 32 uint8)."""
    return np.bitwise_count(np.bitwise_xor(a.view(np.uint64), b.view(np.uint64))).sum(axis=1)


def _refine_right(left, right, uL, v, uR, config):
    """Sub-pixel right coordinates: Lucas-Kanade on the rectified pair, from the descriptor match.

    Rejects refinements that leave the row (rectified: the true match is on it)
    or move far from the descriptor match.
    """
    if len(uL) == 0:
        return np.zeros(0)
    p_left = np.column_stack([uL, v]).astype(np.float32)
    p_right = np.column_stack([uR, v]).astype(np.float32)
    size = 2 * config.refine_half_window + 1
    p_new, status, _ = cv2.calcOpticalFlowPyrLK(
        left, right, p_left, p_right.copy(), winSize=(size, size), maxLevel=0,
        flags=cv2.OPTFLOW_USE_INITIAL_FLOW,
        criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 0.01))
    # Left-right consistency: tracking the refined point back must land where it started,
    # which rejects matches straddling a depth edge.
    p_back, status_back, _ = cv2.calcOpticalFlowPyrLK(
        right, left, p_new, p_left.copy(), winSize=(size, size), maxLevel=0, flags=cv2.OPTFLOW_USE_INITIAL_FLOW,
        criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 0.01))
    refined = p_new[:, 0].astype(float)
    bad = ((status[:, 0] == 0) | (status_back[:, 0] == 0) | (np.abs(p_new[:, 1] - v) > config.refine_max_row_drift)
           | (np.abs(refined - uR) > config.refine_max_shift)
           | (np.linalg.norm(p_back - p_left, axis=1) > config.refine_max_round_trip))
    refined[bad] = np.nan
    return refined


def stereo_match(left_gray, right_gray, left, right, rig: StereoRig, config: FrontEndConfig):
    """u_right and depth of each left feature (NaN where unmatched)."""
    uv_l, oct_l, desc_l = left
    uv_r, oct_r, desc_r = right
    n = len(uv_l)
    u_right, depth = np.full(n, np.nan), np.full(n, np.nan)
    if n == 0 or len(uv_r) == 0:
        return u_right, depth
    max_disparity = rig.fx_baseline / config.min_depth
    min_disparity = rig.fx_baseline / config.max_depth
    tolerance = config.stereo_row_tolerance * config.scale_factor ** oct_l
    # Candidate pairs by geometry first (cheap), then descriptor distances only for them.
    order = np.argsort(uv_r[:, 1])
    v_sorted = uv_r[order, 1]
    lo = np.searchsorted(v_sorted, uv_l[:, 1] - tolerance, side="left")
    hi = np.searchsorted(v_sorted, uv_l[:, 1] + tolerance, side="right")
    counts = hi - lo
    li = np.repeat(np.arange(n), counts)
    if len(li) == 0:
        return u_right, depth
    starts = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
    ri = order[np.arange(len(li)) + starts]
    disparity = uv_l[li, 0] - uv_r[ri, 0]
    keep = (disparity >= min_disparity) & (disparity <= max_disparity) & (np.abs(oct_l[li] - oct_r[ri]) <= 1)
    li, ri = li[keep], ri[keep]
    if len(li) == 0:
        return u_right, depth
    dist = hamming(desc_l[li], desc_r[ri])
    # Best candidate per left feature.
    order = np.lexsort((dist, li))
    li, ri, dist = li[order], ri[order], dist[order]
    first = np.concatenate([[True], li[1:] != li[:-1]])
    li, ri, dist = li[first], ri[first], dist[first]
    good = dist <= config.stereo_max_hamming
    li, ri = li[good], ri[good]
    refined = _refine_right(left_gray, right_gray, uv_l[li, 0], uv_l[li, 1], uv_r[ri, 0], config)
    d = uv_l[li, 0] - refined
    ok = np.isfinite(d) & (d >= min_disparity) & (d <= max_disparity)
    u_right[li[ok]] = refined[ok]
    depth[li[ok]] = rig.fx_baseline / d[ok]
    return u_right, depth


def depth_from_image(uv, depth_image, rig: StereoRig, config: FrontEndConfig):
    """RGB-D: depth at each feature's pixel and the matching virtual right coordinate."""
    cols = np.clip(np.rint(uv[:, 0]).astype(int), 0, depth_image.shape[1] - 1)
    rows = np.clip(np.rint(uv[:, 1]).astype(int), 0, depth_image.shape[0] - 1)
    depth = depth_image[rows, cols].astype(float)
    depth[~np.isfinite(depth) | (depth < config.min_depth) | (depth > config.max_depth)] = np.nan
    return uv[:, 0] - rig.fx_baseline / depth, depth


class FrontEnd:
    def __init__(self, rig: StereoRig, config: FrontEndConfig):
        self.rig, self.config = rig, config
        self.extractor = OrbExtractor(config, rig.width, rig.height)

    def process(self, left_gray, right_gray=None, depth_image=None):
        """Features of the left image with stereo (or RGB-D) depth; `timings` has the stage seconds."""
        start = time.perf_counter()
        if right_gray is not None:
            left, right = self.extractor.extract(left_gray, right_gray)
            detected = time.perf_counter()
            u_right, depth = stereo_match(left_gray, right_gray, left, right, self.rig, self.config)
        else:
            (left,) = self.extractor.extract(left_gray)
            detected = time.perf_counter()
            u_right, depth = depth_from_image(left[0], depth_image, self.rig, self.config)
        self.timings = {"detection": detected - start, "stereo": time.perf_counter() - detected}
        uv, octave, descriptors = left
        return Features(uv.astype(float), octave, descriptors, u_right, depth)
