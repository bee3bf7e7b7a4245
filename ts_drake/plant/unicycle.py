"""Kinematic differential-drive plant with a first-order wheel response and wheel slip."""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ts_drake.checks import non_negative, positive, require
from ts_drake.noise import SeededNoise
from ts_drake.ranges import closed
from ts_drake.se2 import integrate_unicycle
from ts_drake.yaml_schema import show


@dataclass
class PlantConfig:
    # Period of the discrete plant update [s]; commands are held in between.
    time_step: float = 0.005
    # Time constant of the first-order wheel-speed response to a command [s].
    velocity_time_constant: float = 0.1
    # Distance between the wheel contact points [m] (Kobuki: 0.23).
    wheel_separation: float = 0.23
    # Wheel radius [m] (Kobuki: 0.035).
    wheel_radius: float = 0.035
    # Wheel slip: a wheel's ground speed is its rim speed times (1 + s), with s a
    # Gauss-Markov process per wheel of this standard deviation (unitless) ...
    slip_std: float = 0.015
    # ... and this correlation time [s]. Calibrated against the paper's PO level (README).
    slip_correlation_time: float = 0.3
    # The range of each number (ts_drake/ranges.py).
    RANGES = {
        "time_step": closed(0.0001, 0.05, " s"), "velocity_time_constant": closed(0.001, 10, " s"),
        "wheel_separation": closed(0.05, 2, " m"), "wheel_radius": closed(0.005, 0.5, " m"),
        "slip_std": closed(0, 0.5), "slip_correlation_time": closed(0.001, 100, " s"),
    }


def check_plant(p: PlantConfig):
    """ConfigError naming the field (`plant.`) for a bad value."""
    for name in ("time_step", "velocity_time_constant", "wheel_separation", "wheel_radius", "slip_correlation_time"):
        positive(getattr(p, name), f"plant.{name}")
    require(1e-4 <= p.time_step <= 0.05, f"plant.time_step must be in [0.0001, 0.05] s, got {show(p.time_step)}")
    non_negative(p.slip_std, "plant.slip_std")


def wheel_rates(v, w, wheel_separation, wheel_radius):
    """Wheel angular rates (left, right) [rad/s] for a body twist (v, w)."""
    half = 0.5 * wheel_separation
    return np.array([(v - w * half) / wheel_radius, (v + w * half) / wheel_radius])


def body_twist(left_speed, right_speed, wheel_separation):
    """Body twist (v, w) from the wheels' ground speeds [m/s]."""
    return np.array([0.5 * (left_speed + right_speed), (right_speed - left_speed) / wheel_separation])


def slip_std_at(position, slip_std, patches):
    """The slip standard deviation at a floor position: that of the last patch (x0, y0, x1, y1, std) holding
    it, else `slip_std`. Inside a patch the slip process tends to the patch's level within its correlation
    time."""
    x, y = position
    inside = (patches[:, 0] <= x) & (x < patches[:, 2]) & (patches[:, 1] <= y) & (y < patches[:, 3])
    return float(patches[np.flatnonzero(inside)[-1], 4]) if inside.any() else slip_std


class UnicyclePlant(LeafSystem):
    """Discrete Hilare kinematics: x' = v cos th, y' = v sin th, th' = w.

    .. pydrake_system::

        name: UnicyclePlant
        input_ports:
        - command
        output_ports:
        - pose
        - twist
        - wheel_rates

    State: (x, y, theta, wheel rate left, wheel rate right, slip left, slip right). Within the
    `slip_patches` (a slippery floor) the slip has the patch's standard deviation.
    `command` is the commanded (v, w); `pose` is (x, y, theta) with theta
    unwrapped, `twist` the true body (v, w) over the ground, and `wheel_rates`
    what ideal encoders read: the rim rates, blind to slip.
    """

    def __init__(self, config: PlantConfig, seed: int, initial_pose, initial_twist=(0.0, 0.0), slip_patches=()):
        super().__init__()
        self._config = config
        # Slippery floor: rows (x0, y0, x1, y1, slip_std); the last patch containing the robot wins.
        self._slip_patches = np.asarray(slip_patches, float).reshape(-1, 5)
        self._slip_noise = SeededNoise(seed, "plant/slip", 2)
        self.command_input = self.DeclareVectorInputPort("command", 2)
        initial = np.zeros(7)
        initial[:3] = initial_pose
        initial[3:5] = wheel_rates(*initial_twist, config.wheel_separation, config.wheel_radius)
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(config.time_step, 0.0, self._update)
        self.pose_output = self.DeclareVectorOutputPort(
            "pose", 3, lambda context, out: out.SetFromVector(context.get_discrete_state(self._state).value()[:3]),
            prerequisites_of_calc={self.xd_ticket()})
        self.twist_output = self.DeclareVectorOutputPort(
            "twist", 2, self._calc_twist, prerequisites_of_calc={self.xd_ticket()})
        self.wheel_rates_output = self.DeclareVectorOutputPort(
            "wheel_rates", 2,
            lambda context, out: out.SetFromVector(context.get_discrete_state(self._state).value()[3:5]),
            prerequisites_of_calc={self.xd_ticket()})

    def _ground_twist(self, state):
        c = self._config
        speeds = c.wheel_radius * state[3:5] * (1.0 + state[5:7])
        return body_twist(speeds[0], speeds[1], c.wheel_separation)

    def _calc_twist(self, context, out):
        out.SetFromVector(self._ground_twist(context.get_discrete_state(self._state).value()))

    def _update(self, context, discrete_state):
        c = self._config
        dt = c.time_step
        state = context.get_discrete_state(self._state).value().copy()
        v_cmd, w_cmd = self.command_input.Eval(context)
        k = int(round(context.get_time() / dt))
        # Slip evolves as an exact discretisation of an Ornstein-Uhlenbeck process.
        decay = math.exp(-dt / c.slip_correlation_time)
        std = slip_std_at(state[:2], c.slip_std, self._slip_patches)
        state[5:7] = decay * state[5:7] + std * math.sqrt(1 - decay * decay) * self._slip_noise.at(k)
        v0, w0 = self._ground_twist(state)
        # First-order wheel response towards the commanded rates.
        target = wheel_rates(v_cmd, w_cmd, c.wheel_separation, c.wheel_radius)
        state[3:5] = target + (state[3:5] - target) * math.exp(-dt / c.velocity_time_constant)
        v1, w1 = self._ground_twist(state)
        state[:3] = integrate_unicycle(state[:3], 0.5 * (v0 + v1), 0.5 * (w0 + w1), dt)
        discrete_state.set_value(self._state, state)
