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

from ts_drake import MODELS_DIR, checks, yaml_schema
from ts_drake.control.pose_controller import PoseControllerConfig
from ts_drake.disturbances import DisturbanceConfig
from ts_drake.disturbances import check as check_disturbances
from ts_drake.features.frame_to_frame import FrameTrackerConfig, check_frame_tracker
from ts_drake.log_clock import epoch_nanoseconds
from ts_drake.methods import METHODS, method_of
from ts_drake.plant.unicycle import PlantConfig, check_plant
from ts_drake.ranges import check_ranges, closed
from ts_drake.sensors.camera_config import CameraConfig, check_camera
from ts_drake.sensors.pose_sources import GroundTruthPoseConfig, OdometryConfig, check_ground_truth, check_odometry
from ts_drake.sensors.x_display import x_display_problem
from ts_drake.servo.controller import ServoConfig, check_servo, servo_gain
from ts_drake.servo.supervisor import ReplenishmentConfig, check_replenishment
from ts_drake.slam.system import SlamSystemConfig, check_slam
from ts_drake.trajectory.desired import TrajectoryConfig, check_trajectory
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
    # Rate of the logged camera images [Hz]; must divide camera.rate_hz (camera.rate_hz: every frame). null: at
    # most MCAP_DEFAULT_IMAGE_RATE_HZ, every ceil(camera.rate_hz / 15)-th frame (15 Hz of the default 30 Hz).
    mcap_image_rate_hz: typing.Optional[float] = None
    # JPEG quality of the logged images (OpenCV's scale, 1-100; the images are most of the file).
    mcap_jpeg_quality: int = 75
    # Where the log's clock starts: "" for 0 (simulation time; apps show 1970-01-01), or an ISO 8601 date and
    # time with its zone, e.g. "2026-12-25T09:00:00Z", that simulation time 0 is shown as.
    mcap_epoch: str = ""
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"replay_rate_hz": closed(0.1, 1000, " Hz"), "log_period": closed(0.001, 0.1, " s"),
              "mcap_image_rate_hz": closed(0.1, 1000, " Hz"), "mcap_jpeg_quality": closed(1, 100)}


MCAP_DEFAULT_IMAGE_RATE_HZ = 15.0  # the log's image rate when outputs.mcap_image_rate_hz is null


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
MAX_SCENARIO_BYTES = 1 << 20  # a scenario file is a few hundred bytes; a bigger one is no scenario


def _require(ok, message):
    if not ok:
        raise ScenarioError(message)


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


def check_failure(f: FailureConfig):
    """ConfigError naming the field (`failure.`) for a bad value."""
    checks.positive(f.max_servo_loss_s, "failure.max_servo_loss_s", " [s]")
    checks.positive(f.max_slam_lost_s, "failure.max_slam_lost_s", " [s]")
    checks.positive(f.max_position_error_m, "failure.max_position_error_m", " [m]")
    checks.non_negative(f.min_wall_distance_m, "failure.min_wall_distance_m")


def check_outputs(o: OutputConfig):
    """ConfigError naming the field (`outputs.`) for a bad value."""
    checks.rate(o.replay_rate_hz, "outputs.replay_rate_hz")
    checks.positive(o.log_period, "outputs.log_period", " [s]")
    if o.mcap_image_rate_hz is not None:
        checks.rate(o.mcap_image_rate_hz, "outputs.mcap_image_rate_hz")
    checks.require(isinstance(o.mcap_jpeg_quality, int) and not isinstance(o.mcap_jpeg_quality, bool),
                   f"outputs.mcap_jpeg_quality must be an integer from 1 to 100, got {show(o.mcap_jpeg_quality)}")
    try:
        epoch_nanoseconds(o.mcap_epoch)
    except (ValueError, TypeError):
        raise checks.ConfigError(f"outputs.mcap_epoch must be \"\" (the clock starts at 0) or an ISO 8601 date and "
                                 f"time with its zone, e.g. 2026-12-25T09:00:00Z, got {show(o.mcap_epoch)}") from None


# Each section's checks, beside its config; `validate` runs them in this order.
SECTION_CHECKS = (
    ("plant", check_plant), ("trajectory", check_trajectory), ("camera", check_camera), ("slam", check_slam),
    ("disturbances", check_disturbances), ("ground_truth", check_ground_truth),
    ("odometry", check_odometry), ("servo", check_servo), ("replenishment", check_replenishment),
    ("frame_tracker", check_frame_tracker), ("failure", check_failure), ("outputs", check_outputs),
)


def mcap_image_stride(s: Scenario):
    """Every how many camera frames the MCAP log keeps an image."""
    rate = s.outputs.mcap_image_rate_hz
    if rate is None:
        return max(1, math.ceil(s.camera.rate_hz / MCAP_DEFAULT_IMAGE_RATE_HZ - 1e-9))
    return max(1, round(s.camera.rate_hz / rate))


