"""The projection search as it was first written, with scipy's KD-tree: the reference that
ts_drake.slam.search's compiled search must reproduce exactly (tests/test_slam_modules.py)."""

from itertools import chain

import numpy as np
from scipy.spatial import cKDTree

from ts_drake.slam.frame import hamming


def match_by_projection(features, point_uv, point_descriptors, radius, max_hamming):
    if len(point_uv) == 0 or len(features) == 0:
        return np.zeros(0, int), np.zeros(0, int)
    neighbours = cKDTree(features.uv).query_ball_point(point_uv, radius)
    counts = np.fromiter(map(len, neighbours), int, len(neighbours))
    if counts.sum() == 0:
        return np.zeros(0, int), np.zeros(0, int)
    pi = np.repeat(np.arange(len(point_uv)), counts)
    fi = np.fromiter(chain.from_iterable(neighbours), int, counts.sum())
    dist = hamming(point_descriptors[pi], features.descriptors[fi])
    good = dist <= max_hamming
    pi, fi, dist = pi[good], fi[good], dist[good]
    pi, fi, dist = _best_per(pi, fi, dist)
    fi, pi, dist = _best_per(fi, pi, dist)
    return fi, pi


def _best_per(a, b, dist):
    order = np.lexsort((dist, a))
    a, b, dist = a[order], b[order], dist[order]
    first = np.concatenate([[True], a[1:] != a[:-1]]) if len(a) else np.zeros(0, bool)
    return a[first], b[first], dist[first]
