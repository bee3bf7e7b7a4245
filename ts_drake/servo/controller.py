"""TrajectoryServoController: the TS law (eq. 13) as a discrete LeafSystem."""

import math
import time
import typing
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from ts_drake import checks
from ts_drake.commands import CommandHistory
from ts_drake.feature_set import empty_features
from ts_drake.ranges import closed, positive
from ts_drake.servo.generator import NO_DESIRED_FEATURES
from ts_drake.servo.law import ServoLaw, trajectory_servoing_law
from ts_drake.servo.metrics import servo_metrics
from ts_drake.servo.weights import WEIGHTINGS
from ts_drake.trajectory.templates import TEMPLATES
from ts_drake.yaml_schema import show


@dataclass
class ServoConfig:
    # Gain lambda of eq. (13) [1/s]; null: the authors' 7 on short templates and 5 on long ones
    # (custom paths count as long from 10 m).
    gain: typing.Optional[float] = None
    # true: eq. (13) with its feedforward terms; false: the authors' variant w = -pinv(L2)(lambda e + v L1).
    feedforward: bool = True
    # With fewer features in both S and S* the controller applies the feedforward (v*, w*).
    min_features: int = 2
    # Where S(t) comes from: "tracker" (the method's own: the SLAM map for ts, the frame-to-frame
    # tracker for vs_plus) or "ground_truth" (exact projections of random points on the walls, no rendering).
    features: str = "tracker"
    # Number of random wall points of "ground_truth" features.
    ground_truth_points: int = 3000
    # TS+'s options (docs/ts_plus.md), all off for the paper's law.
    # Regulate v from the image too (least squares for (v, w), v* as feedforward); needs feedforward.
    linear_velocity: bool = False
    # The bound of a regulated v [m/s]: 0 <= v <= this (Kobuki: 0.7).
    max_linear_velocity: float = 0.7
    # Row weights of the least squares: "none"; "depth" (the inverse std of each desired feature,
    # from the pool point's stereo depth uncertainty); "huber" or "tukey" (M-estimators, IRLS).
    weighting: str = "none"
    # Penalty on the change of w, as the time constant tau [s] of the first-order low-pass it equals
    # for fixed v (mu = tau / dt times the data term's curvature in w); 0: none.
    smoothing_s: float = 0.0
    # Predict S forward to the control instant by the motion the applied commands made since its image.
    latency_compensation: bool = False
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"gain": positive(1000, " 1/s"), "min_features": closed(1, 20000),
              "ground_truth_points": closed(1, 100000), "max_linear_velocity": closed(0.01, 5, " m/s"),
              "smoothing_s": closed(0, 1, " s")}  # a slower filter freezes the command


FEATURES = ("tracker", "ground_truth")  # servo.features


def check_servo(v: ServoConfig):
    """ConfigError naming the field (`servo.`) for a bad value."""
    if v.gain is not None:
        checks.positive(v.gain, "servo.gain", " [1/s]")
    checks.require(isinstance(v.min_features, int) and v.min_features >= 1,
            f"servo.min_features must be a positive integer, got {show(v.min_features)}")
    checks.require(v.features in FEATURES,
                   f"servo.features must be one of {', '.join(FEATURES)}, got {show(v.features)}")
    checks.require(v.weighting in WEIGHTINGS,
            f"servo.weighting must be one of {', '.join(WEIGHTINGS)}, got {show(v.weighting)}")
    checks.positive(v.max_linear_velocity, "servo.max_linear_velocity", " [m/s]")
    checks.require(v.feedforward or not v.linear_velocity, "servo.linear_velocity needs servo.feedforward: true "
                   "(v* is the feedforward of the regulated v; without it v would fall to 0)")
    checks.require(isinstance(v.smoothing_s, (int, float)) and math.isfinite(v.smoothing_s) and v.smoothing_s >= 0,
            f"servo.smoothing_s must be a time constant >= 0 [s], got {show(v.smoothing_s)}")
    checks.require(isinstance(v.ground_truth_points, int) and v.ground_truth_points > 0,
            f"servo.ground_truth_points must be a positive integer, got {show(v.ground_truth_points)}")


def servo_gain(config: ServoConfig, trajectory_name, length_m):
    """The gain to use: the configured one, or the authors' default for the path."""
    if config.gain is not None:
        return config.gain
    template = TEMPLATES.get(trajectory_name)
    short = template.suite == "short" if template is not None else length_m < 10.0
    return 7.0 if short else 5.0


COMMAND_HISTORY = 16  # commands kept for latency compensation: 0.5 s at 30 Hz, beyond any stall


