"""The scenario's disturbances: what the real world does to a run (the paper's closing caveat).

Sensor faults between the cameras and the estimator (ts_drake/sensors/faults.py), plain stretches
of the world (ts_drake/world/build.py) and a slippery floor (the plant). Every field defaults to
off; every draw is seeded from the scenario.
"""

from dataclasses import dataclass, field

from ts_drake.checks import is_finite_number as finite
from ts_drake.checks import require
from ts_drake.ranges import Range, closed, positive, probability
from ts_drake.yaml_schema import show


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
    # Blur each image along the camera's rotation during its exposure (the robot's yaw rate: a turning
    # robot smears the whole view; the translation's blur, a few millimetres, is left out).
    motion_blur: bool = False
    # The exposure time of motion_blur [s], ending at the capture.
    exposure_s: float = 0.01
    # The estimator's fx, fy and baseline are each off by this much [%], with signs drawn from the seed
    # (the images are rendered with the true camera).
    calibration_error_pct: float = 0.0
    # People (0.5 x 0.3 x 1.8 m, textured boxes) crossing the robot's path at 1 m/s, once each, at
    # `walkers` points spread along it (ts_drake/world/walkers.py); real geometry, so every camera and
    # the replay sees them.
    walkers: int = 0
    # Textureless stretches: [[x0, y0, x1, y1], ...], floor-plan boxes [m] whose walls, floor and
    # ceiling are drawn plain grey (a variant of the corridors world, cached; the geometry is unchanged).
    textureless: list[list[float]] = field(default_factory=list)
    # Slippery floor: [[x0, y0, x1, y1, slip_std], ...], boxes of the floor plan [m] inside which the
    # wheels' slip has this standard deviation instead of plant.slip_std.
    slip_patches: list[list[float]] = field(default_factory=list)
    # The range of each number (ts_drake/ranges.py).
    RANGES = {
        "frame_drop_prob": probability(), "latency_spike_prob": probability(), "latency_spike_s": positive(10, " s"),
        "exposure_gain_std": closed(0, 3),  # the gain is exp(std N(0, 1)): 1000 overflowed mid-run
        "exposure_s": positive(0.1, " s"), "calibration_error_pct": Range(0, 50, " %", high_open=True),
        "walkers": closed(0, 20),
    }

    def sensor_fields_set(self):
        """The names of the set fields that act between the scene and the estimator (`acts_on_sensors`)."""
        names = ("frame_drop_prob", "latency_spike_prob", "blackouts", "exposure_gain_std", "motion_blur",
                 "calibration_error_pct")
        return [n for n in names if getattr(self, n)]

    def acts_on_sensors(self):
        """Whether any fault acts between the scene and the estimator: on the frames (drops, stalls),
        the images (blackouts, gain, blur) or the estimator's camera model (calibration)."""
        return bool(self.frame_drop_prob or self.latency_spike_prob or self.blackouts or self.exposure_gain_std
                    or self.motion_blur or self.calibration_error_pct)


MAX_WALKERS = 20  # one every few metres of the longest template
MAX_EXPOSURE_S = 0.1  # longer exposures are no video camera's
MAX_CALIBRATION_ERROR_PCT = 50.0  # beyond this the "camera model" describes another camera


def check(config: DisturbanceConfig):
    """ConfigError naming the field (`disturbances.`) for a bad value."""
    for name in ("frame_drop_prob", "latency_spike_prob"):
        value = getattr(config, name)
        require(finite(value) and 0.0 <= value <= 1.0,
                f"disturbances.{name} must be a probability in [0, 1], got {show(value)}")
    require(finite(config.latency_spike_s) and config.latency_spike_s > 0,
            f"disturbances.latency_spike_s must be a positive number [s], got {show(config.latency_spike_s)}")
    require(finite(config.exposure_gain_std) and config.exposure_gain_std >= 0,
            f"disturbances.exposure_gain_std must be >= 0, got {show(config.exposure_gain_std)}")
    require(isinstance(config.motion_blur, bool), f"disturbances.motion_blur must be true or false, "
            f"got {show(config.motion_blur)}")
    require(finite(config.exposure_s) and 0 < config.exposure_s <= MAX_EXPOSURE_S,
            f"disturbances.exposure_s must be in (0, {MAX_EXPOSURE_S:g}] s, got {show(config.exposure_s)}")
    require(finite(config.calibration_error_pct) and 0 <= config.calibration_error_pct < MAX_CALIBRATION_ERROR_PCT,
            f"disturbances.calibration_error_pct must be in [0, {MAX_CALIBRATION_ERROR_PCT:g}) %, "
            f"got {show(config.calibration_error_pct)}")
    for i, interval in enumerate(config.blackouts):
        require(isinstance(interval, list) and len(interval) == 2 and all(finite(t) for t in interval)
                and 0 <= interval[0] < interval[1],
                f"disturbances.blackouts[{i}] must be [t0, t1] with 0 <= t0 < t1 [s], got {show(interval)}")
    require(isinstance(config.walkers, int) and not isinstance(config.walkers, bool)
            and 0 <= config.walkers <= MAX_WALKERS,
            f"disturbances.walkers must be an integer in [0, {MAX_WALKERS}], got {show(config.walkers)}")
    for i, box in enumerate(config.textureless):
        require(isinstance(box, list) and len(box) == 4 and all(finite(v) for v in box)
                and box[0] < box[2] and box[1] < box[3],
                f"disturbances.textureless[{i}] must be [x0, y0, x1, y1] with x0 < x1, y0 < y1 [m], got {show(box)}")
    for i, patch in enumerate(config.slip_patches):
        require(isinstance(patch, list) and len(patch) == 5 and all(finite(v) for v in patch)
                and patch[0] < patch[2] and patch[1] < patch[3] and patch[4] >= 0,
                f"disturbances.slip_patches[{i}] must be [x0, y0, x1, y1, slip_std] with x0 < x1, y0 < y1 [m] "
                f"and slip_std >= 0, got {show(patch)}")


def blackout_seconds(config: DisturbanceConfig, end_s, start_s=0.0):
    """Total blackout time within [start_s, end_s] [s] (overlapping intervals count once)."""
    covered, total = start_s, 0.0
    for t0, t1 in sorted((max(t0, start_s), min(t1, end_s)) for t0, t1 in config.blackouts):
        t0 = max(t0, covered)
        if t1 > t0:
            total += t1 - t0
            covered = t1
    return total
