"""Pose sources: ground truth, exact by default (PO; and TS+PO's replenishment pose, at its features' image),
and wheel odometry (RO)."""

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from ts_drake.checks import non_negative, rate
from ts_drake.feature_set import empty_features
from ts_drake.noise import SeededNoise
from ts_drake.plant.unicycle import body_twist
from ts_drake.ranges import closed
from ts_drake.se2 import integrate_unicycle


@dataclass
class GroundTruthPoseConfig:
    # Rate of the pose readings [Hz] (the paper's Gazebo p3d plugin: 100 Hz).
    rate_hz: float = 100.0
    # Standard deviation of the position noise per axis [m]. 0, the exact pose, is the paper's PO:
    # Gazebo's p3d plugin publishes the pose unperturbed (its gaussianNoise goes on the twist only).
    position_noise_m: float = 0.0
    # Standard deviation of the heading noise [rad] (0: exact, as p3d).
    yaw_noise_rad: float = 0.0
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"rate_hz": closed(1, 1000, " Hz"), "position_noise_m": closed(0, 10, " m"),
              "yaw_noise_rad": closed(0, 3.15, " rad")}


@dataclass
class OdometryConfig:
    # Rate at which the encoders are read and integrated [Hz] (Kobuki: 50 Hz).
    rate_hz: float = 50.0
    # Standard deviation of the encoder rate noise per wheel [rad/s].
    encoder_noise: float = 0.05
    # Per-run relative error of the wheel radii assumed by the odometry (unitless, std).
    wheel_radius_error: float = 0.001
    # Per-run relative error of the assumed wheel separation (unitless, std).
    wheel_separation_error: float = 0.005
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"rate_hz": closed(1, 1000, " Hz"), "encoder_noise": closed(0, 1),
              "wheel_radius_error": closed(0, 0.5), "wheel_separation_error": closed(0, 0.5)}


def check_ground_truth(g: GroundTruthPoseConfig):
    """ConfigError naming the field (`ground_truth.`) for a bad value."""
    rate(g.rate_hz, "ground_truth.rate_hz")
    non_negative(g.position_noise_m, "ground_truth.position_noise_m")
    non_negative(g.yaw_noise_rad, "ground_truth.yaw_noise_rad")


def check_odometry(o: OdometryConfig):
    """ConfigError naming the field (`odometry.`) for a bad value."""
    rate(o.rate_hz, "odometry.rate_hz")
    for name in ("encoder_noise", "wheel_radius_error", "wheel_separation_error"):
        non_negative(getattr(o, name), f"odometry.{name}")


class GroundTruthPoseSensor(LeafSystem):
    """Samples the true pose at `rate_hz`, with additive Gaussian noise if configured; holds it between samples.

    .. pydrake_system::

        name: GroundTruthPoseSensor
        input_ports:
        - true_pose
        output_ports:
        - pose
    """

    def __init__(self, config: GroundTruthPoseConfig, seed: int):
        super().__init__()
        self._config = config
        self._noise = SeededNoise(seed, "pose_sensor", 3)
        self._sigma = np.array([config.position_noise_m, config.position_noise_m, config.yaw_noise_rad])
        self.true_pose_input = self.DeclareVectorInputPort("true_pose", 3)
        self._pose = self.DeclareDiscreteState(3)
        # Unrestricted updates: at an instant Drake applies them before it computes the discrete ones, so a
        # controller sampling at the same instant reads the pose of that instant, not the last sample's.
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / config.rate_hz, 0.0, self._update)
        self.pose_output = self.DeclareStateOutputPort("pose", self._pose)

    def _update(self, context, state):
        k = int(round(context.get_time() * self._config.rate_hz))
        pose = self.true_pose_input.Eval(context) + self._sigma * self._noise.at(k)
        state.get_mutable_discrete_state(self._pose).set_value(pose)


