"""The Scenario: one dataclass tree that defines a simulated diagram.

Loaded with Drake's `yaml_load_typed` from a file in `diagrams/` and layered
with override text, as in Drake's hardware_sim. Every field has a comment;
`validate` turns bad values into one-line `ScenarioError`s naming the field.
"""

import dataclasses
import math
import re
import typing
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from ts_drake import MODELS_DIR, yaml_schema
from ts_drake.control.pose_controller import PoseControllerConfig
from ts_drake.disturbances import DisturbanceConfig
from ts_drake.disturbances import check as check_disturbances
from ts_drake.features.frame_to_frame import FrameTrackerConfig
from ts_drake.methods import METHODS, method_of
from ts_drake.plant.unicycle import PlantConfig
from ts_drake.ranges import check_ranges, closed
from ts_drake.sensors.camera import RENDER_ENGINES, CameraConfig
from ts_drake.sensors.pose_sources import GroundTruthPoseConfig, OdometryConfig
from ts_drake.sensors.x_display import x_display_problem
from ts_drake.servo.controller import ServoConfig, servo_gain
from ts_drake.servo.supervisor import ReplenishmentConfig
from ts_drake.servo.weights import WEIGHTINGS
from ts_drake.slam.motion_model import MOTION_PRIORS
from ts_drake.slam.system import SlamSystemConfig
from ts_drake.trajectory.desired import TrajectoryConfig, make_trajectory, path_length
from ts_drake.trajectory.templates import TEMPLATES
from ts_drake.world.floor_plan import WorldError, floor_plan
from ts_drake.yaml_schema import show


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message is one line naming the field."""


@dataclass
class FailureConfig:
    # A run stops as failed when the robot is farther than this from g*(t) [m] ...
    max_position_error_m: float = 2.0
    # ... or when its centre comes closer than this to a wall of the world [m] (Kobuki radius: 0.175) ...
    min_wall_distance_m: float = 0.2
    # ... or, trajectory servoing, when too few features have been matched for this long [s] ...
    max_servo_loss_s: float = 1.0
    # ... or, with a SLAM, when it has had no tracked pose for this long [s]: not initialised since the
    # start, or lost since its last tracked image.
    max_slam_lost_s: float = 2.0
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"max_position_error_m": closed(0.001, 100, " m"), "min_wall_distance_m": closed(0, 5, " m"),
              "max_servo_loss_s": closed(0.1, 3600, " s"), "max_slam_lost_s": closed(0.1, 3600, " s")}


@dataclass
class OutputConfig:
    # Write replay.html, the Meshcat replay (about 13 MB with the world's textures).
    replay: bool = True
    # Rate at which the replay records the robot's pose [Hz].
    replay_rate_hz: float = 10.0
    # Write tracking.png.
    plots: bool = True
    # Period of the logged poses used for the metrics and the TUM files [s].
    log_period: float = 0.01
    # Write run.mcap: the run as an MCAP log for Foxglove (camera images with S and S*, poses, map,
    # commands, status), stamped in simulation time (docs/logging.md). Bench trials write none unless asked.
    mcap: bool = True
    # Rate of the logged camera images [Hz]; null: every frame (camera.rate_hz). Must divide camera.rate_hz.
    mcap_image_rate_hz: typing.Optional[float] = None
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"replay_rate_hz": closed(0.1, 1000, " Hz"), "log_period": closed(0.001, 0.1, " s"),
              "mcap_image_rate_hz": closed(0.1, 1000, " Hz")}


@dataclass
class Scenario:
    # Tracking method, a record of ts_drake/methods.py: "po" (pose-based on ground truth), "ro" (on
    # wheel odometry), "slam" (on the stereo SLAM estimate), "ts" (trajectory servoing on the SLAM's
    # tracked map points, replenished from the SLAM pose), "ts_po" (the same, replenished from ground
    # truth) or "vs_plus" (the TS law on a map-less frame-to-frame tracker, never replenished).
    method: str = "po"
    # Seed of every random source in the diagram (plant slip, sensor noise, pixel noise, RANSAC),
    # 0 .. 2**31 - 1 (OpenCV takes it as a C int).
    random_seed: int = 0
    # World model: a folder name under models/world/ or a path to an SDF file; its boxes and OBJ
    # meshes are the walls of the failure monitor and bound where the desired path may go.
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
    # Sensor faults between the cameras and the estimator or tracker, all off by default.
    disturbances: DisturbanceConfig = field(default_factory=DisturbanceConfig)
    # When a run is declared failed.
    failure: FailureConfig = field(default_factory=FailureConfig)
    # What the run writes.
    outputs: OutputConfig = field(default_factory=OutputConfig)
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"random_seed": closed(0, 2**31 - 1)}


def _layer(scenario, text, source, provenance):
    """`scenario` with the YAML layer `text` over it (not yet validated); records in `provenance` which
    fields the layer sets."""
    try:
        document = yaml_schema.parse(text)
        fields = yaml_schema.check(document, Scenario)
    except yaml_schema.SchemaError as e:
        raise ScenarioError(f"{source}: {e}") from None
    if document is None:
        return scenario
    for name in fields:
        provenance[name] = source
    try:
        return yaml_load_typed(schema=Scenario, data=text, defaults=scenario)
    except (RuntimeError, TypeError, ValueError) as e:
        raise ScenarioError(f"{source}: {str(e).strip().splitlines()[0][:200]}") from None


NAME_MAX, PATH_MAX = 255, 4096  # Linux's limits on a file name and a path [bytes]


def path_fits(text):
    """Whether a path's names and length are within what the system allows (longer ones raise ENAMETOOLONG)."""
    return len(text.encode()) < PATH_MAX and all(len(part.encode()) <= NAME_MAX for part in Path(text).parts)


