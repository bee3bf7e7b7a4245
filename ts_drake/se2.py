"""Planar poses g = (x, y, theta) and the few SE(2) operations the project needs."""

import numpy as np


def travelled(poses):
    """Cumulative distance along a sequence of poses (N x >= 2, x and y first) [m], starting at 0."""
    steps = np.linalg.norm(np.diff(np.asarray(poses)[:, :2], axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def wrap_angle(angle):
    """Wraps angles to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def compose(a, b):
    """a * b for planar poses."""
    x, y, th = a
    c, s = np.cos(th), np.sin(th)
    return np.array([x + c * b[0] - s * b[1], y + s * b[0] + c * b[1], wrap_angle(th + b[2])])


def inverse(a):
    x, y, th = a
    c, s = np.cos(th), np.sin(th)
    return np.array([-c * x - s * y, s * x - c * y, wrap_angle(-th)])


def relative(a, b):
    """a^-1 * b: pose b expressed in the frame of pose a."""
    return compose(inverse(a), b)


def lateral_offsets(actual_xy, desired_poses):
    """Signed offsets of actual positions perpendicular to the desired headings (N,)."""
    d = np.asarray(actual_xy)[:, :2] - np.asarray(desired_poses)[:, :2]
    th = np.asarray(desired_poses)[:, 2]
    return -np.sin(th) * d[:, 0] + np.cos(th) * d[:, 1]


def along_track_offsets(actual_xy, desired_poses):
    """Signed offsets of actual positions along the desired headings (N,; +: ahead)."""
    d = np.asarray(actual_xy)[:, :2] - np.asarray(desired_poses)[:, :2]
    th = np.asarray(desired_poses)[:, 2]
    return np.cos(th) * d[:, 0] + np.sin(th) * d[:, 1]


def integrate_unicycle(pose, v, w, dt):
    """Exact pose after moving with constant (v, w) for dt (an arc, or a line when w = 0)."""
    x, y, th = pose
    if abs(w) < 1e-9:
        # Second-order term keeps the step smooth as w -> 0.
        return np.array([x + v * dt * np.cos(th + 0.5 * w * dt),
                         y + v * dt * np.sin(th + 0.5 * w * dt), th + w * dt])
    th1 = th + w * dt
    r = v / w
    return np.array([x + r * (np.sin(th1) - np.sin(th)), y - r * (np.cos(th1) - np.cos(th)), th1])


def motion_under_commands(history, t_from, t_to):
    """The planar motion (x, y, theta) over [t_from, t_to] of a unicycle that follows the commands of
    `history` exactly (rows of start time, v, w, oldest first, each held until the next starts; NaN rows
    unused), in its frame at t_from."""
    pose = np.zeros(3)
    history = np.asarray(history, float)
    starts = history[:, 0]
    ends = np.append(starts[1:], np.inf)
    for start, end, (_, v, w) in zip(starts, ends, history):
        dt = min(end, t_to) - max(start, t_from)
        if np.isfinite(start) and dt > 0:
            pose = integrate_unicycle(pose, v, w, dt)
    return pose