def _check_mcap(s):
    rate = s.outputs.mcap_image_rate_hz
    if rate is None:
        return
    c = s.camera.rate_hz
    stride = c / rate
    _require(rate <= c and abs(stride - round(stride)) < 1e-9, f"outputs.mcap_image_rate_hz must divide "
             f"camera.rate_hz {c:g} Hz (e.g. {c:g}, {c / 2:g}, {c / 3:g}), got {show(rate)}")


def _check_between_sections(s, plan, trajectory):
    """The rules between sections (the world and the path, the method and the camera, the servo's gain and the
    camera's rate, ...)."""
    method, c = method_of(s), s.camera
    outside = ~plan.inside(trajectory.poses[:, :2])
    if outside.any():
        x, y = trajectory.poses[np.argmax(outside), :2]
        _require(False, f"trajectory: the desired path leaves world {show(s.world)} at ({x:.1f}, {y:.1f}) m "
                 f"(its geometry spans x {plan.lower[0]:.1f}..{plan.upper[0]:.1f}, y {plan.lower[1]:.1f}.."
                 f"{plan.upper[1]:.1f} m): set trajectory.start_pose")
    if c.renderer == "gl" and uses_camera(s):
        _require(not (why := x_display_problem()), why)
    _require(not (c.enabled == "off" and needs_images(s)),
             f"camera.enabled is 'off' but method {show(s.method)} needs the camera images")
    period = 1.0 / c.rate_hz
    for name, latency, used in (("slam.latency", s.slam.latency, method.runs_slam),
                                ("frame_tracker.latency", s.frame_tracker.latency,
                                 method.feature_source == "frame_tracker")):
        if used and uses_camera(s):
            _require(0 <= latency < period, f"{name} must be in [0, {period:.4f}) s, below the frame period of "
                     f"camera.rate_hz {c.rate_hz:g} Hz, got {show(latency)}: lower {name} or camera.rate_hz")
    if s.disturbances.sensor_fields_set() and not needs_images(s):
        users = ", ".join(m.name for m in METHODS.values() if m.needs_images)
        name = s.disturbances.sensor_fields_set()[0]
        raise ScenarioError(f"disturbances.{name} acts between the cameras and an estimator, and method "
                            f"{s.method}{' with servo.features ground_truth' if METHODS[s.method].needs_images else ''}"
                            f" has none (methods with one: {users}; not with servo.features ground_truth)")
    _require(not s.disturbances.textureless or is_corridors(s), "disturbances.textureless draws plain regions "
             f"into the generated corridors world only, not into world {show(s.world)}")
    gain = servo_gain(s.servo, s.trajectory.name, trajectory.length)  # the gain the diagram will use
    # The law runs once per feature set, at the camera rate.
    _require(method.controller != "servo" or gain <= c.rate_hz, f"servo.gain must be at most camera.rate_hz "
             f"({c.rate_hz:g}): with gain x frame period above 1 the discrete law overshoots at every step, "
             f"got {show(gain)}")
    _require(method.feature_source != "ground_truth" or is_corridors(s),
             f"servo.features 'ground_truth' samples the walls of the corridors world only, not of world "
             f"{show(s.world)}: use servo.features 'tracker'")
    r, exact = s.replenishment, method.feature_source == "ground_truth"
    most = s.servo.ground_truth_points if exact else s.slam.estimator.frontend.n_features
    _require(method.replenish_from is None or r.threshold < most, f"replenishment.threshold must be below the most "
             f"features a frame can have ({most}), got {show(r.threshold)}")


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
    _require(s.outputs.log_period >= 1e-3, f"outputs.log_period must be at least 0.001 s, got "
             f"{show(s.outputs.log_period)}")


def validate(s: Scenario):
    """ScenarioError (one line, naming the field) for the first bad value: the seed and the method, every
    number finite, the world, each section's own checks, the rules between sections, every number in its
    range, then the rules between numbers."""
    _require(isinstance(s.random_seed, int) and 0 <= s.random_seed <= MAX_SEED,
             f"random_seed must be an integer in [0, {MAX_SEED}] (OpenCV takes the seed as a C int), "
             f"got {show(s.random_seed)}")
    _require(s.method in METHODS, f"unknown method {show(s.method)} (accepted: {', '.join(METHODS)})")
    _finite_numbers(s)
    plan = _check_world(s)
    trajectory = None
    try:
        for section, check in SECTION_CHECKS:
            made = check(getattr(s, section))
            trajectory = made if section == "trajectory" else trajectory
    except checks.ConfigError as e:
        raise ScenarioError(str(e)) from None
    _check_between_sections(s, plan, trajectory)
    check_ranges(s, ScenarioError)
    _check_between_fields(s)
    _check_mcap(s)
