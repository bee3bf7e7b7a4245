"""The desired trajectory g*(t), v*(t), w*(t) in the world frame, from a scenario's `trajectory` section."""

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from ts_drake import se2
from ts_drake.checks import ConfigError, pose_list, require
from ts_drake.checks import positive as positive_number
from ts_drake.ranges import check_ranges, closed, positive
from ts_drake.trajectory.near_identity import NearIdentityConfig, simulate_near_identity
from ts_drake.trajectory.spline import HermitePath
from ts_drake.trajectory.templates import TEMPLATES
from ts_drake.yaml_schema import show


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


MIN_PATH_M = 0.5  # the shortest desired path a scenario may ask for
MAX_DURATION_S = 3600.0  # the longest desired trajectory a scenario may ask for
END_TOLERANCE_M = 0.2  # how far short of its last waypoint a desired trajectory may end ...
SHAPE_TOLERANCE_M = 0.2  # ... and how far from its path it may pass (the templates' lag: 0.05-0.08 m)


def check_trajectory(t: TrajectoryConfig):
    """ConfigError naming the field (`trajectory.`) for a bad value; returns the desired trajectory it makes,
    which must end at its last waypoint and follow its path."""
    names = (*TEMPLATES, "custom")
    require(t.name in names, f"unknown trajectory.name {show(t.name)} (accepted: {', '.join(names)})")
    if t.name == "custom":
        require(len(t.waypoints) >= 2, "trajectory.waypoints needs at least two [x, y, yaw_deg] rows for a "
                "custom trajectory")
        for i, row in enumerate(t.waypoints):
            pose_list(row, f"trajectory.waypoints[{i}]", allow_empty=False)
        for i in range(1, len(t.waypoints)):
            gap = math.dist(t.waypoints[i][:2], t.waypoints[i - 1][:2])
            require(gap > 1e-3, f"trajectory.waypoints[{i}] repeats the position of the waypoint before it")
    else:
        require(not t.waypoints, f"trajectory.waypoints is only used with trajectory.name 'custom' "
                f"(got name {show(t.name)})")
    pose_list(t.start_pose, "trajectory.start_pose", allow_empty=True)
    positive_number(t.speed, "trajectory.speed", " [m/s]")
    positive_number(t.sample_period, "trajectory.sample_period", " [s]")
    for f in dataclasses.fields(t.near_identity):
        positive_number(getattr(t.near_identity, f.name), f"trajectory.near_identity.{f.name}")
    # Before the tracker is simulated: its loop's length and stability follow from these.
    check_ranges(t, ConfigError, "trajectory.")
    n = t.near_identity
    steps = t.sample_period / n.time_step
    require(abs(steps - round(steps)) < 1e-6 * steps, f"trajectory.sample_period must be a whole multiple of "
            f"trajectory.near_identity.time_step ({n.time_step:g} s), got {show(t.sample_period)}")
    require(n.c_d * n.time_step < 1, f"trajectory.near_identity.c_d x time_step must be below 1 for the tracker's "
            f"discrete loop to be stable, got {n.c_d:g} x {n.time_step:g} s")
    require(t.speed <= t.near_identity.v_max, f"trajectory.speed must not exceed trajectory.near_identity.v_max "
            f"({t.near_identity.v_max:g} m/s): the tracker could not keep up with the path, got {show(t.speed)}")
    length = path_length(t)
    require(length >= MIN_PATH_M, f"trajectory: the desired path is {length:.3f} m long, under the {MIN_PATH_M} m "
            "that a run's error metrics can mean anything over")
    require(length / t.speed <= MAX_DURATION_S, f"trajectory.speed {t.speed:g} m/s makes the {length:.1f} m path "
            f"last {length / t.speed:.0f} s (at most {MAX_DURATION_S:.0f} s)")
    require(t.sample_period <= 0.1, f"trajectory.sample_period must be at most 0.1 s, got {show(t.sample_period)}")
    g = make_trajectory(t)
    short = float(np.linalg.norm(g.poses[-1, :2] - g.path[-1]))
    require(short <= END_TOLERANCE_M, f"trajectory: the desired trajectory ends {short:.2f} m short of its last "
            "waypoint (trajectory.speed or the near_identity saturations leave the tracker behind its carrot)")
    # A trajectory that cuts the path's turns is another path under the template's name.
    stray, x, y = _farthest_apart(g.path, g.poses[:, :2])
    require(stray <= SHAPE_TOLERANCE_M, f"trajectory: the desired trajectory passes {stray:.2f} m from its path "
            f"at ({x:.1f}, {y:.1f}) m (at most {SHAPE_TOLERANCE_M} m): the near_identity saturations keep the "
            f"tracker from following {show(t.name)}")
    return g


def _farthest_apart(a, b):
    """(distance, x, y): the point of either of two point sets (N x 2) farthest from the other set."""
    from scipy.spatial import cKDTree

    d_ab, _ = cKDTree(b).query(a)
    d_ba, _ = cKDTree(a).query(b)
    i, j = int(np.argmax(d_ab)), int(np.argmax(d_ba))
    return (d_ab[i], *a[i]) if d_ab[i] >= d_ba[j] else (d_ba[j], *b[j])
