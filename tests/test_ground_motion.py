"""A ground robot's motion between camera poses (ts_drake.slam.ground_motion), against closed forms."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from ts_drake.scenario import Scenario
from ts_drake.sensors.camera import left_camera_pose
from ts_drake.slam.ground_motion import off_ground_motion, planar_pose, robot_motion

X_RC = left_camera_pose(Scenario().camera).GetAsMatrix4()


def body(x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0):
    return RigidTransform(RollPitchYaw(roll, pitch, yaw), [x, y, z]).GetAsMatrix4()


def camera(robot):
    return robot @ X_RC


@pytest.fixture
def before():
    return body(1.0, -2.0, 0.0, yaw=0.7)


def test_an_arc_is_a_ground_robots_motion(before):
    # A unicycle arc: 2 cm forward along a chord turned by half the 3 deg heading change.
    yaw = math.radians(3.0)
    arc = body(0.02 * math.cos(yaw / 2), 0.02 * math.sin(yaw / 2), yaw=yaw)
    X = robot_motion(X_RC, camera(before), camera(before @ arc))
    np.testing.assert_allclose(X, arc, atol=1e-12)
    off = off_ground_motion(X, 0.003, math.radians(0.3))
    assert off[1:] == pytest.approx([0, 0, 0], abs=1e-9)  # no rise, roll or pitch
    assert off[0] == pytest.approx(0.02 * math.sin(yaw / 2) / 0.003)  # the chord's own sideways part


def test_a_slide_a_rise_a_roll_and_a_pitch_are_whitened_by_their_sigmas(before):
    X = robot_motion(X_RC, camera(before), camera(before @ body(0.01, 0.006, -0.003)))
    np.testing.assert_allclose(off_ground_motion(X, 0.003, 0.01), [2.0, -1.0, 0.0, 0.0], atol=1e-12)
    X = robot_motion(X_RC, camera(before), camera(before @ body(roll=0.004)))
    np.testing.assert_allclose(off_ground_motion(X, 0.003, 0.01), [0.0, 0.0, 0.4, 0.0], atol=1e-12)
    X = robot_motion(X_RC, camera(before), camera(before @ body(pitch=-0.002)))
    np.testing.assert_allclose(off_ground_motion(X, 0.003, 0.01), [0.0, 0.0, 0.0, -0.2], atol=1e-12)


def test_the_planar_pose_keeps_the_forward_move_and_the_turn_only(before):
    after = camera(before @ body(0.03, 0.02, 0.01, roll=0.01, pitch=0.02, yaw=0.05))
    planar = planar_pose(X_RC, camera(before), after)
    X = robot_motion(X_RC, camera(before), planar)
    np.testing.assert_allclose(X, body(0.03, yaw=math.atan2(X[1, 0], X[0, 0])), atol=1e-12)
    yaw = RollPitchYaw(robot_motion(X_RC, camera(before), after)[:3, :3]).yaw_angle()
    assert math.atan2(X[1, 0], X[0, 0]) == pytest.approx(yaw, abs=1e-3)  # roll and pitch of 1-2 deg aside
