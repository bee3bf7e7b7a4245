"""Finding map points in a frame (ORB-SLAM2's ORBmatcher): by projection around a predicted pose, and by
descriptor alone for relocalisation."""

import cv2
import numba
import numpy as np

from ts_drake.slam.geometry import invert, transform
from ts_drake.slam.numerics import cells_around, point_grid


def project_into(rig, T_MC, positions, margin=4.0, near=0.1, far=30.0):
    """Pixels (u, v), depths and the in-view mask of map points seen from camera pose T_MC."""
    p_C = transform(invert(T_MC), positions)
    z = p_C[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = rig.fx * p_C[:, 0] / z + rig.cx
        v = rig.fy * p_C[:, 1] / z + rig.cy
    visible = (z > near) & (z < far) & rig.in_image(u, v, margin)
    return u, v, z, visible


def match_by_projection(features, point_uv, point_descriptors, radius, max_hamming):
    """Associates projected map points with nearby features by descriptor distance.

    Returns (feature indices, point indices into point_uv), one-to-one, each
    feature going to the point it matches best: for each point the nearest feature in
    Hamming distance within `radius` px (ties: the lower feature index), then for each
    feature the nearest of the points that chose it (ties: the lower point index).
    """
    if len(point_uv) == 0 or len(features) == 0:
        return np.zeros(0, int), np.zeros(0, int)
    return _match_by_projection(np.ascontiguousarray(features.uv, float),
                                np.ascontiguousarray(features.descriptors).view(np.uint64),
                                np.ascontiguousarray(point_uv, float),
                                np.ascontiguousarray(point_descriptors).view(np.uint64), float(radius),
                                int(max_hamming))


@numba.njit(cache=True, nogil=True)
def _popcount(x):
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return (x * np.uint64(0x0101010101010101)) >> np.uint64(56)


@numba.njit(cache=True, nogil=True)
def _match_by_projection(feature_uv, feature_words, point_uv, point_words, radius, max_hamming):
    n_features, n_points = feature_uv.shape[0], point_uv.shape[0]
    x0, y0, nx, ny, start, members = point_grid(feature_uv, radius)
    r2 = radius * radius
    best_feature = np.full(n_points, -1, np.int64)
    best_distance = np.zeros(n_points, np.int64)
    words = point_words.shape[1]
    for p in range(n_points):
        x, y = point_uv[p, 0], point_uv[p, 1]
        if not (np.isfinite(x) and np.isfinite(y)):
            continue
        gx0, gx1, gy0, gy1 = cells_around(x, y, x0, y0, radius, nx, ny)
        for gy in range(gy0, gy1 + 1):
            for gx in range(gx0, gx1 + 1):
                c = gy * nx + gx
                for m in range(start[c], start[c + 1]):
                    f = members[m]
                    d0, d1 = x - feature_uv[f, 0], y - feature_uv[f, 1]
                    if d0 * d0 + d1 * d1 > r2:
                        continue
                    distance = 0
                    for k in range(words):
                        distance += _popcount(point_words[p, k] ^ feature_words[f, k])
                    if distance > max_hamming:
                        continue
                    b = best_feature[p]
                    if b < 0 or distance < best_distance[p] or (distance == best_distance[p] and f < b):
                        best_feature[p], best_distance[p] = f, distance
    # For each feature, the best of the points that chose it (points in increasing index: ties keep the first).
    owner = np.full(n_features, -1, np.int64)
    owner_distance = np.zeros(n_features, np.int64)
    for p in range(n_points):
        f = best_feature[p]
        if f >= 0 and (owner[f] < 0 or best_distance[p] < owner_distance[f]):
            owner[f], owner_distance[f] = p, best_distance[p]
    fi = np.flatnonzero(owner >= 0)
    return fi, owner[fi]


def match_cross_checked(descriptors, point_descriptors, max_hamming):
    """(feature indices, point indices) of mutual nearest neighbours by Hamming distance, within max_hamming."""
    matcher = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True)
    matches = [m for m in matcher.match(descriptors, point_descriptors) if m.distance <= max_hamming]
    return np.array([m.queryIdx for m in matches], int), np.array([m.trainIdx for m in matches], int)


def match_by_ratio(descriptors, point_descriptors, max_hamming, ratio):
    """(feature indices, point indices) of each feature's nearest point, within max_hamming and clearly nearer
    than the second nearest (Lowe's ratio test)."""
    pairs = cv2.BFMatcher(cv2.NORM_HAMMING).knnMatch(descriptors, point_descriptors, k=2)
    good = [p[0] for p in pairs
            if len(p) == 2 and p[0].distance <= max_hamming and p[0].distance < ratio * p[1].distance]
    return np.array([m.queryIdx for m in good], int), np.array([m.trainIdx for m in good], int)
