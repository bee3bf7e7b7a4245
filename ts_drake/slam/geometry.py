"""Rigid transforms as 4 x 4 numpy matrices: inverse, applying one to points, skew matrices."""

import numpy as np


def invert(T):
    R, t = T[:3, :3], T[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ t
    return out


def transform(T, points):
    """T applied to points (N x 3)."""
    return points @ T[:3, :3].T + T[:3, 3]


def skew(p):
    """Stacked skew-symmetric matrices of the rows of p (N x 3 -> N x 3 x 3)."""
    z = np.zeros(len(p))
    return np.stack([np.stack([z, -p[:, 2], p[:, 1]], 1), np.stack([p[:, 2], z, -p[:, 0]], 1),
                     np.stack([-p[:, 1], p[:, 0], z], 1)], 1)
