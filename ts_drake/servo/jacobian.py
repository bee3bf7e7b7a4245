"""Image Jacobians of point features for a unicycle-mounted camera.

The point interaction matrix (Chaumette & Hutchinson; ViSP's vpFeaturePoint) in
normalised coordinates x = X/Z, y = Y/Z relates a static point's image motion
to the camera twist (v_C, omega_C) expressed in the camera frame:

    Lx = [-1/Z, 0, x/Z, x y, -(1 + x^2), y]
    Ly = [0, -1/Z, y/Z, 1 + y^2, -x y, -x]

A robot twist (v, 0, 0; 0, 0, w) moves a camera at offset p with rotation
R_RC by omega_C = R_RC^T (0, 0, w), v_C = R_RC^T ((v, 0, 0) + (0, 0, w) x p).
Composing the two gives each feature's columns L1 = ds/dv and L2 = ds/dw.
"""

import numpy as np


def interaction_matrix(x, y, Z):
    """Stacked point interaction matrices in normalised coordinates: (N, 2, 6)."""
    x, y, Z = (np.asarray(a, float) for a in (x, y, Z))
    zero = np.zeros_like(x)
    row_x = np.stack([-1.0 / Z, zero, x / Z, x * y, -(1.0 + x * x), y], axis=-1)
    row_y = np.stack([zero, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x], axis=-1)
    return np.stack([row_x, row_y], axis=-2)


def pixel_interaction_matrix(u, v, Z, K):
    """Interaction matrices of pixel features (u, v) with intrinsics K: (N, 2, 6)."""
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    L = interaction_matrix((np.asarray(u) - cx) / fx, (np.asarray(v) - cy) / fy, Z)
    return L * np.array([fx, fy])[:, None]


def robot_to_camera_twist(X_RC):
    """6 x 2 matrix M with (v_C, omega_C) = M (v, w) for a camera at pose X_RC in the robot frame."""
    R = X_RC.rotation().matrix()
    p = X_RC.translation()
    z = np.array([0.0, 0.0, 1.0])
    M = np.zeros((6, 2))
    M[:3, 0] = R.T @ np.array([1.0, 0.0, 0.0])
    M[:3, 1] = R.T @ np.cross(z, p)
    M[3:, 1] = R.T @ z
    return M


def feature_columns(u, v, Z, K, X_RC, twist_map=None):
    """Per-feature columns L1 = ds/dv and L2 = ds/dw, stacked as (u1, v1, u2, v2, ...): two (2N,) arrays.
    twist_map: robot_to_camera_twist(X_RC), when the caller keeps it."""
    M = robot_to_camera_twist(X_RC) if twist_map is None else twist_map
    J = pixel_interaction_matrix(u, v, Z, K) @ M  # (N, 2, 2)
    return J[:, :, 0].reshape(-1), J[:, :, 1].reshape(-1)
