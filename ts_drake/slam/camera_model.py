"""The rectified stereo rig seen by the SLAM estimator (OpenCV pixel convention)."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StereoRig:
    """Pinhole intrinsics of both (identical, rectified) cameras and their baseline.

    Pixel coordinates here follow OpenCV: pixel (i, j) has its centre at (i, j).
    Drake's renderer puts it at (i + 0.5, j + 0.5); `from_drake` converts.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    baseline: float
    width: int
    height: int

    @staticmethod
    def from_drake(fx, fy, cx, cy, baseline, width, height):
        return StereoRig(fx, fy, cx - 0.5, cy - 0.5, baseline, width, height)

    @property
    def K(self):
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def fx_baseline(self):
        return self.fx * self.baseline

    def project(self, p_C):
        """(uL, v, uR) of points in the left camera frame (N x 3)."""
        x, y, z = p_C[:, 0], p_C[:, 1], p_C[:, 2]
        u = self.fx * x / z + self.cx
        return u, self.fy * y / z + self.cy, u - self.fx_baseline / z

    def backproject(self, u, v, depth):
        """Points in the left camera frame (N x 3) from pixels and depths."""
        return np.column_stack([(u - self.cx) * depth / self.fx, (v - self.cy) * depth / self.fy, depth])

    def in_image(self, u, v, margin=0.0):
        return (u >= margin) & (u < self.width - margin) & (v >= margin) & (v < self.height - margin)