def _read_file(filename):
    """The text of a scenario file, which must exist, be UTF-8 and set at least one field."""
    path = Path(filename)
    name = yaml_schema.show(str(filename))
    if not path_fits(str(filename)):
        raise ScenarioError(f"scenario file {name}: the path, or one of its names, is longer than the system allows "
                            f"(names of {NAME_MAX} bytes, paths of {PATH_MAX})")
    if path.is_dir():
        raise ScenarioError(f"scenario file {name} is a folder, not a YAML file")
    if path.is_symlink() and not path.exists():
        raise ScenarioError(f"scenario file {name} is a symbolic link that points nowhere or loops")
    if path.exists() and not path.is_file():
        raise ScenarioError(f"scenario file {name} is not a regular file (a FIFO, a device or a socket)")
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {name}")
    if path.stat().st_size > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"scenario file {name} is {path.stat().st_size} bytes, more than any scenario needs "
                            f"({MAX_SCENARIO_BYTES})")
    try:
        text = yaml_schema.decode(path.read_bytes())
        empty = yaml_schema.parse(text) is None
    except yaml_schema.SchemaError as e:
        raise ScenarioError(f"{path}: {e}") from None
    except OSError as e:
        raise ScenarioError(f"scenario file {name} cannot be read ({e.strerror})") from None
    if empty:
        raise ScenarioError(f"{path}: the scenario file sets no field (an empty file is refused rather than "
                            "read as the defaults)")
    return text


def _validated(scenario, provenance):
    """validate(), with the layer that set the faulty field named in the message."""
    try:
        validate(scenario)
    except ScenarioError as e:
        message = str(e)
        owners = [name for name in provenance if re.search(rf"(?<![\w.]){re.escape(name)}(?![\w.])", message)]
        if owners:
            name = max(owners, key=len)
            raise ScenarioError(f"{message} (set in {provenance[name]})") from None
        raise
    return scenario


def layer_text(scenario, scenario_text, source="--scenario-text"):
    """The scenario with YAML override text layered over it, validated."""
    provenance = {}
    return _validated(_layer(scenario, scenario_text, source, provenance), provenance)


def _layered(scenario, layers, provenance):
    for text, source in layers:
        scenario = _layer(scenario, text, source, provenance)
    return scenario


