"""Tracking: map points found in a frame by projection, and the camera pose from them."""

from itertools import chain

import cv2
import numpy as np
from scipy.spatial import cKDTree

from ts_drake.slam.frontend import hamming


def invert(T):
    R, t = T[:3, :3], T[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ t
    return out


def transform(T, points):
    return points @ T[:3, :3].T + T[:3, 3]


def project_into(rig, T_MC, positions, margin=4.0, near=0.1, far=30.0):
    """Pixels (u, v), depths and the in-view mask of map points seen from camera pose T_MC."""
    p_C = transform(invert(T_MC), positions)
    z = p_C[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = rig.fx * p_C[:, 0] / z + rig.cx
        v = rig.fy * p_C[:, 1] / z + rig.cy
    visible = (z > near) & (z < far) & rig.in_image(u, v, margin)
    return u, v, z, visible


def match_by_projection(feature_tree, features, point_uv, point_descriptors, radius, max_hamming):
    """Associates projected map points with nearby features by descriptor distance.

    Returns (feature indices, point indices into point_uv), one-to-one, each
    feature going to the point it matches best.
    """
    if len(point_uv) == 0 or len(features) == 0:
        return np.zeros(0, int), np.zeros(0, int)
    neighbours = feature_tree.query_ball_point(point_uv, radius)
    counts = np.fromiter(map(len, neighbours), int, len(neighbours))
    if counts.sum() == 0:
        return np.zeros(0, int), np.zeros(0, int)
    pi = np.repeat(np.arange(len(point_uv)), counts)
    fi = np.fromiter(chain.from_iterable(neighbours), int, counts.sum())  # C-speed flattening of the lists
    dist = hamming(point_descriptors[pi], features.descriptors[fi])
    good = dist <= max_hamming
    pi, fi, dist = pi[good], fi[good], dist[good]
    # Best feature per point, then best point per feature.
    pi, fi, dist = _best_per(pi, fi, dist)
    fi, pi, dist = _best_per(fi, pi, dist)
    return fi, pi


def _best_per(a, b, dist):
    """Keeps, for each value in `a`, the pair (a, b) with the smallest distance."""
    order = np.lexsort((dist, a))
    a, b, dist = a[order], b[order], dist[order]
    first = np.concatenate([[True], a[1:] != a[:-1]]) if len(a) else np.zeros(0, bool)
    return a[first], b[first], dist[first]


def feature_tree(features):
    return cKDTree(features.uv) if len(features) else None


def _to_rvec_tvec(T_MC):
    T_CM = invert(T_MC)
    rvec, _ = cv2.Rodrigues(T_CM[:3, :3])
    return rvec, T_CM[:3, 3].reshape(3, 1).copy()


def from_rvec_tvec(rvec, tvec):
    T_CM = np.eye(4)
    T_CM[:3, :3] = cv2.Rodrigues(rvec)[0]
    T_CM[:3, 3] = tvec.ravel()
    return invert(T_CM)


def reprojection_errors(rig, T_MC, points_M, uv):
    u, v, z, _ = project_into(rig, T_MC, points_M, margin=-1e9)
    err = np.hypot(u - uv[:, 0], v - uv[:, 1])
    err[z <= 0] = np.inf
    return err


def estimate_pose(rig, points_M, uv, T_guess, threshold_px=2.5, seed=0):
    """Camera pose from 2D-3D matches: PnP RANSAC around the guess, then LM on the inliers.

    Returns (T_MC, inlier mask) or (None, None) when there are too few inliers.
    """
    n = len(points_M)
    if n < 6:
        return None, None
    rvec, tvec = _to_rvec_tvec(T_guess)
    obj = np.ascontiguousarray(points_M, np.float64)
    img = np.ascontiguousarray(uv, np.float64)
    cv2.setRNGSeed(seed)  # OpenCV's RANSAC sampling, for reproducible runs
    ok, rvec, tvec, inliers = cv2.solvePnPRansac(obj, img, rig.K, None, rvec, tvec, useExtrinsicGuess=True,
                                                 iterationsCount=100, reprojectionError=threshold_px,
                                                 confidence=0.999, flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok or inliers is None or len(inliers) < 6:
        return None, None
    mask = np.zeros(n, bool)
    mask[inliers.ravel()] = True
    rvec, tvec = cv2.solvePnPRefineLM(obj[mask], img[mask], rig.K, None, rvec, tvec)
    T = from_rvec_tvec(rvec, tvec)
    mask = reprojection_errors(rig, T, obj, img) < threshold_px
    if mask.sum() < 6:
        return None, None
    rvec, tvec = cv2.solvePnPRefineLM(obj[mask], img[mask], rig.K, None, rvec, tvec)
    T = from_rvec_tvec(rvec, tvec)
    return T, reprojection_errors(rig, T, obj, img) < threshold_px


def _skew(p):
    """Stacked skew-symmetric matrices of the rows of p (N x 3 -> N x 3 x 3)."""
    z = np.zeros(len(p))
    return np.stack([np.stack([z, -p[:, 2], p[:, 1]], 1), np.stack([p[:, 2], z, -p[:, 0]], 1),
                     np.stack([-p[:, 1], p[:, 0], z], 1)], 1)


def refine_pose_stereo(rig, T_MC, points_M, uv, u_right, sigma, sigma_disparity, iterations=8, huber_k=2.447):
    """Motion-only bundle adjustment: Gauss-Newton on (uL, v[, disparity]) reprojection errors, Huber loss.

    uR is measured by refining the match of the left patch, so its error is
    uL's plus a small disparity error: the residuals (uL, v, uR - uL) are
    independent with sigmas (sigma, sigma, sigma_disparity). Observations
    without stereo contribute (uL, v) only. Returns the refined T_MC and the
    whitened error norm of each observation.
    """
    T_CM = invert(T_MC)
    stereo = np.isfinite(u_right)
    fx, fy, b = rig.fx, rig.fy, rig.baseline
    for _ in range(iterations):
        p = transform(T_CM, points_M)
        x, y, z = p[:, 0], p[:, 1], np.maximum(p[:, 2], 1e-6)
        r = _whitened(rig, p, uv, u_right, stereo, sigma, sigma_disparity)
        d = np.zeros((len(p), 3, 3))
        d[:, 0, 0], d[:, 0, 2] = fx / z, -fx * x / z**2
        d[:, 1, 1], d[:, 1, 2] = fy / z, -fy * y / z**2
        d[:, 2, 2] = fx * b / z**2  # d(uR - uL) = d(-fx b / z)
        d[:, :2] /= sigma[:, None, None]
        d[:, 2] /= sigma_disparity[:, None]
        d[~stereo, 2] = 0.0
        J = np.concatenate([d, -d @ _skew(p)], axis=2)  # d r / d (rho, omega)
        norm = np.linalg.norm(r, axis=1)
        w = np.where(norm <= huber_k, 1.0, huber_k / np.maximum(norm, 1e-12))
        H = np.einsum("n,nij,nik->jk", w, J, J)
        g = np.einsum("n,nij,ni->j", w, J, r)
        step = -np.linalg.solve(H + 1e-9 * np.eye(6), g)
        update = np.eye(4)
        update[:3, :3] = cv2.Rodrigues(step[3:])[0]
        update[:3, 3] = step[:3]
        T_CM = update @ T_CM
        if np.linalg.norm(step) < 1e-8:
            break
    r = _whitened(rig, transform(T_CM, points_M), uv, u_right, stereo, sigma, sigma_disparity)
    return invert(T_CM), np.linalg.norm(r, axis=1)


def _whitened(rig, p_C, uv, u_right, stereo, sigma, sigma_disparity):
    z = np.maximum(p_C[:, 2], 1e-6)
    ru = (rig.fx * p_C[:, 0] / z + rig.cx - uv[:, 0]) / sigma
    rv = (rig.fy * p_C[:, 1] / z + rig.cy - uv[:, 1]) / sigma
    measured = np.where(stereo, u_right - uv[:, 0], 0.0)
    rd = np.where(stereo, (-rig.fx_baseline / z - measured) / sigma_disparity, 0.0)
    return np.stack([ru, rv, rd], 1)
