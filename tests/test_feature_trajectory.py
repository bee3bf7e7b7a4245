"""S*(t) by direct projection equals the integral of eq. (12) along the desired trajectory."""

import numpy as np

from ts_drake.scenario import load_scenario
from ts_drake.sensors.camera import CameraConfig, intrinsic_matrix, left_camera_pose
from ts_drake.servo.feature_trajectory import desired_features
from ts_drake.servo.jacobian import robot_to_camera_twist
from ts_drake.trajectory.desired import make_trajectory


def test_direct_projection_equals_the_integrated_feature_dynamics():
    config = CameraConfig()
    X_RC = left_camera_pose(config)
    g = make_trajectory(load_scenario(None, "{trajectory: {name: STT}}").trajectory)
    rng = np.random.default_rng(0)
    p_C = np.column_stack([rng.uniform(-2, 2, 40), rng.uniform(-0.25, 0.25, 40), rng.uniform(5, 10, 40)])
    start = g.pose(2.0)
    M = robot_to_camera_twist(X_RC.rotation().matrix(), X_RC.translation())

    def dynamics(t, P):
        # A static point seen from a moving camera: P' = -v_C - omega_C x P, (v_C, omega_C) = M (v*, w*).
        twist = M @ g.twist(t)
        return -twist[:3] - np.cross(twist[3:], P)

    P, t, dt = p_C.copy(), 2.0, 0.002
    while t < 6.0 - 1e-9:  # RK4 over 4 s
        k1 = dynamics(t, P)
        k2 = dynamics(t + dt / 2, P + dt / 2 * k1)
        k3 = dynamics(t + dt / 2, P + dt / 2 * k2)
        k4 = dynamics(t + dt, P + dt * k3)
        P, t = P + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + dt
    K = intrinsic_matrix(config)
    u_int, v_int = K[0, 0] * P[:, 0] / P[:, 2] + K[0, 2], K[1, 1] * P[:, 1] / P[:, 2] + K[1, 2]
    u, v, z, visible = desired_features(p_C, start, g.pose(6.0), X_RC, config)
    assert visible.sum() > 10
    assert np.max(np.hypot(u - u_int, v - v_int)[visible]) < 0.1
    np.testing.assert_allclose(z, P[:, 2], rtol=1e-3)


def test_pool_pose_reproduces_the_pool_and_hidden_points_drop_out():
    config = CameraConfig()
    X_RC = left_camera_pose(config)
    p_C = np.array([[0.5, 0.1, 3.0], [0.0, 0.0, 0.5], [-3.0, 0.0, 1.0]])
    pose = np.array([1.0, 2.0, 0.3])
    u, v, z, visible = desired_features(p_C, pose, pose, X_RC, config)
    K = intrinsic_matrix(config)
    np.testing.assert_allclose(u[0], K[0, 0] * 0.5 / 3.0 + K[0, 2])
    np.testing.assert_allclose(z, p_C[:, 2])
    assert list(visible) == [True, True, False]  # the third is outside the image
    # One metre forward the second point (0.5 m ahead) is behind the camera.
    ahead = pose + [np.cos(0.3), np.sin(0.3), 0.0]
    _, _, z, visible = desired_features(p_C, pose, ahead, X_RC, config)
    assert z[1] < 0 and not visible[1]