def load_scenario(filename=None, scenario_text="", seed=None):
    """Scenario defaults, then the method's own (Method.scenario), then the file, then the override text,
    then the seed."""
    layers = []
    if filename is not None:
        layers.append((_read_file(filename), str(filename)))
    if scenario_text:
        layers.append((scenario_text, "--scenario-text"))
    provenance = {}
    scenario = _layered(Scenario(), layers, provenance)
    implied = METHODS[scenario.method].scenario if scenario.method in METHODS else ""
    if implied:  # the layers again, over the defaults of the method they chose
        provenance = {}
        base = _layer(Scenario(), implied, f"method {scenario.method}'s own scenario (ts_drake/methods.py)",
                      provenance)
        scenario = _layered(base, layers, provenance)
    if seed is not None:
        scenario.random_seed = seed
        provenance["random_seed"] = "--seed"
    return _validated(scenario, provenance)


def world_sdf(scenario):
    """The SDF file of the scenario's world (its geometry; see rendered_world_sdf for what the cameras see)."""
    path = Path(scenario.world)
    if path.suffix == ".sdf":
        return path
    return MODELS_DIR / "world" / scenario.world / "world.sdf"


def rendered_world_sdf(scenario):
    """The world the cameras and the replay draw: the scenario's, with its textureless boxes plain."""
    if not scenario.disturbances.textureless:
        return world_sdf(scenario)
    from ts_drake.world.build import plain_world  # writes a cached variant on first use

    return plain_world(scenario.disturbances.textureless, world_sdf(scenario).parent)


def is_corridors(scenario):
    """Whether the scenario's world is the generated `corridors` building (whose floor plan is
    ts_drake/world/layout.py)."""
    return world_sdf(scenario).resolve() == (MODELS_DIR / "world" / "corridors" / "world.sdf").resolve()


def needs_images(scenario):
    """Whether the method's controller consumes camera images (exact servo features need none)."""
    return method_of(scenario).needs_images


def uses_camera(scenario):
    return scenario.camera.enabled == "on" or (scenario.camera.enabled == "auto" and needs_images(scenario))


MAX_SEED = 2**31 - 1  # OpenCV's RANSAC takes the seed as a C int
MAX_RATE_HZ = 1000.0  # any rate above this is no sensor or controller a ground robot has
MAX_DURATION_S = 3600.0  # the longest desired trajectory a scenario may ask for
MIN_IMAGE = (64, 48)  # smaller images hold too few pixels for the ORB front end
MAX_SCENARIO_BYTES = 1 << 20  # a scenario file is a few hundred bytes; a bigger one is no scenario
MIN_PATH_M = 0.5  # the shortest desired path a scenario may ask for
END_TOLERANCE_M = 0.2  # how far short of its last waypoint a desired trajectory may end ...
SHAPE_TOLERANCE_M = 0.2  # ... and how far from its path it may pass (the templates' lag: 0.05-0.08 m)


def _require(ok, message):
    if not ok:
        raise ScenarioError(message)


def _positive(value, name, unit=""):
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
             f"{name} must be a positive number{unit}, got {show(value)}")


def _non_negative(value, name):
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0,
             f"{name} must be >= 0, got {show(value)}")


def _rate(value, name):
    _positive(value, name, " [Hz]")
    _require(value <= MAX_RATE_HZ, f"{name} must be at most {MAX_RATE_HZ:g} Hz, got {show(value)}")


def _floats(value, name):
    """(path, number) of each float in a field's value, through nested lists."""
    if isinstance(value, list):
        for i, item in enumerate(value):
            yield from _floats(item, f"{name}[{i}]")
    elif isinstance(value, float):
        yield name, value


def _finite_numbers(config, where=""):
    """Every number of the tree is finite (NaN and inf make no pose, rate or gain)."""
    for f in dataclasses.fields(config):
        value, name = getattr(config, f.name), f"{where}{f.name}"
        if dataclasses.is_dataclass(value):
            _finite_numbers(value, f"{name}.")
            continue
        for path, x in _floats(value, name):
            _require(math.isfinite(x), f"{path} must be a finite number, got {show(x)}")


def _check_pose_list(values, name, allow_empty):
    if allow_empty and len(values) == 0:
        return
    _require(len(values) == 3 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in values),
             f"{name} must be [x, y, yaw_deg] (three finite numbers), got {show(values)}")


