"""Pose-based trajectory tracking (the paper's eq. 14/15) as a discrete LeafSystem."""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ts_drake import se2
from ts_drake.ranges import closed


@dataclass
class PoseControllerConfig:
    # Gain on the heading error [1/s].
    k_theta: float = 1.0
    # Gain on the lateral error [rad/(m s)].
    k_y: float = 1.0
    # Gain on the longitudinal error [1/s]; 0 is the paper's law (v = v*).
    k_x: float = 0.0
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"k_theta": closed(0, 100, " 1/s"), "k_y": closed(0, 100, " rad/(m s)"), "k_x": closed(0, 100, " 1/s")}


def pose_tracking_law(pose, desired_pose, desired_twist, config: PoseControllerConfig):
    """(v, w) from eq. (14): [x~, y~, th~] = g^-1 g*, v = v* + k_x x~, w = w* + k_th th~ + k_y y~."""
    x_err, y_err, th_err = se2.relative(pose, desired_pose)
    v_d, w_d = desired_twist
    return np.array([v_d + config.k_x * x_err, w_d + config.k_theta * th_err + config.k_y * y_err])


class PoseTrackingController(LeafSystem):
    """Samples its pose input and the desired trajectory at `rate_hz` and holds the command (eq. 14).

    .. pydrake_system::

        name: PoseTrackingController
        input_ports:
        - pose
        - desired_pose
        - desired_twist
        output_ports:
        - command

    `pose` comes from the method's pose source (ground truth, odometry or
    SLAM); `command` is (v, w).
    """

    def __init__(self, config: PoseControllerConfig, *, rate_hz: float, offset_s=0.0, initial_command=(0.0, 0.0)):
        super().__init__()
        self._config = config
        self._rate_hz = rate_hz
        self.pose_input = self.DeclareVectorInputPort("pose", 3)
        self.desired_pose_input = self.DeclareVectorInputPort("desired_pose", 3)
        self.desired_twist_input = self.DeclareVectorInputPort("desired_twist", 2)
        self._command = self.DeclareDiscreteState(BasicVector(np.asarray(initial_command, float)))
        # `offset_s` lets it act when its pose source publishes (SLAM: one latency after each image).
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / rate_hz, offset_s, self._update)
        self.command_output = self.DeclareStateOutputPort("command", self._command)

    def metrics(self, log):
        # Pose-based control queries its pose source at the source's rate.
        return {"pose_queries_per_m": self._rate_hz * log.sim_time_s / log.trajectory.length}

    def _update(self, context, discrete_state):
        command = pose_tracking_law(self.pose_input.Eval(context), self.desired_pose_input.Eval(context),
                                    self.desired_twist_input.Eval(context), self._config)
        discrete_state.set_value(self._command, command)
