"""A ground robot's motion between two camera poses: what a differential drive on a flat floor allows.

Such a robot moves forward and turns about the vertical: between two frames its body neither slides
sideways nor rises, rolls or pitches. Tracking uses this to tell a pose that the static scene gives from
one that a close moving object (a walker) gives. Far points fix the camera's rotation but hardly its
translation, so a walker's points, a fifth to a quarter of the tracked ones, are explained exactly by a sideways
slide with the turn that keeps the far points in place, and no reprojection test refuses them.
"""

import math

import numpy as np

from ts_drake.slam.geometry import invert, planar_transform

# The 99 % chi-square bound with 4 degrees of freedom (lateral, vertical, roll, pitch).
CHI2_4_99 = 13.277


def robot_motion(X_RC, T_MC_before, T_MC_after):
    """The robot's body motion between two camera poses (4 x 4, the robot after in the robot before).

    X_RC is the camera in the robot frame (x forward, y left, z up)."""
    return X_RC @ invert(T_MC_before) @ T_MC_after @ invert(X_RC)


def off_ground_motion(X, sigma_m, sigma_rad):
    """The parts of a body motion X that a ground robot cannot make, whitened: (lateral, vertical) / sigma_m
    and (roll, pitch) / sigma_rad."""
    roll = math.atan2(X[2, 1], X[2, 2])
    pitch = -math.asin(min(1.0, max(-1.0, X[2, 0])))
    return np.array([X[1, 3] / sigma_m, X[2, 3] / sigma_m, roll / sigma_rad, pitch / sigma_rad])


def planar_motion(X):
    """The ground robot's part of a body motion X: its forward translation and its yaw, nothing else."""
    return planar_transform(X[0, 3], 0.0, math.atan2(X[1, 0], X[0, 0]))


def planar_pose(X_RC, T_MC_before, T_MC_after):
    """T_MC_after with the robot's motion since T_MC_before reduced to its planar part."""
    X = planar_motion(robot_motion(X_RC, T_MC_before, T_MC_after))
    return T_MC_before @ invert(X_RC) @ X @ X_RC
