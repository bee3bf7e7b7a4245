"""Motion-only bundle adjustment as it was first written, in numpy: the reference of
ts_drake.slam.pose_optimization's compiled normal equations (tests/test_slam_modules.py)."""

import cv2
import numpy as np

from ts_drake.slam.geometry import invert, transform


def skew(p):
    """Stacked skew-symmetric matrices of the rows of p (N x 3 -> N x 3 x 3)."""
    z = np.zeros(len(p))
    return np.stack([np.stack([z, -p[:, 2], p[:, 1]], 1), np.stack([p[:, 2], z, -p[:, 0]], 1),
                     np.stack([-p[:, 1], p[:, 0], z], 1)], 1)


def refine_pose_stereo(model, T_MC, points_M, uv, u_right, sigma, sigma_disparity, iterations=8):
    T_CM = invert(T_MC)
    stereo = np.isfinite(u_right)
    rig = model.rig
    fx, fy, b = rig.fx, rig.fy, rig.baseline
    for _ in range(iterations):
        p = transform(T_CM, points_M)
        x, y, z = p[:, 0], p[:, 1], np.maximum(p[:, 2], 1e-6)
        r = model.whitened(p, uv, u_right, sigma, sigma_disparity)
        d = np.zeros((len(p), 3, 3))
        d[:, 0, 0], d[:, 0, 2] = fx / z, -fx * x / z**2
        d[:, 1, 1], d[:, 1, 2] = fy / z, -fy * y / z**2
        d[:, 2, 2] = fx * b / z**2
        d[:, :2] /= sigma[:, None, None]
        d[:, 2] /= sigma_disparity[:, None]
        d[~stereo, 2] = 0.0
        J = np.concatenate([d, -d @ skew(p)], axis=2)
        norm = np.linalg.norm(r, axis=1)
        w = np.where(norm <= model.huber_k, 1.0, model.huber_k / np.maximum(norm, 1e-12))
        H = np.einsum("n,nij,nik->jk", w, J, J)
        g = np.einsum("n,nij,ni->j", w, J, r)
        step = -np.linalg.solve(H + 1e-9 * np.eye(6), g)
        update = np.eye(4)
        update[:3, :3] = cv2.Rodrigues(step[3:])[0]
        update[:3, 3] = step[:3]
        T_CM = update @ T_CM
        if np.linalg.norm(step) < 1e-8:
            break
    r = model.whitened(transform(T_CM, points_M), uv, u_right, sigma, sigma_disparity)
    return invert(T_CM), np.linalg.norm(r, axis=1)
