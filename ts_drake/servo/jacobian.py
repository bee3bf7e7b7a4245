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


def robot_to_camera_twist(R_RC, p_RC):
    """6 x 2 matrix M with (v_C, omega_C) = M (v, w) for a camera with rotation R_RC (3 x 3) and origin p_RC in
    the robot frame."""
    R = np.asarray(R_RC, float)
    p = np.asarray(p_RC, float)
    z = np.array([0.0, 0.0, 1.0])
    M = np.zeros((6, 2))
    M[:3, 0] = R.T @ np.array([1.0, 0.0, 0.0])
    M[:3, 1] = R.T @ np.cross(z, p)
    M[3:, 1] = R.T @ z
    return M


def feature_columns(u, v, Z, K, twist_map):
    """Per-feature columns L1 = ds/dv and L2 = ds/dw, stacked as (u1, v1, u2, v2, ...): two (2N,) arrays.
    twist_map: robot_to_camera_twist(R_RC, p_RC) of the camera's mount.

    The same numbers as pixel_interaction_matrix(u, v, Z, K) @ twist_map, to the bit, written into
    one buffer: np.stack's bookkeeping cost more than the arithmetic at a few hundred features."""
    M = twist_map
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    x, y, Z = (np.asarray(u, float) - cx) / fx, (np.asarray(v, float) - cy) / fy, np.asarray(Z, float)
    L = np.empty((len(x), 2, 6))
    inverse_depth, xy = 1.0 / Z, x * y
    L[:, 0, 0], L[:, 0, 1], L[:, 0, 2], L[:, 0, 3], L[:, 0, 4], L[:, 0, 5] = (
        -inverse_depth, 0.0, x / Z, xy, -(1.0 + x * x), y)
    L[:, 1, 0], L[:, 1, 1], L[:, 1, 2], L[:, 1, 3], L[:, 1, 4], L[:, 1, 5] = (
        0.0, -inverse_depth, y / Z, 1.0 + y * y, -xy, -x)
    L[:, 0] *= fx
    L[:, 1] *= fy
    J = L.reshape(-1, 6) @ M  # (2N, 2)
    return J[:, 0].copy(), J[:, 1].copy()
