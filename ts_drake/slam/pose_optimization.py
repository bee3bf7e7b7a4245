"""A camera pose from 2D-3D matches: PnP RANSAC with or without a guess, and motion-only bundle adjustment
with the stereo measurement model (ORB-SLAM2's PnPsolver and Optimizer::PoseOptimization)."""

import cv2
import numba
import numpy as np

from ts_drake.slam.geometry import invert
from ts_drake.slam.numerics import dot3
from ts_drake.slam.search import project_into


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


def pose_without_guess(rig, points_M, uv, threshold_px, min_inliers, seed=0):
    """Camera pose from 2D-3D matches with no prior (relocalisation): PnP RANSAC alone, or None with fewer than
    `min_inliers` inliers."""
    cv2.setRNGSeed(seed)
    ok, rvec, tvec, inliers = cv2.solvePnPRansac(points_M, uv.astype(np.float64), rig.K, None, iterationsCount=300,
                                                 reprojectionError=threshold_px, confidence=0.999)
    if not ok or inliers is None or len(inliers) < min_inliers:
        return None
    return from_rvec_tvec(rvec, tvec)


def refine_pose_stereo(model, T_MC, points_M, uv, u_right, sigma, sigma_disparity, iterations=8):
    """Motion-only bundle adjustment: Gauss-Newton on the whitened (uL, v[, disparity]) residuals of the stereo
    measurement model, with its Huber loss. Observations without stereo contribute (uL, v) only. Returns the
    refined T_MC and the whitened error norm of each observation.
    """
    T_CM = invert(T_MC)
    rig = model.rig
    args = (np.ascontiguousarray(points_M, float), np.ascontiguousarray(uv, float), np.asarray(u_right, float),
            np.asarray(sigma, float), np.asarray(sigma_disparity, float), rig.fx, rig.fy, rig.cx, rig.cy,
            rig.fx_baseline, rig.baseline, model.huber_k)
    for _ in range(iterations):
        H, g = _normal_equations(T_CM, *args)
        step = -np.linalg.solve(H + 1e-9 * np.eye(6), g)
        update = np.eye(4)
        update[:3, :3] = cv2.Rodrigues(step[3:])[0]
        update[:3, 3] = step[:3]
        T_CM = update @ T_CM
        if np.linalg.norm(step) < 1e-8:
            break
    return invert(T_CM), _error_norms(T_CM, *args)


@numba.njit(cache=True, nogil=True)
def _residuals(T_CM, points_M, uv, u_right, sigma, sigma_d, fx, fy, cx, cy, fx_baseline, i, p, r):
    """Point i in the camera (p) and its whitened residuals (r), as StereoMeasurementModel.whitened computes them."""
    for row in range(3):
        p[row] = dot3(points_M[i, 0], points_M[i, 1], points_M[i, 2], T_CM[row, 0], T_CM[row, 1],
                      T_CM[row, 2]) + T_CM[row, 3]
    z = max(p[2], 1e-6)
    r[0] = (fx * p[0] / z + cx - uv[i, 0]) / sigma[i]
    r[1] = (fy * p[1] / z + cy - uv[i, 1]) / sigma[i]
    stereo = np.isfinite(u_right[i])
    r[2] = (-fx_baseline / z - (u_right[i] - uv[i, 0])) / sigma_d[i] if stereo else 0.0
    return z, stereo


@numba.njit(cache=True, nogil=True)
def _normal_equations(T_CM, points_M, uv, u_right, sigma, sigma_d, fx, fy, cx, cy, fx_baseline, baseline, huber_k):
    """(H, g) of the Huber-weighted Gauss-Newton step in (rho, omega), the camera's left-multiplied increment:
    the same arithmetic, in the same order, as the numpy expression it replaces (docs/performance.md)."""
    H, g = np.zeros((6, 6)), np.zeros(6)
    p, r, d, J = np.empty(3), np.empty(3), np.zeros((3, 3)), np.empty((3, 6))
    for i in range(points_M.shape[0]):
        z, stereo = _residuals(T_CM, points_M, uv, u_right, sigma, sigma_d, fx, fy, cx, cy, fx_baseline, i, p, r)
        zz = z * z
        d[0, 0], d[0, 2] = fx / z / sigma[i], -fx * p[0] / zz / sigma[i]
        d[1, 1], d[1, 2] = fy / z / sigma[i], -fy * p[1] / zz / sigma[i]
        d[2, 2] = fx * baseline / zz / sigma_d[i] if stereo else 0.0
        # d (r) / d (rho, omega) = [d, -d [p]x]
        for a in range(3):
            J[a, 0], J[a, 1], J[a, 2] = d[a, 0], d[a, 1], d[a, 2]
            J[a, 3] = dot3(-d[a, 0], -d[a, 1], -d[a, 2], 0.0, p[2], -p[1])
            J[a, 4] = dot3(-d[a, 0], -d[a, 1], -d[a, 2], -p[2], 0.0, p[0])
            J[a, 5] = dot3(-d[a, 0], -d[a, 1], -d[a, 2], p[1], -p[0], 0.0)
        norm = np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        w = 1.0 if norm <= huber_k else huber_k / max(norm, 1e-12)
        for a in range(3):
            for j in range(6):
                wj = w * J[a, j]
                for k in range(6):
                    H[j, k] += wj * J[a, k]
                g[j] += wj * r[a]
    return H, g


@numba.njit(cache=True, nogil=True)
def _error_norms(T_CM, points_M, uv, u_right, sigma, sigma_d, fx, fy, cx, cy, fx_baseline, baseline, huber_k):
    out = np.empty(points_M.shape[0])
    p, r = np.empty(3), np.empty(3)
    for i in range(points_M.shape[0]):
        _residuals(T_CM, points_M, uv, u_right, sigma, sigma_d, fx, fy, cx, cy, fx_baseline, i, p, r)
        out[i] = np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    return out
