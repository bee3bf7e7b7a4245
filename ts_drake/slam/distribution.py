"""ORB-SLAM2's distribution of a level's corners (ORBextractor::DistributeOctTree), compiled.

Per pyramid level: a quota of the feature budget that falls geometrically with the level's scale, then a
quadtree over the level's corners that keeps the strongest corner of each cell, the most crowded cells
split first in the last round. A corner seen again on a coarser level is dropped there: the same image
point on two levels is one observation counted twice, not two. The compiled code gives the selection of
its first, numpy, version exactly (tests/reference_distribution.py).
"""

from operator import attrgetter

import cv2
import numba
import numpy as np

from ts_drake.slam.numerics import cells_around, point_grid

MIN_LEAF_PX = 0.5  # points in a narrower leaf are at one location
OCTAVE, RESPONSE = attrgetter("octave"), attrgetter("response")


def level_quotas(n_features, scale_factor, n_levels):
    """Features per level, n_features in all: proportional to 1 / scale^level (ORB-SLAM2's split)."""
    factor = 1.0 / scale_factor
    first = n_features * (1 - factor) / (1 - factor**n_levels)
    quotas = [int(round(first * factor**level)) for level in range(n_levels - 1)]
    return quotas + [max(n_features - sum(quotas), 0)]


@numba.njit(cache=True, nogil=True)
def _quadtree_select(uv, response, n):
    m = uv.shape[0]
    if m <= n:
        return np.arange(m)
    lo0, lo1 = uv[0, 0], uv[0, 1]
    hi0, hi1 = uv[0, 0], uv[0, 1]
    for i in range(1, m):
        lo0 = min(lo0, uv[i, 0])
        lo1 = min(lo1, uv[i, 1])
        hi0 = max(hi0, uv[i, 0])
        hi1 = max(hi1, uv[i, 1])
    hi0 += 1e-6
    hi1 += 1e-6
    columns = max(1, int(np.rint((hi0 - lo0) / max(hi1 - lo1, 1e-6))))
    width = (hi0 - lo0) / columns
    leaf = np.empty(m, np.int64)
    for i in range(m):
        leaf[i] = min(int((uv[i, 0] - lo0) / width), columns - 1)
    cap = columns
    bounds = np.empty((cap, 4))
    for c in range(columns):
        bounds[c, 0] = lo0 + width * c
        bounds[c, 1] = lo1
        bounds[c, 2] = lo0 + width * (c + 1)
        bounds[c, 3] = hi1
    nb = columns
    child = np.empty(m, np.int64)
    while True:
        # Compact the leaf ids, dropping the empty (split) leaves, keeping the others in order.
        counts = np.zeros(nb, np.int64)
        for i in range(m):
            counts[leaf[i]] += 1
        newid = np.empty(nb, np.int64)
        k = 0
        for b in range(nb):
            if counts[b] > 0:
                newid[b] = k
                bounds[k] = bounds[b]
                counts[k] = counts[b]
                k += 1
        nb = k
        for i in range(m):
            leaf[i] = newid[leaf[i]]
        ncrowded = 0
        for b in range(nb):
            if counts[b] > 1:
                ncrowded += 1
        if nb >= n or ncrowded == 0:
            break
        crowded = np.empty(ncrowded, np.int64)
        k = 0
        for b in range(nb):
            if counts[b] > 1:
                crowded[k] = b
                k += 1
        children = np.zeros((nb, 4), np.bool_)
        for i in range(m):
            b = leaf[i]
            mx = 0.5 * (bounds[b, 0] + bounds[b, 2])
            my = 0.5 * (bounds[b, 1] + bounds[b, 3])
            c = (1 if uv[i, 0] >= mx else 0) + (2 if uv[i, 1] >= my else 0)
            child[i] = c
            children[b, c] = True
        gain = np.empty(nb, np.int64)
        for b in range(nb):
            gain[b] = children[b, 0] + children[b, 1] + children[b, 2] + children[b, 3] - 1
        total = 0
        for j in range(ncrowded):
            total += gain[crowded[j]]
        if nb + total > n:  # the last round: the most crowded first, until n
            order = np.argsort(-counts[crowded], kind="mergesort")
            crowded = crowded[order]
            need = n - nb
            cum = 0
            last = ncrowded - 1
            for j in range(ncrowded):
                cum += gain[crowded[j]]
                if cum >= need:
                    last = j
                    break
            crowded = crowded[:last + 1]
        nsplit = 0
        split = np.zeros(nb, np.bool_)
        for j in range(len(crowded)):
            b = crowded[j]
            if bounds[b, 2] - bounds[b, 0] > MIN_LEAF_PX:
                split[b] = True
                nsplit += 1
        if nsplit == 0:
            break
        grown = np.empty((nb + 4 * nb, 4))
        grown[:nb] = bounds[:nb]
        for b in range(nb):
            x0, y0, x1, y1 = bounds[b, 0], bounds[b, 1], bounds[b, 2], bounds[b, 3]
            mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
            base = nb + 4 * b
            grown[base, 0], grown[base, 1], grown[base, 2], grown[base, 3] = x0, y0, mx, my
            grown[base + 1, 0], grown[base + 1, 1], grown[base + 1, 2], grown[base + 1, 3] = mx, y0, x1, my
            grown[base + 2, 0], grown[base + 2, 1], grown[base + 2, 2], grown[base + 2, 3] = x0, my, mx, y1
            grown[base + 3, 0], grown[base + 3, 1], grown[base + 3, 2], grown[base + 3, 3] = mx, my, x1, y1
        for i in range(m):
            if split[leaf[i]]:
                leaf[i] = nb + 4 * leaf[i] + child[i]
        bounds = grown
        nb = nb + 4 * nb
    # The strongest point of each leaf (ties: the first).
    best_of = np.full(nb, -1, np.int64)
    for i in range(m):
        b = leaf[i]
        j = best_of[b]
        if j < 0 or response[i] > response[j]:
            best_of[b] = i
    best = best_of[best_of >= 0]  # in leaf order
    if len(best) > n:
        best = best[np.argsort(-response[best], kind="mergesort")[:n]]
    return np.sort(best)


