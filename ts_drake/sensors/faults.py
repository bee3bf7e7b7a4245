"""Sensor faults between the cameras and the estimator: lost and late frames, dark, flickering and
blurred images, a wrong calibration (the fields of ts_drake.disturbances.DisturbanceConfig).

Every draw is addressed by (seed, stream, frame index), as in `ts_drake.noise`, so a frame's fate does
not depend on what happened to the frames before it, and the same scenario and seed give the same
faults.
"""

import dataclasses
import math
from dataclasses import dataclass

import cv2
import numpy as np

from ts_drake import noise
from ts_drake.disturbances import DisturbanceConfig
from ts_drake.sensors.camera import camera_info, intrinsic_matrix, left_camera_pose

# Stream numbers of the draws below (see ts_drake.noise).
FRAME_DROP, LATENCY_SPIKE, EXPOSURE_GAIN, CALIBRATION_SIGNS = 0xD409, 0x1A7E, 0xE7A0, 0xCA1B


def _uniform(seed, stream, k):
    """A uniform draw in [0, 1) for frame k of a stream."""
    return float(noise.generator(seed, stream, k).random())


@dataclass(frozen=True)
class FrameFate:
    """What the disturbances do to frame k on its way to the estimator."""

    dropped: bool
    stall_s: float  # extra publication delay (0: none)
    dark: bool  # in a blackout
    gain: float  # image gain (1: none)


def frame_fate(config: DisturbanceConfig, seed, k, t) -> FrameFate:
    dropped = config.frame_drop_prob > 0 and _uniform(seed, FRAME_DROP, k) < config.frame_drop_prob
    spiked = config.latency_spike_prob > 0 and _uniform(seed, LATENCY_SPIKE, k) < config.latency_spike_prob
    dark = any(t0 <= t < t1 for t0, t1 in config.blackouts)
    gain = 1.0
    if config.exposure_gain_std > 0:
        gain = math.exp(config.exposure_gain_std * noise.generator(seed, EXPOSURE_GAIN, k).standard_normal())
    return FrameFate(dropped, config.latency_spike_s if spiked else 0.0, dark, gain)


def expose(image, fate: FrameFate):
    """The image the estimator receives: black in a blackout, else scaled by the gain (saturating)."""
    if image is None:
        return None
    if fate.dark:
        return np.zeros_like(image)
    if fate.gain == 1.0:
        return image
    return np.clip(np.rint(image.astype(np.float32) * fate.gain), 0, 255).astype(np.uint8)


def received_images(left, right, fate: FrameFate, pixel_noise_std, seed, k, blur=None):
    """The pair (right may be None) the estimator receives of frame k's rendered one, in the sensor's order:
    the scene blurred over the exposure (blur: (K, omega_C, exposure_s) of `rotation_blur`, or None), the
    frame's gain, then the read noise of `pixel_noise_std` grey levels (frame k's stream). Black frames
    never reach here (nothing is rendered)."""
    from ts_drake.sensors.frame_grabber import add_frame_noise

    if blur is not None:
        left = rotation_blur(left, *blur)
        right = None if right is None else rotation_blur(right, *blur)
    left, right = expose(left, fate), expose(right, fate)
    if pixel_noise_std > 0:
        left, right = add_frame_noise(left, right, pixel_noise_std, seed, k)
    return left, right


def calibration_scales(config: DisturbanceConfig, seed):
    """(fx, fy, baseline) factors of the estimator's camera model: each 1 +- calibration_error_pct / 100."""
    if config.calibration_error_pct == 0:
        return np.ones(3)
    signs = np.where(noise.generator(seed, CALIBRATION_SIGNS).random(3) < 0.5, -1.0, 1.0)
    return 1.0 + signs * config.calibration_error_pct / 100.0


def miscalibrated(rig, config: DisturbanceConfig, seed):
    """The rig (a slam.camera_model.StereoRig) the estimator believes in: the true one with fx, fy and the
    baseline scaled."""
    sx, sy, sb = calibration_scales(config, seed)
    return dataclasses.replace(rig, fx=rig.fx * sx, fy=rig.fy * sy, baseline=rig.baseline * sb)


def believed_intrinsics(camera, config: DisturbanceConfig, seed):
    """(K, baseline) of the camera model the robot believes in, Drake's pixel convention: the one `miscalibrated`
    gives its estimator, which every consumer of its features (the servo law, the feature-trajectory generator)
    shares, as one calibration file on a real robot."""
    sx, sy, sb = calibration_scales(config, seed)
    K = intrinsic_matrix(camera).astype(float)
    K[0, 0] *= sx
    K[1, 1] *= sy
    return K, camera.baseline * sb


def servo_camera_model(scenario):
    """(K, baseline) that the servo law and the feature-trajectory generator use: the estimator's
    (miscalibrated) ones under a calibration error, else None (the camera's own). Exact features come from the
    true camera, so they keep it."""
    from ts_drake.methods import method_of

    if scenario.disturbances.calibration_error_pct > 0 and method_of(scenario).feature_source != "ground_truth":
        return believed_intrinsics(scenario.camera, scenario.disturbances, scenario.random_seed)
    return None


def servo_intrinsics(scenario):
    """The K of `servo_camera_model`, or None."""
    model = servo_camera_model(scenario)
    return None if model is None else model[0]


MAX_BLUR_STEP_PX = 0.5  # the views averaged by rotation_blur are at most this far apart


def blur_model(camera):
    """(K, yaw axis) of `rotation_blur` for a camera config: OpenCV's intrinsics (pixel centres at integers)
    and the axis, in the left optical frame, that the camera turns about when the robot yaws."""
    info = camera_info(camera)
    K = np.array([[info.focal_x(), 0, info.center_x() - 0.5], [0, info.focal_y(), info.center_y() - 0.5],
                  [0, 0, 1.0]])
    return K, np.asarray(left_camera_pose(camera).rotation().inverse().multiply([0.0, 0.0, 1.0]))


def rotation_blur(image, K, omega_C, exposure_s):
    """The image a camera turning at omega_C (rad/s, in its own frame) integrates over the exposure that
    ends at the capture: the mean of the views along the way.

    A point's pixel a time tau before the capture is K Exp(omega_C tau) K^-1 applied to its pixel now,
    whatever its depth, so each earlier view is a homography of the captured one (BORDER_REPLICATE fills
    the few pixels that enter the image). The views are spaced by at most MAX_BLUR_STEP_PX.
    """
    omega_C = np.asarray(omega_C, float)
    angle = float(np.linalg.norm(omega_C)) * exposure_s
    h, w = image.shape[:2]
    reach = 1.0 + ((w / 2) / K[0, 0]) ** 2 + ((h / 2) / K[1, 1]) ** 2  # the flow's largest factor, at a corner
    step = K[0, 0] * angle * reach
    if step < MAX_BLUR_STEP_PX:
        return image
    n = int(np.ceil(step / MAX_BLUR_STEP_PX)) + 1
    K_inv = np.linalg.inv(K)
    total = np.zeros(image.shape, np.float32)
    for tau in np.linspace(0.0, exposure_s, n):
        H = K @ cv2.Rodrigues(omega_C * tau)[0] @ K_inv
        total += cv2.warpPerspective(image, H, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return np.clip(np.rint(total / n), 0, 255).astype(np.uint8)

