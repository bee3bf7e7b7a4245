"""The rectified stereo rig seen by the SLAM estimator (OpenCV pixel convention), made from the
scenario's camera, and the grey images it takes."""

from dataclasses import dataclass

import cv2
import numpy as np

from ts_drake.sensors.camera_config import CameraConfig, focal_length_px, principal_point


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


def stereo_rig(camera: CameraConfig):
    """The estimator's camera model of the scenario's camera."""
    f = focal_length_px(camera)
    cx, cy = principal_point(camera)
    return StereoRig.from_drake(f, f, cx, cy, camera.baseline, camera.width, camera.height)


def gray_image(image, name, rig):
    if image is None:
        raise ValueError(f"{name} image is missing")
    image = np.asarray(image)
    if image.dtype != np.uint8:
        raise ValueError(f"{name} image has type {image.dtype}, expected uint8")
    if image.ndim == 3 and image.shape[2] in (3, 4):
        image = cv2.cvtColor(image[..., :3], cv2.COLOR_RGB2GRAY)
    if image.ndim != 2:
        raise ValueError(f"{name} image has shape {image.shape}, expected H x W or H x W x 3")
    if image.shape != (rig.height, rig.width):
        raise ValueError(f"{name} image is {image.shape[1]}x{image.shape[0]}, expected {rig.width}x{rig.height}")
    return image
