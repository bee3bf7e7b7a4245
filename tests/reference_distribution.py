"""The feature distribution as it was first written, in numpy: the reference that ts_drake.slam.orb's
compiled distribution must reproduce exactly (tests/test_orb.py)."""

import cv2
import numpy as np
from scipy.spatial import cKDTree

from ts_drake.slam.distribution import MIN_LEAF_PX, OCTAVE, RESPONSE


def quadtree_select(uv, response, n):
    """Indices of at most `n` points spread by a quadtree: the strongest point of each leaf.

    Leaves holding more than one point are split into four until there are `n`
    leaves or every leaf holds one point; in the last round the most crowded
    leaves are split first, as in ORB-SLAM2.
    """
    if len(uv) <= n:
        return np.arange(len(uv))
    lo, hi = uv.min(axis=0), uv.max(axis=0) + 1e-6
    # Initial leaves: square-ish columns across the image's width, as ORB-SLAM2 starts.
    columns = max(1, int(round((hi[0] - lo[0]) / max(hi[1] - lo[1], 1e-6))))
    width = (hi[0] - lo[0]) / columns
    column = np.minimum(((uv[:, 0] - lo[0]) / width).astype(int), columns - 1)
    bounds = np.column_stack([lo[0] + width * np.arange(columns), np.full(columns, lo[1]),
                              lo[0] + width * np.arange(1, columns + 1), np.full(columns, hi[1])])
    leaf = column
    while True:
        # Drop the ids of split (now empty) leaves, keeping the others in order.
        present = np.bincount(leaf, minlength=len(bounds)) > 0
        leaf = (np.cumsum(present) - 1)[leaf]
        bounds = bounds[present]
        counts = np.bincount(leaf)
        crowded = np.flatnonzero(counts > 1)
        if len(bounds) >= n or len(crowded) == 0:
            break
        x0, y0, x1, y1 = bounds.T
        mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        child = (uv[:, 0] >= mx[leaf]).astype(int) + 2 * (uv[:, 1] >= my[leaf])
        # Leaves each split adds: its non-empty children less one.
        children = np.zeros((len(bounds), 4), bool)
        children[leaf, child] = True
        gain = children.sum(axis=1) - 1
        if len(bounds) + gain[crowded].sum() > n:  # the last round: the most crowded first, until n
            crowded = crowded[np.argsort(-counts[crowded], kind="stable")]
            crowded = crowded[:np.searchsorted(np.cumsum(gain[crowded]), n - len(bounds)) + 1]
        crowded = crowded[x1[crowded] - x0[crowded] > MIN_LEAF_PX]
        if len(crowded) == 0:
            break  # only points at one location are left to separate
        split = np.zeros(len(bounds), bool)
        split[crowded] = True
        # Children get new ids above the old ones; the bounds of a split leaf stay unused.
        moved = split[leaf]
        new_leaf = len(bounds) + 4 * leaf[moved] + child[moved]
        child_bounds = np.empty((len(bounds), 4, 4))
        child_bounds[:, :, 0] = np.column_stack([x0, mx, x0, mx])
        child_bounds[:, :, 1] = np.column_stack([y0, y0, my, my])
        child_bounds[:, :, 2] = np.column_stack([mx, x1, mx, x1])
        child_bounds[:, :, 3] = np.column_stack([my, my, y1, y1])
        bounds = np.concatenate([bounds, child_bounds.reshape(-1, 4)])
        leaf = leaf.copy()
        leaf[moved] = new_leaf
    order = np.lexsort((-response, leaf))
    best = order[np.concatenate([[True], leaf[order][1:] != leaf[order][:-1]])]
    if len(best) > n:  # leaves that could not all be split in the last round
        best = best[np.argsort(-response[best], kind="stable")[:n]]
    return np.sort(best)


def without_duplicates(uv, radius, kept_uv):
    """Mask of points farther than `radius` from every kept point.

    Points of one level need no test among themselves: FAST's non-maximum suppression
    leaves no two corners of a level in adjacent pixels.
    """
    if len(uv) == 0 or len(kept_uv) == 0:
        return np.ones(len(uv), bool)
    distance, _ = cKDTree(kept_uv).query(uv, distance_upper_bound=radius)
    return ~np.isfinite(distance)


def distribute(keypoints, quotas, scale_factor, duplicate_px):
    """Indices of the keypoints kept: per level, duplicates of finer levels out, then the quadtree to the quota.

    A keypoint on level l is a duplicate within duplicate_px * scale^l (its pixel
    size at level 0) of one kept on a finer level.
    """
    if not keypoints:
        return np.zeros(0, int)
    uv = cv2.KeyPoint_convert(keypoints).astype(float)
    octave = np.fromiter(map(OCTAVE, keypoints), int, len(keypoints))
    response = np.fromiter(map(RESPONSE, keypoints), float, len(keypoints))
    kept = []
    for level, quota in enumerate(quotas):
        on_level = np.flatnonzero(octave == level)
        if len(on_level) == 0 or quota == 0:
            continue
        kept_uv = uv[np.concatenate(kept)] if kept else np.zeros((0, 2))
        on_level = on_level[without_duplicates(uv[on_level], duplicate_px * scale_factor**level, kept_uv)]
        kept.append(on_level[quadtree_select(uv[on_level], response[on_level], quota)])
    return np.concatenate(kept) if kept else np.zeros(0, int)


def extract_with_one_orb_call(config, gray):
    """(uv, octave, descriptors) of an image as first computed: one OpenCV ORB call over all levels, this
    distribution, then the descriptors of the kept corners."""
    from ts_drake.slam.distribution import level_quotas

    orb = cv2.ORB_create(nfeatures=config.candidates_per_feature * config.n_features,
                         scaleFactor=config.scale_factor, nlevels=config.n_levels, fastThreshold=config.fast_threshold)
    keypoints = orb.detect(gray, None)
    keep = distribute(keypoints, level_quotas(config.n_features, config.scale_factor, config.n_levels),
                      config.scale_factor, config.duplicate_px)
    keypoints, descriptors = orb.compute(gray, [keypoints[i] for i in keep])
    if descriptors is None or not keypoints:
        return np.zeros((0, 2), np.float32), np.zeros(0, int), np.zeros((0, 32), np.uint8)
    return cv2.KeyPoint_convert(keypoints), np.array([k.octave for k in keypoints], int), descriptors
