"""Tracking metrics of the authors' supplementary material, from logged signals.

ALE  = sqrt((1/T) int y~^2 dt), y~ the offset of the robot from the time-matched
       desired pose, perpendicular to the desired heading;
TE   = |p(T) - p*(T)|;
ACS  = mean |dw/dt| = (sum of |jumps| of the applied w) / T, the total variation
       of the piecewise-constant command per second, which does not depend on the
       logging rate as long as every command change is logged;
ANCE = int w^2 dt / L, with L the length of the desired path.
"""

import numpy as np

from ts_drake.se2 import lateral_offsets


def _trapezoid_mean(times, values):
    duration = times[-1] - times[0]
    if duration <= 0:
        return float(values[0]) if len(values) else 0.0
    return float(np.trapezoid(values, times) / duration)


def average_lateral_error(times, actual, desired):
    """ALE [m] over logged poses (N x 3) and their time-matched desired poses (N x 3)."""
    return float(np.sqrt(_trapezoid_mean(times, lateral_offsets(actual, desired) ** 2)))


def terminal_error(actual, desired):
    """TE [m]: position error at the last sample."""
    return float(np.linalg.norm(np.asarray(actual)[-1, :2] - np.asarray(desired)[-1, :2]))


def average_control_smoothness(command_times, w):
    """ACS [rad/s^2]: total variation of the held command w per second."""
    duration = command_times[-1] - command_times[0]
    return float(np.sum(np.abs(np.diff(w))) / duration) if duration > 0 else 0.0


def average_normalised_control_effort(command_times, w, path_length):
    """ANCE [rad^2/(s m)]: integral of the held command w^2 over time, per metre of path."""
    dt = np.diff(command_times)
    return float(np.sum(np.asarray(w[:-1]) ** 2 * dt) / path_length) if path_length > 0 else 0.0


def tracking_metrics(times, actual, desired, command_times, command_w, path_length):
    """The metrics in the units of the paper's tables (errors in cm)."""
    return {
        "ale_cm": 100.0 * average_lateral_error(times, actual, desired),
        "te_cm": 100.0 * terminal_error(actual, desired),
        "acs": average_control_smoothness(command_times, command_w),
        "ance": average_normalised_control_effort(command_times, command_w, path_length),
    }
