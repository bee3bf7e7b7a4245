"""Desired feature trajectories S*(t) by direct projection (the paper's eq. 6).

A feature pool is a set of points measured in the left camera frame at one
robot pose g_hat (the pose believed when the pool was taken). Along the desired
trajectory, the points seen from the desired camera pose g*(t) X_RC are

    p_C*(t) = X_RC^-1 (g_hat^-1 g*(t))^-1 X_RC p_C,

and S*(t) is their projection. Integrating eq. (12) from the pool gives the
same thing (a test checks it); the direct form is exact and costs one
transform per step.
"""

import numpy as np
from pydrake.math import RigidTransform

from ts_drake import se2
from ts_drake.sensors.camera import intrinsic_matrix, project_camera_points, robot_pose_transform


def pool_to_desired_camera(pool_pose, desired_pose, X_RC: RigidTransform):
    """X_DP: the pool camera's frame in the desired camera's."""
    relative = robot_pose_transform(se2.relative(pool_pose, desired_pose))  # desired robot frame in the pool's
    return X_RC.inverse() @ relative.inverse() @ X_RC


def desired_points(p_C, pool_pose, desired_pose, X_RC: RigidTransform):
    """Pool points (N x 3, camera frame at `pool_pose`) seen from the camera at `desired_pose` (N x 3)."""
    return pool_to_desired_camera(pool_pose, desired_pose, X_RC).multiply(np.asarray(p_C, float).T).T


def desired_depth_sensitivity(p_C, pool_pose, desired_pose, X_RC, camera_config, K=None):
    """ds*/dZ (N x 2) [px/m]: how far S* moves when a pool point slides along its pool ray by one metre of
    depth (the direction in which stereo is uncertain). K: as for `desired_features`."""
    p_C = np.asarray(p_C, float)
    X_DP = pool_to_desired_camera(pool_pose, desired_pose, X_RC)
    p_D = X_DP.multiply(p_C.T).T
    ray_D = (X_DP.rotation().matrix() @ (p_C / p_C[:, 2:3]).T).T  # dp_D/dZ
    K = intrinsic_matrix(camera_config) if K is None else K
    x, y, z = p_D.T
    du = K[0, 0] * (ray_D[:, 0] / z - x * ray_D[:, 2] / z**2)
    dv = K[1, 1] * (ray_D[:, 1] / z - y * ray_D[:, 2] / z**2)
    return np.column_stack([du, dv])


def desired_features(p_C, pool_pose, desired_pose, X_RC, camera_config, near=0.1, K=None):
    """(u, v, depth, visible) of the pool at the desired pose; visible: in front of the camera and in the image.

    Pixels follow Drake's convention (pixel centres at i + 0.5). K: the intrinsics the robot believes in
    (default: the camera's own); the pool's points were measured with them, so they project back with them.
    """
    u, v, z = project_camera_points(camera_config, desired_points(p_C, pool_pose, desired_pose, X_RC), K)
    visible = (z > near) & (u >= 0) & (u < camera_config.width) & (v >= 0) & (v < camera_config.height)
    return u, v, z, visible