def _check_world(s):
    _require(0 < len(s.world.encode()) and "\0" not in s.world and path_fits(s.world),
             f"world must be a folder name under models/world/ or an SDF path, got {show(s.world)}")
    sdf = world_sdf(s)
    try:
        found = sdf.is_file()
    except OSError:
        found = False
    _require(found, f"world {show(s.world)} not found (expected {show(str(sdf), 120)})")
    try:
        return floor_plan(sdf)
    except WorldError as e:
        raise ScenarioError(str(e)) from None


def _check_trajectory(s, plan):
    t = s.trajectory
    names = (*TEMPLATES, "custom")
    _require(t.name in names, f"unknown trajectory.name {show(t.name)} (accepted: {', '.join(names)})")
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
                 f"(got name {show(t.name)})")
    _check_pose_list(t.start_pose, "trajectory.start_pose", allow_empty=True)
    _positive(t.speed, "trajectory.speed", " [m/s]")
    _positive(t.sample_period, "trajectory.sample_period", " [s]")
    for f in dataclasses.fields(t.near_identity):
        _positive(getattr(t.near_identity, f.name), f"trajectory.near_identity.{f.name}")
    # Before the tracker is simulated: its loop's length and stability follow from these.
    check_ranges(t, ScenarioError, "trajectory.")
    n = t.near_identity
    steps = t.sample_period / n.time_step
    _require(abs(steps - round(steps)) < 1e-6 * steps, f"trajectory.sample_period must be a whole multiple of "
             f"trajectory.near_identity.time_step ({n.time_step:g} s), got {show(t.sample_period)}")
    _require(n.c_d * n.time_step < 1, f"trajectory.near_identity.c_d x time_step must be below 1 for the tracker's "
             f"discrete loop to be stable, got {n.c_d:g} x {n.time_step:g} s")
    _require(t.speed <= t.near_identity.v_max, f"trajectory.speed must not exceed trajectory.near_identity.v_max "
             f"({t.near_identity.v_max:g} m/s): the tracker could not keep up with the path, got {show(t.speed)}")
    length = path_length(t)
    _require(length >= MIN_PATH_M, f"trajectory: the desired path is {length:.3f} m long, under the {MIN_PATH_M} m "
             "that a run's error metrics can mean anything over")
    _require(length / t.speed <= MAX_DURATION_S, f"trajectory.speed {t.speed:g} m/s makes the {length:.1f} m path "
             f"last {length / t.speed:.0f} s (at most {MAX_DURATION_S:.0f} s)")
    _require(t.sample_period <= 0.1, f"trajectory.sample_period must be at most 0.1 s, got {show(t.sample_period)}")
    g = make_trajectory(t)
    short = float(np.linalg.norm(g.poses[-1, :2] - g.path[-1]))
    _require(short <= END_TOLERANCE_M, f"trajectory: the desired trajectory ends {short:.2f} m short of its last "
             "waypoint (trajectory.speed or the near_identity saturations leave the tracker behind its carrot)")
    # A trajectory that cuts the path's turns is another path under the template's name.
    stray, x, y = _farthest_apart(g.path, g.poses[:, :2])
    _require(stray <= SHAPE_TOLERANCE_M, f"trajectory: the desired trajectory passes {stray:.2f} m from its path "
             f"at ({x:.1f}, {y:.1f}) m (at most {SHAPE_TOLERANCE_M} m): the near_identity saturations keep the "
             f"tracker from following {show(t.name)}")
    outside = ~plan.inside(g.poses[:, :2])
    if outside.any():
        x, y = g.poses[np.argmax(outside), :2]
        _require(False, f"trajectory: the desired path leaves world {show(s.world)} at ({x:.1f}, {y:.1f}) m "
                 f"(its geometry spans x {plan.lower[0]:.1f}..{plan.upper[0]:.1f}, y {plan.lower[1]:.1f}.."
                 f"{plan.upper[1]:.1f} m): set trajectory.start_pose")
    return g


