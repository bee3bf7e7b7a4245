"""The Scenario: one dataclass tree that defines a simulated diagram.

Loaded with Drake's `yaml_load_typed` from a file in `diagrams/` and layered
with override text, as in Drake's hardware_sim. Every field has a comment;
`validate` turns bad values into one-line `ScenarioError`s naming the field.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from ts_drake import MODELS_DIR
from ts_drake.control.pose_controller import PoseControllerConfig
from ts_drake.features.frame_to_frame import FrameTrackerConfig
from ts_drake.methods import METHODS
from ts_drake.plant.unicycle import PlantConfig
from ts_drake.sensors.camera import RENDER_ENGINES, CameraConfig
from ts_drake.sensors.pose_sources import GroundTruthPoseConfig, OdometryConfig
from ts_drake.sensors.x_display import NO_DISPLAY, x_display_available
from ts_drake.servo.controller import ServoConfig
from ts_drake.servo.supervisor import ReplenishmentConfig
from ts_drake.slam.system import SlamSystemConfig
from ts_drake.trajectory.desired import TrajectoryConfig
from ts_drake.trajectory.templates import TEMPLATES


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message is one line naming the field."""


@dataclass
class FailureConfig:
    # A run stops as failed when the robot is farther than this from g*(t) [m] ...
    max_position_error_m: float = 2.0
    # ... or when its centre comes closer than this to a wall [m] (Kobuki radius: 0.175) ...
    min_wall_distance_m: float = 0.2
    # ... or, trajectory servoing, when too few features have been matched for this long [s].
    max_servo_loss_s: float = 1.0


@dataclass
class OutputConfig:
    # Write replay.html, the Meshcat replay (about 10 MB with the world's textures).
    replay: bool = True
    # Rate at which the replay records the robot's pose [Hz].
    replay_rate_hz: float = 10.0
    # Write tracking.png.
    plots: bool = True
    # Period of the logged poses used for the metrics and the TUM files [s].
    log_period: float = 0.01


@dataclass
class Scenario:
    # Tracking method, a record of ts_drake/methods.py: "po" (pose-based on ground truth), "ro" (on
    # wheel odometry), "slam" (on the stereo SLAM estimate), "ts" (trajectory servoing on the SLAM's
    # tracked map points, replenished from the SLAM pose), "ts_po" (the same, replenished from ground
    # truth) or "vs_plus" (the TS law on a map-less frame-to-frame tracker, never replenished).
    method: str = "po"
    # Seed of every random source in the diagram (plant slip, sensor noise, pixel noise).
    random_seed: int = 0
    # World model: a folder name under models/world/ or a path to an SDF file.
    world: str = "corridors"
    # The desired trajectory.
    trajectory: TrajectoryConfig = field(default_factory=TrajectoryConfig)
    # The kinematic robot and its process noise.
    plant: PlantConfig = field(default_factory=PlantConfig)
    # The stereo pair or RGB-D camera.
    camera: CameraConfig = field(default_factory=CameraConfig)
    # Ground-truth pose source of "po".
    ground_truth: GroundTruthPoseConfig = field(default_factory=GroundTruthPoseConfig)
    # Wheel-odometry pose source of "ro".
    odometry: OdometryConfig = field(default_factory=OdometryConfig)
    # The SLAM estimator of "slam" and "ts".
    slam: SlamSystemConfig = field(default_factory=SlamSystemConfig)
    # The frame-to-frame feature tracker of "vs_plus".
    frame_tracker: FrameTrackerConfig = field(default_factory=FrameTrackerConfig)
    # Pose-based tracking law (eq. 14) of "po", "ro" and "slam".
    pose_controller: PoseControllerConfig = field(default_factory=PoseControllerConfig)
    # Trajectory-servoing law (eq. 13) of "ts", "ts_po" and "vs_plus".
    servo: ServoConfig = field(default_factory=ServoConfig)
    # The feature-replenishment outer loop of "ts" and "ts_po" (eq. 16).
    replenishment: ReplenishmentConfig = field(default_factory=ReplenishmentConfig)
    # When a run is declared failed.
    failure: FailureConfig = field(default_factory=FailureConfig)
    # What the run writes.
    outputs: OutputConfig = field(default_factory=OutputConfig)


