"""Desired trajectories: feasible, at speed, from the start pose, close to the spline, clear of walls."""

import numpy as np
import pytest

from ts_drake.scenario import load_scenario
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.trajectory.templates import LONG, SHORT, TEMPLATES
from ts_drake.world.layout import distance_to_walls


def trajectory(name, **extra):
    text = "{trajectory: {name: %s%s}}" % (name, "".join(f", {k}: {v}" for k, v in extra.items()))
    return make_trajectory(load_scenario(None, text).trajectory)


@pytest.fixture(scope="module")
def trajectories():
    return {name: trajectory(name) for name in TEMPLATES}


def test_all_nine_templates():
    assert SHORT == ("SS", "SWT", "SST", "STS", "STT")
    assert LONG == ("LRU", "LLU", "LST", "LZZ")


@pytest.mark.parametrize("name", list(TEMPLATES))
def test_feasible_and_at_speed(trajectories, name):
    g = trajectories[name]
    assert np.abs(g.w).max() <= 0.5 + 1e-9
    speed = np.linalg.norm(np.diff(g.poses[:, :2], axis=0), axis=1) / np.diff(g.times)
    assert np.median(speed) == pytest.approx(0.3, rel=0.01)
    assert speed.min() > 0.28 and speed.max() < 0.36  # the look-ahead point settles in the first seconds
    np.testing.assert_allclose(speed, 0.5 * (g.v[1:] + g.v[:-1]), atol=0.005)
    assert np.abs(np.diff(g.v) / np.diff(g.times)).max() <= 0.55 + 1e-6


@pytest.mark.parametrize("name", list(TEMPLATES))
def test_starts_at_start_pose_and_stays_near_spline(trajectories, name):
    g = trajectories[name]
    start = TEMPLATES[name].start_pose
    np.testing.assert_allclose(g.poses[0], [start[0], start[1], np.radians(start[2])], atol=1e-12)
    d = np.sqrt(((g.poses[:, None, :2] - g.path[None, ::5]) ** 2).sum(-1)).min(axis=1)
    assert d.max() < 0.02


@pytest.mark.parametrize("name", list(TEMPLATES))
def test_clear_of_walls(trajectories, name):
    g = trajectories[name]
    assert distance_to_walls(g.poses[:, :2]).min() >= 0.5
    if name in LONG:
        assert g.length >= 20.0


def test_interpolation_is_consistent_with_the_twist(trajectories):
    g = trajectories["STT"]
    for t in np.linspace(0.3, g.duration - 0.3, 17):
        h = 1e-4
        d = (g.pose(t + h) - g.pose(t - h)) / (2 * h)
        v, w = g.twist(t)
        th = g.pose(t)[2]
        np.testing.assert_allclose(d, [v * np.cos(th), v * np.sin(th), w], atol=5e-3)


def test_custom_waypoints_and_start_pose():
    g = make_trajectory(load_scenario(None, "{trajectory: {name: custom, waypoints: [[0, 0, 0], [2, 1, 90]], "
                                            "start_pose: [1, 2, 90]}}").trajectory)
    np.testing.assert_allclose(g.poses[0], [1, 2, np.pi / 2], atol=1e-12)
    # (2, 1) in the start frame rotated by 90 deg is (-1, 2) from the start.
    assert np.linalg.norm(g.poses[-1, :2] - [0.0, 4.0]) < 0.15
    assert g.poses[-1, 2] == pytest.approx(np.pi, abs=0.2)  # the robot trails the carrot slightly
