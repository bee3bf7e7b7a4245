"""Sensor disturbances between the cameras and the estimator: lost and late frames, dark and flickering
images, a wrong calibration.

Every draw is addressed by (seed, stream, frame index), as in `ts_drake.noise`, so a frame's fate does
not depend on what happened to the frames before it, and the same scenario and seed give the same
faults. The world's disturbances (walkers, plain walls, slippery floor) live with the world and the
plant.
"""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ts_drake import noise
from ts_drake.yaml_schema import show

# Stream numbers of the draws below (see ts_drake.noise).
FRAME_DROP, LATENCY_SPIKE, EXPOSURE_GAIN, CALIBRATION_SIGNS = 0xD409, 0x1A7E, 0xE7A0, 0xCA1B


@dataclass
class DisturbanceConfig:
    # Probability that a camera frame never reaches the estimator or tracker (lost in transport).
    frame_drop_prob: float = 0.0
    # Probability that processing a frame stalls: its result is published `latency_spike_s` later than
    # the latency, and the frames that arrive during the stall are skipped (the estimator is busy).
    latency_spike_prob: float = 0.0
    # The extra delay of a stalled frame [s].
    latency_spike_s: float = 0.1
    # Intervals [[t0, t1], ...] [s] during which both cameras see black (lights out, lens covered).
    blackouts: list[list[float]] = field(default_factory=list)
    # Global gain of each frame's images (both cameras alike, as a synchronised rig's auto-exposure
    # flickers): exp(N(0, std^2)), so 0.3 gives a gain between 0.55 and 1.8 for 95 % of the frames.
    exposure_gain_std: float = 0.0
    # The estimator's fx, fy and baseline are each off by this much [%], with signs drawn from the seed
    # (the images are rendered with the true camera).
    calibration_error_pct: float = 0.0


MAX_CALIBRATION_ERROR_PCT = 50.0  # beyond this the "camera model" describes another camera


def check(config: DisturbanceConfig, error):
    """Raises error(message) (a one-line ScenarioError) for a bad value, naming the field."""

    def require(ok, message):
        if not ok:
            raise error(message)

    def number(value):
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)

    for name in ("frame_drop_prob", "latency_spike_prob"):
        value = getattr(config, name)
        require(number(value) and 0.0 <= value <= 1.0,
                f"disturbances.{name} must be a probability in [0, 1], got {show(value)}")
    require(number(config.latency_spike_s) and config.latency_spike_s > 0,
            f"disturbances.latency_spike_s must be a positive number [s], got {show(config.latency_spike_s)}")
    require(number(config.exposure_gain_std) and config.exposure_gain_std >= 0,
            f"disturbances.exposure_gain_std must be >= 0, got {show(config.exposure_gain_std)}")
    require(number(config.calibration_error_pct) and 0 <= config.calibration_error_pct < MAX_CALIBRATION_ERROR_PCT,
            f"disturbances.calibration_error_pct must be in [0, {MAX_CALIBRATION_ERROR_PCT:g}) %, "
            f"got {show(config.calibration_error_pct)}")
    for i, interval in enumerate(config.blackouts):
        require(isinstance(interval, list) and len(interval) == 2 and all(number(t) for t in interval)
                and 0 <= interval[0] < interval[1],
                f"disturbances.blackouts[{i}] must be [t0, t1] with 0 <= t0 < t1 [s], got {show(interval)}")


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


def blackout_seconds(config: DisturbanceConfig, end_s, start_s=0.0):
    """Total blackout time within [start_s, end_s] [s] (overlapping intervals count once)."""
    covered, total = start_s, 0.0
    for t0, t1 in sorted((max(t0, start_s), min(t1, end_s)) for t0, t1 in config.blackouts):
        t0 = max(t0, covered)
        if t1 > t0:
            total += t1 - t0
            covered = t1
    return total