def _check_keys(data, schema, where):
    """Rejects keys that are not fields, naming the accepted ones."""
    if data is None:
        return
    if not isinstance(data, dict):
        raise ScenarioError(f"{where or 'scenario'}: expected a mapping of fields, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(schema)}
    for key, value in data.items():
        name = f"{where}.{key}" if where else str(key)
        if key not in fields:
            raise ScenarioError(f"unknown scenario field '{name}' (accepted: {', '.join(fields)})")
        factory = fields[key].default_factory
        if isinstance(factory, type) and dataclasses.is_dataclass(factory):
            _check_keys(value, factory, name)


def _parse_yaml(text, source):
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{source}: malformed YAML{at}") from None
    _check_keys(data, Scenario, "")
    return data


def _layer(scenario, text, source):
    """`scenario` with the YAML `text` layered over it (not yet validated)."""
    if _parse_yaml(text, source) is None:
        return scenario
    try:
        return yaml_load_typed(schema=Scenario, data=text, defaults=scenario)
    except (RuntimeError, TypeError, ValueError) as e:
        raise ScenarioError(f"{source}: {str(e).splitlines()[0]}") from None


def layer_text(scenario, scenario_text, source="--scenario-text"):
    """The scenario with YAML override text layered over it, validated."""
    scenario = _layer(scenario, scenario_text, source)
    validate(scenario)
    return scenario


def load_scenario(filename=None, scenario_text="", seed=None):
    """Scenario defaults, then the file, then the override text, then the seed."""
    scenario = Scenario()
    if filename is not None:
        path = Path(filename)
        if not path.is_file():
            raise ScenarioError(f"scenario file not found: {filename}")
        scenario = _layer(scenario, path.read_text(), str(path))
    if scenario_text:
        scenario = _layer(scenario, scenario_text, "--scenario-text")
    if seed is not None:
        scenario.random_seed = seed
    validate(scenario)
    return scenario


def world_sdf(scenario):
    """The SDF file of the scenario's world."""
    path = Path(scenario.world)
    if path.suffix == ".sdf":
        return path
    return MODELS_DIR / "world" / scenario.world / "world.sdf"


def needs_images(scenario):
    """Whether the method's controller consumes camera images (exact servo features need none)."""
    method = METHODS[scenario.method]
    if method.controller == "servo" and scenario.servo.features == "ground_truth":
        return False
    return method.needs_images


def uses_camera(scenario):
    return scenario.camera.enabled == "on" or (scenario.camera.enabled == "auto" and needs_images(scenario))


def _require(ok, message):
    if not ok:
        raise ScenarioError(message)


def _positive(value, name, unit=""):
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
             f"{name} must be a positive number{unit}, got {value!r}")


def _non_negative(value, name):
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0,
             f"{name} must be >= 0, got {value!r}")


def _check_pose_list(values, name, allow_empty):
    if allow_empty and len(values) == 0:
        return
    _require(len(values) == 3 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in values),
             f"{name} must be [x, y, yaw_deg] (three finite numbers), got {values!r}")