@dataclass(frozen=True)
class ServoStep:
    """One control step, for metrics and pictures."""

    time: float
    pool: int  # index of the pool S* came from (-1: none yet)
    matched: int
    fallback: bool
    seconds: float  # wall time of the law
    downweighted: int  # matched features an M-estimator weighted below 0.5
    ids: np.ndarray  # matched feature ids (int32)
    uv: np.ndarray  # their tracked pixels (N x 2, float32)
    uv_desired: np.ndarray  # their desired pixels (N x 2, float32)


class TrajectoryServoController(LeafSystem):
    """The TS law (eq. 13) at `rate_hz`, offset to when the feature source publishes.

    .. pydrake_system::

        name: TrajectoryServoController
        input_ports:
        - features
        - desired_features
        - desired_twist
        output_ports:
        - command
        - servo_status

    `features` is S (FeatureSet), `desired_features` S* (DesiredFeatures) and
    `desired_twist` (v*, w*); `command` is the held (v, w) and `servo_status`
    (matched features, time of the last step that servoed). `steps` records
    every step (diagnostics, not state).
    """

    def __init__(self, law: ServoLaw, *, rate_hz, offset_s=0.0, initial_command=(0.0, 0.0),
                 latency_compensation=False):
        super().__init__()
        self.law = law
        self._latency_compensation = latency_compensation
        self._period, self._offset = 1.0 / rate_hz, offset_s
        self.steps = []
        self.features_input = self.DeclareAbstractInputPort("features", AbstractValue.Make(empty_features()))
        self.desired_features_input = self.DeclareAbstractInputPort(
            "desired_features", AbstractValue.Make(NO_DESIRED_FEATURES))
        self.desired_twist_input = self.DeclareVectorInputPort("desired_twist", 2)
        self._command = self.DeclareDiscreteState(BasicVector(np.asarray(initial_command, float)))
        self._status = self.DeclareDiscreteState(BasicVector([0.0, 0.0]))
        if latency_compensation:
            # The last COMMAND_HISTORY commands (a CommandHistory as a state vector): what was applied since an image.
            history = CommandHistory(COMMAND_HISTORY, [(0.0, *initial_command)])
            self._history = self.DeclareDiscreteState(BasicVector(history.as_array().reshape(-1)))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._reset)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / rate_hz, offset_s, self._update)
        self.command_output = self.DeclareStateOutputPort("command", self._command)
        self.status_output = self.DeclareStateOutputPort("servo_status", self._status)

    def last_servo_time(self, context):
        """The time of the last step that servoed (not a fallback), as `servo_status` gives it: the failure
        monitor reads the port through this."""
        return self.status_output.Eval(context)[1]

    def metrics(self, log):
        out = {"servo_gain": self.law.gain, **servo_metrics(self.steps, self.law.min_features, log.times, log.actual)}
        if self.law.weighting in ("huber", "tukey"):
            # Per step that solved the law: a fallback step weighs nothing.
            solved = [s.downweighted for s in self.steps if not s.fallback]
            out["features_downweighted"] = float(np.mean(solved)) if solved else 0.0
        return out

    def _reset(self, context, state):
        self.steps.clear()

    def _update(self, context, discrete_state):
        tracked = self.features_input.Eval(context)
        desired = self.desired_features_input.Eval(context)
        if tracked.time + self._offset < context.get_time() - 0.5 * self._period:
            # No image of this step reached the source (dropped, or skipped while it was stalled):
            # the old S against today's S* is no error, so the step applies the feedforward.
            tracked = empty_features()
        t = context.get_time()
        previous_w = context.get_discrete_state(self._command).get_value()[1]
        history = None
        if self._latency_compensation:
            history = CommandHistory.from_array(context.get_discrete_state(self._history).get_value().reshape(-1, 3))
        start = time.perf_counter()
        motion = history.motion(tracked.time, t) if history is not None and tracked.frame >= 0 else None
        command = trajectory_servoing_law(tracked, desired, self.desired_twist_input.Eval(context), self.law,
                                          previous_w, motion)
        seconds = time.perf_counter() - start
        rows, rows_desired = command.match.tracked, command.match.desired
        # Compact copies (int32 ids, float32 pixels): a step a frame adds up along a long run.
        self.steps.append(ServoStep(t, desired.pool, command.matched, command.fallback, seconds, command.downweighted,
                                    tracked.ids[rows].astype(np.int32), tracked.uv[rows].astype(np.float32),
                                    desired.uv[rows_desired].astype(np.float32)))
        discrete_state.set_value(self._command, [command.v, command.w])
        if history is not None:
            history.record(t, command.v, command.w, only_changes=False)
            discrete_state.set_value(self._history, history.as_array().reshape(-1))
        last = context.get_discrete_state(self._status).get_value()[1]
        discrete_state.set_value(self._status, [command.matched, last if command.fallback else t])
