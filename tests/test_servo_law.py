"""The TS law (eq. 13): exact feedforward on the trajectory, decay at about lambda, safe fallback."""

from types import SimpleNamespace

import numpy as np
import pytest

from ts_drake.se2 import integrate_unicycle
from ts_drake.sensors.camera import (
    CameraConfig,
    intrinsic_matrix,
    left_camera_pose,
    project_points,
    robot_pose_transform,
)
from ts_drake.servo.law import ServoLaw, trajectory_servoing_law
from ts_drake.servo.matching import match

CONFIG = CameraConfig()
K = intrinsic_matrix(CONFIG)
X_RC = left_camera_pose(CONFIG)
rng = np.random.default_rng(3)
POINTS_W = np.column_stack([rng.uniform(4, 9, 60), rng.uniform(-3, 3, 60), rng.uniform(0.0, 2.5, 60)])
IDS = np.arange(60)


def law(gain, feedforward=True):
    return ServoLaw(K, X_RC.rotation().matrix(), X_RC.translation(), gain, feedforward)


def S(ids, uv, depth):
    """A feature set as the law reads it."""
    return SimpleNamespace(ids=ids, uv=uv, depth=depth)


def features(pose):
    u, v, z = project_points(CONFIG, robot_pose_transform(pose) @ X_RC, POINTS_W)
    return np.column_stack([u, v]), z


def test_on_the_trajectory_the_law_returns_the_feedforward():
    pose = np.array([0.0, 0.0, 0.1])
    uv, z = features(pose)
    command = trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv, z), (0.3, 0.17), law(7.0))
    assert not command.fallback and command.matched == 60
    assert command.v == 0.3 and command.w == pytest.approx(0.17, abs=1e-12)


def test_only_shared_ids_count_and_order_does_not_matter():
    uv, z = features(np.zeros(3))
    order = rng.permutation(60)
    a = trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv + 1.0, z), (0.3, 0.0), law(5.0))
    b = trajectory_servoing_law(S(IDS[order], uv[order], z[order]),
                                S(np.r_[IDS, 99], np.r_[uv + 1.0, [[1, 1]]], np.r_[z, 1.0]), (0.3, 0.0), law(5.0))
    assert a.w == pytest.approx(b.w) and b.matched == 60


def test_matching_by_id_is_the_sorted_intersection():
    # match's binary search gives np.intersect1d's ids and rows, whatever the order, sizes and overlap.
    draw = np.random.default_rng(11)
    for k in range(300):
        a = draw.choice(500, draw.integers(0, 40), replace=False)
        b = a[:0] if k % 10 == 0 else draw.choice(500, draw.integers(0, 40), replace=False)
        found = match(SimpleNamespace(ids=a), SimpleNamespace(ids=b))
        ids, i, j = np.intersect1d(a, b, assume_unique=True, return_indices=True)
        assert np.array_equal(found.ids, ids) and np.array_equal(found.tracked, i) and np.array_equal(found.desired, j)


@pytest.mark.parametrize("n", [0, 1])
def test_too_few_features_fall_back_to_the_feedforward(n):
    uv, z = features(np.zeros(3))
    command = trajectory_servoing_law(S(IDS[:n], uv[:n], z[:n]), S(IDS, uv, z), (0.3, 0.2), law(7.0))
    assert command.fallback and (command.v, command.w) == (0.3, 0.2) and command.matched == n


@pytest.mark.parametrize("feedforward", [True, False])
def test_a_heading_error_decays_at_about_the_gain(feedforward):
    # Desired: straight along x at 0.3 m/s. Robot: same place, heading 0.05 rad off.
    gain, dt = 3.0, 0.002
    pose = np.array([0.0, 0.0, 0.05])
    errors = []
    for k in range(int(0.6 / dt)):
        desired = np.array([0.3 * k * dt, 0.0, 0.0])
        uv, z = features(pose)
        uv_d, z_d = features(desired)
        errors.append(np.linalg.norm(uv - uv_d))
        c = trajectory_servoing_law(S(IDS, uv, z), S(IDS, uv_d, z_d), (0.3, 0.0), law(gain, feedforward))
        pose = integrate_unicycle(pose, c.v, c.w, dt)
    errors = np.array(errors)
    t = np.arange(len(errors)) * dt
    rate = -np.polyfit(t[10:], np.log(errors[10:]), 1)[0]
    assert rate == pytest.approx(gain, rel=0.25)
