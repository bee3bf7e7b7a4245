"""Rigid transforms as 4 x 4 numpy matrices: inverse, applying one to points, a planar motion."""

import math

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


def planar_transform(x, y, theta):
    """The 4 x 4 matrix of a planar motion (x, y, theta) about the vertical (z up)."""
    c, s = math.cos(theta), math.sin(theta)
    X = np.eye(4)
    X[:2, :2] = [[c, -s], [s, c]]
    X[0, 3], X[1, 3] = x, y
    return X
