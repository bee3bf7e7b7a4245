"""Cubic Hermite path through planar waypoints, with the waypoint yaws as tangents."""

import numpy as np


class HermitePath:
    """A C1 planar path through waypoints (x, y, yaw_rad), resampled by arc length.

    Each segment is the cubic Hermite curve whose end tangents point along the
    waypoint yaws, with magnitude equal to the chord length (the usual choice,
    which keeps the curve close to a circular arc for moderate turns).
    """

    def __init__(self, waypoints, samples_per_segment=2000):
        waypoints = np.asarray(waypoints, float)
        points = []
        for (x0, y0, a0), (x1, y1, a1) in zip(waypoints[:-1], waypoints[1:]):
            p0, p1 = np.array([x0, y0]), np.array([x1, y1])
            scale = np.linalg.norm(p1 - p0)
            m0 = scale * np.array([np.cos(a0), np.sin(a0)])
            m1 = scale * np.array([np.cos(a1), np.sin(a1)])
            s = np.linspace(0.0, 1.0, samples_per_segment, endpoint=False)[:, None]
            h00 = 2 * s**3 - 3 * s**2 + 1
            h10 = s**3 - 2 * s**2 + s
            h01 = -2 * s**3 + 3 * s**2
            h11 = s**3 - s**2
            points.append(h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1)
        points.append(waypoints[-1:, :2])
        self.points = np.vstack(points)
        steps = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.arc_length = np.concatenate([[0.0], np.cumsum(steps)])
        self.length = float(self.arc_length[-1])

    def position(self, s):
        """Point(s) at arc length s (clamped to the path), shape (..., 2)."""
        s = np.clip(s, 0.0, self.length)
        return np.stack([np.interp(s, self.arc_length, self.points[:, 0]),
                         np.interp(s, self.arc_length, self.points[:, 1])], axis=-1)