def _farthest_apart(a, b):
    """(distance, x, y): the point of either of two point sets (N x 2) farthest from the other set."""
    from scipy.spatial import cKDTree

    d_ab, _ = cKDTree(b).query(a)
    d_ba, _ = cKDTree(a).query(b)
    i, j = int(np.argmax(d_ab)), int(np.argmax(d_ba))
    return (d_ab[i], *a[i]) if d_ab[i] >= d_ba[j] else (d_ba[j], *b[j])


def _check_camera(s):
    c = s.camera
    method = method_of(s)
    _require(c.mode in ("stereo", "rgbd"), f"camera.mode must be one of stereo, rgbd, got {show(c.mode)}")
    _require(c.enabled in ("auto", "on", "off"), f"camera.enabled must be one of auto, on, off, got {show(c.enabled)}")
    _require(c.renderer in RENDER_ENGINES,
             f"camera.renderer must be one of {', '.join(RENDER_ENGINES)}, got {show(c.renderer)}")
    if c.renderer == "gl" and uses_camera(s):
        _require(not (why := x_display_problem()), why)
    _require(isinstance(c.texture_anisotropy, (int, float)) and math.isfinite(c.texture_anisotropy)
             and c.texture_anisotropy >= 1,
             f"camera.texture_anisotropy must be a number of at least 1, got {show(c.texture_anisotropy)}")
    _require(not (c.enabled == "off" and needs_images(s)),
             f"camera.enabled is 'off' but method {show(s.method)} needs the camera images")
    _rate(c.rate_hz, "camera.rate_hz")
    for name, least in zip(("width", "height"), MIN_IMAGE):
        value = getattr(c, name)
        _require(isinstance(value, int) and value >= least,
                 f"camera.{name} must be an integer of at least {least} px, got {show(value)}")
    _require(0 < c.hfov_deg < 180, f"camera.hfov_deg must be in (0, 180), got {show(c.hfov_deg)}")
    _require(len(c.principal_point) in (0, 2), "camera.principal_point must be [] or [cx, cy]")
    if c.principal_point:
        cx, cy = c.principal_point
        _require(0 < cx < c.width and 0 < cy < c.height, f"camera.principal_point must lie inside the "
                 f"{c.width} x {c.height} image (0 < cx < {c.width}, 0 < cy < {c.height}), "
                 f"got {show(c.principal_point)}")
    _positive(c.baseline, "camera.baseline", " [m]")
    _require(len(c.mount_xyz) == 3, "camera.mount_xyz must be [x, y, z]")
    _require(len(c.mount_rpy_deg) == 3, "camera.mount_rpy_deg must be [roll, pitch, yaw]")
    _positive(c.near, "camera.near", " [m]")
    _require(c.far > c.near, f"camera.far must exceed camera.near ({c.near}), got {show(c.far)}")
    _non_negative(c.pixel_noise_std, "camera.pixel_noise_std")
    period = 1.0 / c.rate_hz
    for name, latency, used in (("slam.latency", s.slam.latency, method.runs_slam),
                                ("frame_tracker.latency", s.frame_tracker.latency,
                                 method.feature_source == "frame_tracker")):
        if used and uses_camera(s):
            _require(0 <= latency < period, f"{name} must be in [0, {period:.4f}) s, below the frame period of "
                     f"camera.rate_hz {c.rate_hz:g} Hz, got {show(latency)}: lower {name} or camera.rate_hz")
    _require(s.slam.motion_prior in MOTION_PRIORS,
             f"slam.motion_prior must be one of {', '.join(MOTION_PRIORS)}, got {show(s.slam.motion_prior)}")
    e = s.slam.estimator
    _positive(e.ground_motion_sigma_m, "slam.estimator.ground_motion_sigma_m", " [m]")
    _positive(e.ground_motion_sigma_deg, "slam.estimator.ground_motion_sigma_deg", " [deg]")
    _positive(e.ground_motion_gate_px, "slam.estimator.ground_motion_gate_px", " [px]")