def validate(s: Scenario):
    _require(isinstance(s.random_seed, int) and s.random_seed >= 0,
             f"random_seed must be a non-negative integer, got {s.random_seed!r}")
    _require(s.method in METHODS, f"unknown method '{s.method}' (accepted: {', '.join(METHODS)})")
    _require(world_sdf(s).is_file(), f"world '{s.world}' not found (expected {world_sdf(s)})")

    t = s.trajectory
    names = (*TEMPLATES, "custom")
    _require(t.name in names, f"unknown trajectory.name '{t.name}' (accepted: {', '.join(names)})")
    if t.name == "custom":
        _require(len(t.waypoints) >= 2, "trajectory.waypoints needs at least two [x, y, yaw_deg] rows for a "
                 "custom trajectory")
        for i, row in enumerate(t.waypoints):
            _check_pose_list(row, f"trajectory.waypoints[{i}]", allow_empty=False)
        for i in range(1, len(t.waypoints)):
            gap = math.dist(t.waypoints[i][:2], t.waypoints[i - 1][:2])
            _require(gap > 1e-3, f"trajectory.waypoints[{i}] repeats the position of the waypoint before it")
    else:
        _require(not t.waypoints, f"trajectory.waypoints is only used with trajectory.name 'custom' "
                 f"(got name '{t.name}')")
    _check_pose_list(t.start_pose, "trajectory.start_pose", allow_empty=True)
    _positive(t.speed, "trajectory.speed", " [m/s]")
    _positive(t.sample_period, "trajectory.sample_period", " [s]")
    for f in dataclasses.fields(t.near_identity):
        _positive(getattr(t.near_identity, f.name), f"trajectory.near_identity.{f.name}")

    p = s.plant
    for name in ("time_step", "velocity_time_constant", "wheel_separation", "wheel_radius",
                 "slip_correlation_time"):
        _positive(getattr(p, name), f"plant.{name}")
    _non_negative(p.slip_std, "plant.slip_std")

    c = s.camera
    _require(c.mode in ("stereo", "rgbd"), f"camera.mode must be one of stereo, rgbd, got '{c.mode}'")
    _require(c.enabled in ("auto", "on", "off"), f"camera.enabled must be one of auto, on, off, got '{c.enabled}'")
    _require(c.renderer in RENDER_ENGINES,
             f"camera.renderer must be one of {', '.join(RENDER_ENGINES)}, got '{c.renderer}'")
    _require(c.renderer != "gl" or not uses_camera(s) or x_display_available(), NO_DISPLAY)
    _require(not (c.enabled == "off" and needs_images(s)),
             f"camera.enabled is 'off' but method '{s.method}' needs the camera images")
    _positive(c.rate_hz, "camera.rate_hz", " [Hz]")
    for name in ("width", "height"):
        value = getattr(c, name)
        _require(isinstance(value, int) and value > 0, f"camera.{name} must be a positive integer, got {value!r}")
    _require(0 < c.hfov_deg < 180, f"camera.hfov_deg must be in (0, 180), got {c.hfov_deg!r}")
    _require(len(c.principal_point) in (0, 2), "camera.principal_point must be [] or [cx, cy]")
    _positive(c.baseline, "camera.baseline", " [m]")
    _require(len(c.mount_xyz) == 3, "camera.mount_xyz must be [x, y, z]")
    _require(len(c.mount_rpy_deg) == 3, "camera.mount_rpy_deg must be [roll, pitch, yaw]")
    _positive(c.near, "camera.near", " [m]")
    _require(c.far > c.near, f"camera.far must exceed camera.near ({c.near}), got {c.far!r}")
    _non_negative(c.pixel_noise_std, "camera.pixel_noise_std")

    _positive(s.ground_truth.rate_hz, "ground_truth.rate_hz", " [Hz]")
    _non_negative(s.ground_truth.position_noise_m, "ground_truth.position_noise_m")
    _non_negative(s.ground_truth.yaw_noise_rad, "ground_truth.yaw_noise_rad")
    _positive(s.odometry.rate_hz, "odometry.rate_hz", " [Hz]")
    for name in ("encoder_noise", "wheel_radius_error", "wheel_separation_error"):
        _non_negative(getattr(s.odometry, name), f"odometry.{name}")
    _require(0 <= s.slam.latency < 1.0 / c.rate_hz,
             f"slam.latency must be in [0, {1.0 / c.rate_hz:.4f}) s (below the frame period), got {s.slam.latency!r}")
    v = s.servo
    if v.gain is not None:
        _positive(v.gain, "servo.gain", " [1/s]")
    _require(isinstance(v.min_features, int) and v.min_features >= 1,
             f"servo.min_features must be a positive integer, got {v.min_features!r}")
    _require(v.features in ("tracker", "ground_truth"),
             f"servo.features must be one of tracker, ground_truth, got '{v.features}'")
    _require(isinstance(v.ground_truth_points, int) and v.ground_truth_points > 0,
             f"servo.ground_truth_points must be a positive integer, got {v.ground_truth_points!r}")
    r = s.replenishment
    _require(isinstance(r.threshold, int) and r.threshold >= 0,
             f"replenishment.threshold must be a non-negative integer, got {r.threshold!r}")
    if r.horizon_s is not None:
        _positive(r.horizon_s, "replenishment.horizon_s", " [s]")
    f = s.frame_tracker
    _positive(f.search_radius_px, "frame_tracker.search_radius_px", " [px]")
    _positive(f.inlier_threshold_px, "frame_tracker.inlier_threshold_px", " [px]")
    _require(0 <= f.latency < 1.0 / c.rate_hz,
             f"frame_tracker.latency must be in [0, {1.0 / c.rate_hz:.4f}) s (below the frame period), "
             f"got {f.latency!r}")
    _positive(s.failure.max_servo_loss_s, "failure.max_servo_loss_s", " [s]")
    _positive(s.failure.max_position_error_m, "failure.max_position_error_m", " [m]")
    _non_negative(s.failure.min_wall_distance_m, "failure.min_wall_distance_m")
    _positive(s.outputs.replay_rate_hz, "outputs.replay_rate_hz", " [Hz]")
    _positive(s.outputs.log_period, "outputs.log_period", " [s]")
