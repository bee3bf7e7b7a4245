"""Image Jacobians against ViSP's check value and finite differences of the projection."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from ts_drake.se2 import integrate_unicycle
from ts_drake.sensors.camera import R_RC_LEVEL, CameraConfig, intrinsic_matrix, project_points, robot_pose_transform
from ts_drake.servo.jacobian import feature_columns, interaction_matrix, pixel_interaction_matrix, robot_to_camera_twist


def test_visp_check_value():
    L = interaction_matrix([0.12], [-0.2], [2.5])[0]
    np.testing.assert_allclose(L, [[-0.4, 0, 0.048, -0.024, -1.0144, -0.2], [0, -0.4, -0.08, 1.04, 0.024, -0.12]],
                               atol=1e-12)


def test_level_camera_twist_matches_the_closed_form():
    tx, ty, tz = 0.1, 0.03, 0.3
    M = robot_to_camera_twist(R_RC_LEVEL.matrix(), [tx, ty, tz])
    v, w = 0.3, 0.2
    np.testing.assert_allclose(M @ [v, w], [-w * tx, 0.0, v - w * ty, 0.0, -w, 0.0], atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_columns_are_the_derivative_of_the_projection(seed):
    rng = np.random.default_rng(seed)
    config = CameraConfig()
    K = intrinsic_matrix(config)
    # A random extrinsic: offsets in x, y and z, and a small tilt and pan.
    X_RC = RigidTransform(RollPitchYaw(rng.uniform(-0.2, 0.2, 3)), rng.uniform([-0.2, -0.2, 0.1], [0.3, 0.2, 0.6]))
    X_RC = RigidTransform(X_RC.rotation() @ R_RC_LEVEL, X_RC.translation())
    pose = np.array([rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-np.pi, np.pi)])
    X_WC = robot_pose_transform(pose) @ X_RC
    points_C = np.column_stack([rng.uniform(-1, 1, 20), rng.uniform(-0.7, 0.7, 20), rng.uniform(1, 6, 20)])
    points_W = X_WC.multiply(points_C.T).T
    u, v, Z = project_points(config, X_WC, points_W)
    L1, L2 = feature_columns(u, v, Z, K, robot_to_camera_twist(X_RC.rotation().matrix(), X_RC.translation()))

    def image_after(v_robot, w_robot, dt):
        moved = robot_pose_transform(integrate_unicycle(pose, v_robot, w_robot, dt)) @ X_RC
        uu, vv, _ = project_points(config, moved, points_W)
        return np.column_stack([uu, vv]).reshape(-1)

    h = 1e-5
    np.testing.assert_allclose((image_after(1.0, 0.0, h) - image_after(1.0, 0.0, -h)) / (2 * h), L1, rtol=1e-5,
                               atol=1e-4)
    np.testing.assert_allclose((image_after(0.0, 1.0, h) - image_after(0.0, 1.0, -h)) / (2 * h), L2, rtol=1e-5,
                               atol=1e-4)


def test_columns_are_the_interaction_matrix_times_the_twist_map():
    # feature_columns fills one buffer for speed; it must give pixel_interaction_matrix @ M to the bit.
    rng = np.random.default_rng(7)
    K = intrinsic_matrix(CameraConfig())
    X_RC = RigidTransform(RollPitchYaw(0.05, -0.1, 0.2).ToRotationMatrix() @ R_RC_LEVEL, [0.1, -0.05, 0.3])
    M = robot_to_camera_twist(X_RC.rotation().matrix(), X_RC.translation())
    u, v, Z = rng.uniform(0, 640, 50), rng.uniform(0, 480, 50), rng.uniform(0.3, 10.0, 50)
    J = pixel_interaction_matrix(u, v, Z, K) @ M
    L1, L2 = feature_columns(u, v, Z, K, robot_to_camera_twist(X_RC.rotation().matrix(), X_RC.translation()))
    assert np.array_equal(L1, J[:, :, 0].reshape(-1)) and np.array_equal(L2, J[:, :, 1].reshape(-1))
