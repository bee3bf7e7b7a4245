"""The desired trajectory g*(t), v*(t), w*(t) in the world frame, from a scenario's `trajectory` section."""

import dataclasses
import functools
from dataclasses import dataclass, field

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from ts_drake import se2
from ts_drake.ranges import closed, positive
from ts_drake.trajectory.near_identity import NearIdentityConfig, simulate_near_identity
from ts_drake.trajectory.spline import HermitePath
from ts_drake.trajectory.templates import TEMPLATES


@dataclass
class TrajectoryConfig:
    # Template name (SS, SWT, SST, STS, STT, LRU, LLU, LST, LZZ), or "custom" to use `waypoints`.
    name: str = "SS"
    # Custom path: [[x m, y m, yaw deg], ...] in the start frame; only with name "custom".
    waypoints: list[list[float]] = field(default_factory=list)
    # Pose of the start frame in the world [x m, y m, yaw deg]; empty: the template's default
    # (custom paths: the SS start, in the corridor).
    start_pose: list[float] = field(default_factory=list)
    # Speed of the carrot along the path [m/s] (paper: 0.3); at most near_identity.v_max, and the
    # path may last at most an hour.
    speed: float = 0.3
    # Sample period of the generated g*(t), v*(t), w*(t) [s]. The paper samples at 0.1 s;
    # 0.01 s keeps the interpolated pose and twist consistent (S*(t) from g*(t) and eq. 12
    # integrated with (v*, w*) then agree to well under 0.1 px).
    sample_period: float = 0.01
    # The near-identity tracker that makes the path a feasible trajectory.
    near_identity: NearIdentityConfig = field(default_factory=NearIdentityConfig)
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"speed": positive(5, " m/s"), "sample_period": closed(0.0005, 0.1, " s")}


class DesiredTrajectory:
    """Samples (t_k, g*_k, v*_k, w*_k) with smooth interpolation in between.

    Positions use cubic Hermite interpolation with the sampled velocities as
    derivatives, the heading is interpolated with w* as its derivative (theta is
    kept unwrapped), and v*, w* are linear between samples.
    """

    def __init__(self, times, poses, v, w, path=None):
        self.times = np.asarray(times, float)
        self.poses = np.asarray(poses, float)
        self.v = np.asarray(v, float)
        self.w = np.asarray(w, float)
        self.path = path  # the world-frame Hermite path points (N x 2), for pictures and tests
        th = self.poses[:, 2]
        rates = np.vstack([self.v * np.cos(th), self.v * np.sin(th), self.w])
        self._pose = PiecewisePolynomial.CubicHermite(self.times, self.poses.T, rates)
        self._twist = PiecewisePolynomial.FirstOrderHold(self.times, np.vstack([self.v, self.w]))

    @property
    def duration(self):
        return float(self.times[-1] - self.times[0])

    @property
    def length(self):
        """Distance travelled along g*, in metres."""
        return float(se2.travelled(self.poses)[-1])

    def pose(self, t):
        """g*(t) = (x, y, theta); theta unwrapped."""
        return self._pose.value(float(np.clip(t, self.times[0], self.times[-1])))[:, 0]

    def twist(self, t):
        """(v*(t), w*(t))."""
        return self._twist.value(float(np.clip(t, self.times[0], self.times[-1])))[:, 0]

    def poses_at(self, times):
        """g* at many times, shape (N, 3)."""
        t = np.clip(np.asarray(times, float), self.times[0], self.times[-1])
        return self._pose.vector_values(t).T

    def poses_every(self, spacing):
        """The samples of g* every `spacing` metres of path from the start (the first sample at or past each)."""
        arc = se2.travelled(self.poses)
        return self.poses[np.searchsorted(arc, np.arange(0.0, arc[-1], spacing))]


def make_desired_trajectory(waypoints_deg, start_pose_deg, speed, near_identity, sample_period):
    """Waypoints (start frame, yaw in degrees) -> Hermite path -> NID tracker -> world-frame g*(t)."""
    waypoints = np.array(waypoints_deg, float)
    waypoints[:, 2] = np.radians(waypoints[:, 2])
    # Re-express the path relative to its first waypoint so the tracker starts at the origin.
    first = waypoints[0].copy()
    local = np.array([se2.relative(first, wp) for wp in waypoints])
    path = HermitePath(local)
    times, poses, v, w = simulate_near_identity(path, speed, near_identity, sample_period)

    start = np.array([start_pose_deg[0], start_pose_deg[1], np.radians(start_pose_deg[2])])
    origin = se2.compose(start, first)
    c, s = np.cos(origin[2]), np.sin(origin[2])
    rotation = np.array([[c, -s], [s, c]])
    world = np.empty_like(poses)
    world[:, :2] = poses[:, :2] @ rotation.T + origin[:2]
    world[:, 2] = poses[:, 2] + origin[2]
    path_world = path.points @ rotation.T + origin[:2]
    return DesiredTrajectory(times, world, v, w, path_world)


def _waypoints_and_start(config: TrajectoryConfig):
    template = TEMPLATES.get(config.name, TEMPLATES["SS"])
    waypoints = config.waypoints if config.name == "custom" else template.waypoints
    return waypoints, config.start_pose or template.start_pose


def path_length(config: TrajectoryConfig):
    """Length of the section's Hermite path [m], without forward-simulating the tracker."""
    waypoints = np.array(_waypoints_and_start(config)[0], float)
    waypoints[:, 2] = np.radians(waypoints[:, 2])
    return HermitePath(waypoints).length


@functools.lru_cache(maxsize=32)
def _desired(waypoints, start, speed, near_identity, sample_period):
    return make_desired_trajectory(waypoints, start, speed, NearIdentityConfig(*near_identity), sample_period)


def make_trajectory(config: TrajectoryConfig):
    """The desired trajectory g*(t), v*(t), w*(t) in the world of a scenario's `trajectory` section
    (made once per process for each section: checking a scenario makes it too)."""
    waypoints, start = _waypoints_and_start(config)
    return _desired(tuple(map(tuple, waypoints)), tuple(start), config.speed,
                    dataclasses.astuple(config.near_identity), config.sample_period)