class GroundTruthPoseAtImages(LeafSystem):
    """The true pose (noisy as GroundTruthPoseSensor's) at the image of the `features` input: TS+PO's
    replenishment pose.

    .. pydrake_system::

        name: GroundTruthPoseAtImages
        input_ports:
        - true_pose
        - features
        output_ports:
        - pose

    It samples the pose at every camera tick (`config.rate_hz`, the camera's rate) and keeps the last
    `history` samples; `pose` is the sample of the features' image. A feature set published late (a latency
    spike) or held over a dropped frame is thus posed where its image was taken, not at the latest tick.
    NaN when that image is older than the history or there is none.
    """

    def __init__(self, config: GroundTruthPoseConfig, seed: int, history=64):
        super().__init__()
        self._config = config
        self._noise = SeededNoise(seed, "pose_sensor", 3)  # the same draws as GroundTruthPoseSensor's
        self._sigma = np.array([config.position_noise_m, config.position_noise_m, config.yaw_noise_rad])
        self.true_pose_input = self.DeclareVectorInputPort("true_pose", 3)
        self.features_input = self.DeclareAbstractInputPort("features", AbstractValue.Make(empty_features()))
        # Rows (image index, x, y, theta), oldest first; index -1: empty.
        empty = np.full((history, 4), np.nan)
        empty[:, 0] = -1
        self._samples = self.DeclareDiscreteState(BasicVector(empty.reshape(-1)))
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / config.rate_hz, 0.0, self._update)
        self.pose_output = self.DeclareVectorOutputPort("pose", 3, self._calc,
                                                        {self.xd_ticket(), self.features_input.ticket()})

    def _update(self, context, discrete_state):
        k = int(round(context.get_time() * self._config.rate_hz))
        rows = context.get_discrete_state(self._samples).get_value().reshape(-1, 4)
        if rows[-1, 0] == k:  # the initialization and the first periodic update share t = 0
            rows = rows[:-1]
        else:
            rows = rows[1:]
        pose = self.true_pose_input.Eval(context) + self._sigma * self._noise.at(k)
        discrete_state.set_value(self._samples, np.vstack([rows, [k, *pose]]).reshape(-1))

    def _calc(self, context, output):
        rows = context.get_discrete_state(self._samples).get_value().reshape(-1, 4)
        found = rows[rows[:, 0] == self.features_input.Eval(context).frame]
        output.SetFromVector(found[-1, 1:] if len(found) else np.full(3, np.nan))


class WheelOdometry(LeafSystem):
    """Dead reckoning from noisy encoder rates with miscalibrated wheel geometry.

    It integrates (v, w) from the `wheel_rates` input with the geometry it
    believes in; wheel slip and the calibration errors make it drift, as a real
    robot's odometry does. It starts at the true initial pose.

    .. pydrake_system::

        name: WheelOdometry
        input_ports:
        - wheel_rates
        - true_pose
        output_ports:
        - pose

    `true_pose` is read once, at initialisation.
    """

    def __init__(self, config: OdometryConfig, wheel_separation, wheel_radius, seed: int):
        super().__init__()
        self._config = config
        self._noise = SeededNoise(seed, "odometry/encoders", 2)
        calibration = SeededNoise(seed, "odometry/calibration", 3).constant()
        self._radii = wheel_radius * (1.0 + config.wheel_radius_error * calibration[:2])
        self._separation = wheel_separation * (1.0 + config.wheel_separation_error * calibration[2])
        self.wheel_rates_input = self.DeclareVectorInputPort("wheel_rates", 2)
        self.true_pose_input = self.DeclareVectorInputPort("true_pose", 3)
        self._pose = self.DeclareDiscreteState(3)
        self.DeclareInitializationDiscreteUpdateEvent(
            lambda context, xd: xd.set_value(self._pose, self.true_pose_input.Eval(context)))
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / config.rate_hz, 0.0, self._update)
        self.pose_output = self.DeclareStateOutputPort("pose", self._pose)

    def _update(self, context, discrete_state):
        k = int(round(context.get_time() * self._config.rate_hz))
        rates = self.wheel_rates_input.Eval(context) + self._config.encoder_noise * self._noise.at(k)
        speeds = self._radii * rates
        v, w = body_twist(speeds[0], speeds[1], self._separation)
        pose = context.get_discrete_state(self._pose).value()
        discrete_state.set_value(self._pose, integrate_unicycle(pose, v, w, 1.0 / self._config.rate_hz))