def _check_servo(s, trajectory):
    v, c, method = s.servo, s.camera, method_of(s)
    if v.gain is not None:
        _positive(v.gain, "servo.gain", " [1/s]")
    gain = servo_gain(v, s.trajectory.name, trajectory.length)  # the gain the diagram will use
    # The law runs once per feature set, at the camera rate.
    _require(method.controller != "servo" or gain <= c.rate_hz, f"servo.gain must be at most camera.rate_hz "
             f"({c.rate_hz:g}): with gain x frame period above 1 the discrete law overshoots at every step, "
             f"got {show(gain)}")
    _require(isinstance(v.min_features, int) and v.min_features >= 1,
             f"servo.min_features must be a positive integer, got {show(v.min_features)}")
    _require(v.features in ("tracker", "ground_truth"),
             f"servo.features must be one of tracker, ground_truth, got {show(v.features)}")
    _require(v.weighting in WEIGHTINGS,
             f"servo.weighting must be one of {', '.join(WEIGHTINGS)}, got {show(v.weighting)}")
    _positive(v.max_linear_velocity, "servo.max_linear_velocity", " [m/s]")
    _require(v.feedforward or not v.linear_velocity, "servo.linear_velocity needs servo.feedforward: true (v* is the "
             "feedforward of the regulated v; without it v would fall to 0)")
    _require(isinstance(v.smoothing_s, (int, float)) and math.isfinite(v.smoothing_s) and v.smoothing_s >= 0,
             f"servo.smoothing_s must be a time constant >= 0 [s], got {show(v.smoothing_s)}")
    _require(isinstance(v.ground_truth_points, int) and v.ground_truth_points > 0,
             f"servo.ground_truth_points must be a positive integer, got {show(v.ground_truth_points)}")
    _require(method.feature_source != "ground_truth" or is_corridors(s),
             f"servo.features 'ground_truth' samples the walls of the corridors world only, not of world "
             f"{show(s.world)}: use servo.features 'tracker'")
    r = s.replenishment
    _require(isinstance(r.threshold, int) and r.threshold >= 0,
             f"replenishment.threshold must be a non-negative integer, got {show(r.threshold)}")
    most = v.ground_truth_points if method.feature_source == "ground_truth" else s.slam.estimator.frontend.n_features
    _require(method.replenish_from is None or r.threshold < most, f"replenishment.threshold must be below the most "
             f"features a frame can have ({most}), got {show(r.threshold)}")
    if r.horizon_s is not None:
        _positive(r.horizon_s, "replenishment.horizon_s", " [s]")


def mcap_image_stride(s: Scenario):
    """Every how many camera frames the MCAP log keeps an image."""
    rate = s.outputs.mcap_image_rate_hz
    return 1 if rate is None else max(1, round(s.camera.rate_hz / rate))


def _check_mcap(s):
    rate = s.outputs.mcap_image_rate_hz
    if rate is None:
        return
    _rate(rate, "outputs.mcap_image_rate_hz")
    c = s.camera.rate_hz
    stride = c / rate
    _require(rate <= c and abs(stride - round(stride)) < 1e-9, f"outputs.mcap_image_rate_hz must divide "
             f"camera.rate_hz {c:g} Hz (e.g. {c:g}, {c / 2:g}, {c / 3:g}), got {show(rate)}")


def _check_between_fields(s):
    """Rules between numbers that each lie in their range."""
    for name, frontend in (("slam.estimator.frontend", s.slam.estimator.frontend),
                           ("frame_tracker.frontend", s.frame_tracker.frontend)):
        _require(frontend.min_depth < frontend.max_depth, f"{name}.min_depth must be below {name}.max_depth "
                 f"({frontend.max_depth:g} m), got {show(frontend.min_depth)}")
    e = s.slam.estimator
    _require(not method_of(s).runs_slam or e.min_initial_points <= e.frontend.n_features,
             f"slam.estimator.frontend.n_features must be at least slam.estimator.min_initial_points "
             f"({e.min_initial_points}), the features the map starts from, got {e.frontend.n_features}")
    _require(e.keyframe_min_interval <= e.keyframe_max_interval, f"slam.estimator.keyframe_min_interval must not "
             f"exceed slam.estimator.keyframe_max_interval ({e.keyframe_max_interval}), got {e.keyframe_min_interval}")
    x, y, z = s.camera.mount_xyz
    _require(0 < z <= 2 and abs(x) <= 1 and abs(y) <= 1, "camera.mount_xyz must put the camera above the floor "
             f"and on the robot: |x|, |y| <= 1 m and 0 < z <= 2 m, got {show(s.camera.mount_xyz)}")
    method = METHODS[s.method]
    if method.controller == "pose":
        rate = {"ground_truth": s.ground_truth.rate_hz, "odometry": s.odometry.rate_hz,
                "slam": s.camera.rate_hz}.get(method.pose_source)  # None: a source of the user's own
        for name in ("k_theta", "k_y", "k_x") if rate else ():
            gain = getattr(s.pose_controller, name)
            _require(gain <= rate, f"pose_controller.{name} must be at most the rate of method {s.method}'s pose "
                     f"({rate:g} Hz): with gain x period above 1 the discrete law overshoots at every step, "
                     f"got {show(gain)}")