@numba.njit(cache=True, nogil=True)
def _far_from(uv, kept_uv, radius):
    """Mask of the rows of uv with no row of kept_uv closer than radius (a grid of cells `radius` wide)."""
    m, k = uv.shape[0], kept_uv.shape[0]
    keep = np.ones(m, np.bool_)
    if m == 0 or k == 0:
        return keep
    r2 = radius * radius
    x0, y0, nx, ny, start, members = point_grid(kept_uv, radius)
    for i in range(m):
        gx0, gx1, gy0, gy1 = cells_around(uv[i, 0], uv[i, 1], x0, y0, radius, nx, ny)
        found = False
        for gy in range(gy0, gy1 + 1):
            for gx in range(gx0, gx1 + 1):
                c = gy * nx + gx
                for p in range(start[c], start[c + 1]):
                    j = members[p]
                    d0 = uv[i, 0] - kept_uv[j, 0]
                    d1 = uv[i, 1] - kept_uv[j, 1]
                    if d0 * d0 + d1 * d1 < r2:
                        found = True
                        break
                if found:
                    break
            if found:
                break
        keep[i] = not found
    return keep


def keep_on_level(level_uv, response, kept_uv, quota, radius):
    """Indices of one level's corners (level-0 pixels, responses) kept: those farther than `radius` from every
    corner kept on finer levels (kept_uv), then the quadtree to the level's quota."""
    far = np.flatnonzero(_far_from(level_uv, kept_uv, radius))
    return far[_quadtree_select(level_uv[far], response[far], int(quota))]


def quadtree_select(uv, response, n):
    """Indices of at most `n` points spread by a quadtree: the strongest point of each leaf.

    Leaves holding more than one point are split into four until there are `n`
    leaves or every leaf holds one point; in the last round the most crowded
    leaves are split first, as in ORB-SLAM2.
    """
    return _quadtree_select(np.ascontiguousarray(uv, float), np.ascontiguousarray(response, float), int(n))


def distribute(keypoints, quotas, scale_factor, duplicate_px):
    """Indices of the keypoints kept: per level, duplicates of finer levels out, then the quadtree to the quota.

    A keypoint on level l is a duplicate within duplicate_px * scale^l (its pixel
    size at level 0) of one kept on a finer level.
    """
    if not keypoints:
        return np.zeros(0, int)
    uv = cv2.KeyPoint_convert(keypoints).astype(float)
    octave = np.fromiter(map(OCTAVE, keypoints), np.int64, len(keypoints))
    response = np.fromiter(map(RESPONSE, keypoints), float, len(keypoints))
    kept = []
    for level, quota in enumerate(quotas):
        on_level = np.flatnonzero(octave == level)
        if len(on_level) == 0 or quota == 0:
            continue
        kept_uv = uv[np.concatenate(kept)] if kept else np.zeros((0, 2))
        kept.append(on_level[keep_on_level(uv[on_level], response[on_level], kept_uv, quota,
                                           duplicate_px * scale_factor**level)])
    return np.concatenate(kept) if kept else np.zeros(0, int)
