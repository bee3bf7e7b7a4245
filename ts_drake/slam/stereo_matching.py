"""Stereo matching (ORB-SLAM2's Frame::ComputeStereoMatches) and the RGB-D depth lookup.

Candidates on the same row band of the rectified right image within the disparity range, best Hamming
distance, then sub-pixel refinement of the match. ORB-SLAM2 refines by SAD with a parabola fit; on these
rendered images that locks to whole pixels (about 0.3 px median error), so the refinement here is
one-dimensional-in-effect Lucas-Kanade, which is unbiased to about 0.05 px, with a left-right round trip
and a depth-edge check.
"""

import cv2
import numpy as np

from ts_drake.slam.camera_model import StereoRig
from ts_drake.slam.frame import hamming


def _straddles_depth_edge(left, right, p_left, p_right, config):
    """Mask of matches whose refinement changes by more than refine_max_window_disagreement in a smaller window."""
    if config.refine_check_half_window <= 0 or len(p_left) == 0:
        return np.zeros(len(p_left), bool)
    size = 2 * config.refine_check_half_window + 1
    p_small, status, _ = cv2.calcOpticalFlowPyrLK(
        left, right, p_left, p_right.copy(), winSize=(size, size), maxLevel=0, flags=cv2.OPTFLOW_USE_INITIAL_FLOW,
        criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 0.01))
    return (status[:, 0] == 0) | (np.abs(p_small[:, 0] - p_right[:, 0]) > config.refine_max_window_disagreement)


def _refine_right(left, right, uL, v, uR, config):
    """Sub-pixel right coordinates: Lucas-Kanade on the rectified pair, from the descriptor match.

    Rejects refinements that leave the row (rectified: the true match is on it),
    move far from the descriptor match, fail the round trip, or straddle a depth edge.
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
    # The depth-edge check runs only on the matches that passed the others.
    passed = np.flatnonzero(~bad)
    bad[passed] = _straddles_depth_edge(left, right, p_left[passed], p_new[passed], config)
    refined[bad] = np.nan
    return refined


def stereo_match(left_gray, right_gray, left, right, rig: StereoRig, config):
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


def depth_from_image(uv, depth_image, rig: StereoRig, config):
    """RGB-D: depth at each feature's pixel and the matching virtual right coordinate."""
    cols = np.clip(np.rint(uv[:, 0]).astype(int), 0, depth_image.shape[1] - 1)
    rows = np.clip(np.rint(uv[:, 1]).astype(int), 0, depth_image.shape[0] - 1)
    depth = depth_image[rows, cols].astype(float)
    depth[~np.isfinite(depth) | (depth < config.min_depth) | (depth > config.max_depth)] = np.nan
    return uv[:, 0] - rig.fx_baseline / depth, depth