def validate(s: Scenario):
    _require(isinstance(s.random_seed, int) and 0 <= s.random_seed <= MAX_SEED,
             f"random_seed must be an integer in [0, {MAX_SEED}] (OpenCV takes the seed as a C int), "
             f"got {show(s.random_seed)}")
    _require(s.method in METHODS, f"unknown method {show(s.method)} (accepted: {', '.join(METHODS)})")
    _finite_numbers(s)
    plan = _check_world(s)

    p = s.plant
    for name in ("time_step", "velocity_time_constant", "wheel_separation", "wheel_radius",
                 "slip_correlation_time"):
        _positive(getattr(p, name), f"plant.{name}")
    _require(1e-4 <= p.time_step <= 0.05, f"plant.time_step must be in [0.0001, 0.05] s, got {show(p.time_step)}")
    _non_negative(p.slip_std, "plant.slip_std")
    trajectory = _check_trajectory(s, plan)
    _check_camera(s)
    check_disturbances(s.disturbances, ScenarioError)
    if s.disturbances.sensor_fields_set() and not needs_images(s):
        users = ", ".join(m.name for m in METHODS.values() if m.needs_images)
        name = s.disturbances.sensor_fields_set()[0]
        raise ScenarioError(f"disturbances.{name} acts between the cameras and an estimator, and method "
                            f"{s.method}{' with servo.features ground_truth' if METHODS[s.method].needs_images else ''}"
                            f" has none (methods with one: {users}; not with servo.features ground_truth)")
    _require(not s.disturbances.textureless or is_corridors(s), "disturbances.textureless draws plain regions "
             f"into the generated corridors world only, not into world {show(s.world)}")

    _rate(s.ground_truth.rate_hz, "ground_truth.rate_hz")
    _non_negative(s.ground_truth.position_noise_m, "ground_truth.position_noise_m")
    _non_negative(s.ground_truth.yaw_noise_rad, "ground_truth.yaw_noise_rad")
    _rate(s.odometry.rate_hz, "odometry.rate_hz")
    for name in ("encoder_noise", "wheel_radius_error", "wheel_separation_error"):
        _non_negative(getattr(s.odometry, name), f"odometry.{name}")
    _check_servo(s, trajectory)
    f = s.frame_tracker
    _positive(f.search_radius_px, "frame_tracker.search_radius_px", " [px]")
    _positive(f.inlier_threshold_px, "frame_tracker.inlier_threshold_px", " [px]")
    _positive(s.failure.max_servo_loss_s, "failure.max_servo_loss_s", " [s]")
    _positive(s.failure.max_slam_lost_s, "failure.max_slam_lost_s", " [s]")
    _positive(s.failure.max_position_error_m, "failure.max_position_error_m", " [m]")
    _non_negative(s.failure.min_wall_distance_m, "failure.min_wall_distance_m")
    _rate(s.outputs.replay_rate_hz, "outputs.replay_rate_hz")
    _positive(s.outputs.log_period, "outputs.log_period", " [s]")
    check_ranges(s, ScenarioError)
    _check_between_fields(s)
    _require(s.outputs.log_period >= 1e-3, f"outputs.log_period must be at least 0.001 s, got "
             f"{show(s.outputs.log_period)}")
    _check_mcap(s)
