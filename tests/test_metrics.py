"""Metrics against hand-computed values on synthetic trajectories."""

import numpy as np
import pytest

from ts_drake import metrics
from ts_drake.se2 import lateral_offsets


def straight(times, speed=0.3, heading=0.0):
    s = speed * times
    return np.column_stack([s * np.cos(heading), s * np.sin(heading), np.full_like(times, heading)])


def test_constant_offset():
    t = np.linspace(0, 10, 1001)
    desired = straight(t, heading=0.7)
    offset = np.array([-np.sin(0.7), np.cos(0.7)]) * 0.02  # 2 cm to the left of the heading
    actual = desired.copy()
    actual[:, :2] += offset
    assert metrics.average_lateral_error(t, actual, desired) == pytest.approx(0.02)
    assert metrics.terminal_error(actual, desired) == pytest.approx(0.02)
    np.testing.assert_allclose(lateral_offsets(actual, desired), 0.02)


def test_sinusoidal_offset_rms_and_along_track_error_ignored():
    t = np.linspace(0, 8, 8001)  # 4 periods of 2 s
    desired = straight(t)
    actual = desired.copy()
    actual[:, 1] += 0.03 * np.sin(np.pi * t)
    actual[:, 0] -= 0.05  # lagging 5 cm along the path is not lateral error
    assert metrics.average_lateral_error(t, actual, desired) == pytest.approx(0.03 / np.sqrt(2), rel=1e-4)
    assert metrics.terminal_error(actual, desired) == pytest.approx(np.hypot(0.05, 0.03 * np.sin(8 * np.pi)))


def test_smoothness_and_effort():
    t = np.arange(0, 2.01, 0.01)  # 2 s
    w = np.where(t < 1.0, 0.1, -0.2)  # one jump of 0.3 rad/s
    assert metrics.average_control_smoothness(t, w) == pytest.approx(0.3 / 2.0)
    # int w^2 dt = 0.01 * 1 + 0.04 * 1 over a 4 m path.
    assert metrics.average_normalised_control_effort(t, w, 4.0) == pytest.approx(0.05 / 4.0, rel=1e-9)


def test_tracking_metrics_units():
    t = np.linspace(0, 1, 11)
    desired = straight(t)
    actual = desired + [0.0, 0.01, 0.0]
    m = metrics.tracking_metrics(t, actual, desired, t, np.zeros_like(t), 0.3)
    assert m["ale_cm"] == pytest.approx(1.0) and m["te_cm"] == pytest.approx(1.0)
    assert m["acs"] == 0.0 and m["ance"] == 0.0
