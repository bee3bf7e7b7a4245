"""Builds the closed-loop diagram of a Scenario, from its method's record (ts_drake.methods).

Pose-based methods (controller "pose"):

    TrajectorySource --g*, u*--> PoseTrackingController --u--> UnicyclePlant --pose--> geometry --> cameras
                                        ^                          |                                 |
                                        +---- pose source <--------+                                 |
                                              ground_truth: GroundTruthPoseSensor, odometry:         |
                                              WheelOdometry, slam: SlamEstimatorSystem <-- images ---+

Trajectory servoing (controller "servo"):

    cameras --images--> feature source --S, pose--> ReplenishmentSupervisor --pool--> FeatureTrajectoryGenerator
                        slam: SlamEstimatorSystem           ^ S* (nF)                       | S*(t)    ^ g*(t)
                        frame_tracker: FrameTrackerSystem   +-------------------------------+          |
                        ground_truth: GroundTruthFeatureSensor  TrajectoryServoController <--S*, S, u*--+
                        (a servo method's exact-features variant)         | u --> plant

The pose the supervisor queries is the method's `replenish_from`: the SLAM
estimate, or ground truth at the features' image (GroundTruthPoseAtImages); with exact features, the
true pose; a method that never replenishes takes its first pool with its
feature source's own pose.

Each `add_...` takes the `Blocks` built so far and adds its own to them, so what a step needs is a typed
field that an earlier step filled, and `build_loop` reads in the order of the block diagram.
"""

import dataclasses
import math
from dataclasses import dataclass

from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from ts_drake.control.pose_controller import PoseTrackingController
from ts_drake.features.frame_tracker_system import FrameTrackerSystem
from ts_drake.features.ground_truth import GroundTruthFeatureSensor, wall_points
from ts_drake.methods import Method, method_of
from ts_drake.plant.geometry import SceneGeometry, add_scene_geometry
from ts_drake.plant.unicycle import UnicyclePlant
from ts_drake.scenario import Scenario, rendered_world_sdf, uses_camera, world_sdf
from ts_drake.sensors.camera import add_cameras
from ts_drake.sensors.faults import servo_camera_model
from ts_drake.sensors.frame_grabber import CameraFrameGrabber
from ts_drake.sensors.pose_sources import GroundTruthPoseAtImages, GroundTruthPoseSensor, WheelOdometry
from ts_drake.servo.controller import TrajectoryServoController, servo_gain
from ts_drake.servo.generator import FeatureTrajectoryGenerator
from ts_drake.servo.law import ServoLaw
from ts_drake.servo.supervisor import ReplenishmentSupervisor
from ts_drake.slam.system import SlamEstimatorSystem
from ts_drake.trajectory.desired import DesiredTrajectory, make_trajectory
from ts_drake.trajectory.source import TrajectorySource
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.walkers import WALKER_SDF, WalkerPath, walker_paths

# The systems that may sample the cameras (each renders every frame once).
CameraConsumer = SlamEstimatorSystem | FrameTrackerSystem | CameraFrameGrabber
Controller = PoseTrackingController | TrajectoryServoController


@dataclass
class Blocks:
    """The blocks of a diagram built so far: each `add_...` below reads the fields it needs and fills its own."""

    builder: DiagramBuilder
    scenario: Scenario
    method: Method  # the scenario's method as it runs (methods.method_of: exact features are a variant)
    trajectory: DesiredTrajectory
    source: TrajectorySource | None = None
    plant: UnicyclePlant | None = None
    walkers: tuple[WalkerPath, ...] = ()  # the people crossing the path (disturbances.walkers)
    geometry: SceneGeometry | None = None  # the scene, when the cameras or Meshcat need one
    camera_consumer: CameraConsumer | None = None  # the one system that samples the cameras
    slam: SlamEstimatorSystem | None = None  # the camera consumer, when it is the method's SLAM
    controller: Controller | None = None  # its `command_output` drives the plant
    estimate: LeafSystem | None = None  # the system whose `pose_output` is the method's estimate; None: none
    supervisor: ReplenishmentSupervisor | None = None
    meshcat_visualizer: MeshcatVisualizer | None = None


@dataclass
class Loop:
    """Handles on the systems of a built diagram."""

    diagram: Diagram
    method: Method
    trajectory: DesiredTrajectory
    plant: UnicyclePlant
    controller: Controller
    pose_log: VectorLogSink
    command_log: VectorLogSink
    estimate_log: VectorLogSink | None  # the pose estimate the method has; None when nothing estimates the pose
    camera_consumer: CameraConsumer | None = None  # the one system that samples the cameras (renders them)
    slam: SlamEstimatorSystem | None = None
    supervisor: ReplenishmentSupervisor | None = None
    meshcat_visualizer: MeshcatVisualizer | None = None


@dataclass
class PoseSource:
    """What a pose-based controller feeds back on: a system's `pose_output`, when it publishes."""

    system: LeafSystem
    rate_hz: float
    offset_s: float = 0.0


def add_trajectory_and_plant(b: Blocks):
    """g*(t) and the robot, started on g*(0) at the desired twist."""
    s, g = b.scenario, b.trajectory
    b.source = b.builder.AddSystem(TrajectorySource(g))
    b.source.set_name("trajectory_source")
    b.plant = b.builder.AddSystem(UnicyclePlant(s.plant, s.random_seed, g.pose(0.0), g.twist(0.0),
                                                s.disturbances.slip_patches))
    b.plant.set_name("unicycle_plant")


def add_scene(b: Blocks):
    """The world and its walkers in SceneGraph, the robot's body following the plant's pose."""
    s = b.scenario
    b.walkers = tuple(walker_paths(b.trajectory, floor_plan(world_sdf(s)), s.disturbances.walkers, s.random_seed))
    b.geometry = add_scene_geometry(b.builder, rendered_world_sdf(s), b.walkers, WALKER_SDF)
    b.builder.Connect(b.plant.pose_output, b.geometry.robot_pose_input)


def add_camera_consumer(b: Blocks, recording=None):
    """The cameras on the robot and the one system that samples them (rendering each frame once): the
    method's SLAM or frame-to-frame tracker, else a frame grabber (for timing). `recording`, a RunRecording,
    keeps its images and features for the MCAP log."""
    s, builder, config, start = b.scenario, b.builder, b.scenario.camera, b.trajectory.pose(0.0)
    sensors = add_cameras(builder, b.geometry.scene_graph, b.geometry.base_frame_id, config)
    if b.method.runs_slam:
        consumer = b.slam = builder.AddSystem(SlamEstimatorSystem(
            config, s.slam, start_pose=start, seed=s.random_seed, disturbances=s.disturbances,
            command_period_s=s.plant.time_step, walkers=b.walkers, recording=recording))
        consumer.set_name("slam_estimator")
    elif b.method.feature_source == "frame_tracker":
        consumer = builder.AddSystem(FrameTrackerSystem(config, s.frame_tracker, start_pose=start,
                                                        seed=s.random_seed, disturbances=s.disturbances,
                                                        recording=recording))
        consumer.set_name("frame_to_frame_tracker")
    else:
        consumer = builder.AddSystem(CameraFrameGrabber(rate_hz=config.rate_hz, mode=config.mode,
                                                        pixel_noise_std=config.pixel_noise_std, seed=s.random_seed,
                                                        recording=recording))
        consumer.set_name("camera_frame_grabber")
    builder.Connect(sensors["left"].color_image_output_port(), consumer.left_input)
    if config.mode == "stereo":
        builder.Connect(sensors["right"].color_image_output_port(), consumer.right_input)
    else:
        builder.Connect(sensors["left"].depth_image_32F_output_port(), consumer.depth_input)
    if consumer.robot_twist_input is not None:  # motion blur follows the yaw rate
        builder.Connect(b.plant.twist_output, consumer.robot_twist_input)
    b.camera_consumer = consumer


def add_ground_truth_pose(b: Blocks) -> PoseSource:
    s = b.scenario
    source = b.builder.AddSystem(GroundTruthPoseSensor(s.ground_truth, s.random_seed))
    source.set_name("ground_truth_pose")
    b.builder.Connect(b.plant.pose_output, source.true_pose_input)
    return PoseSource(source, s.ground_truth.rate_hz)


def add_wheel_odometry(b: Blocks) -> PoseSource:
    s = b.scenario
    source = b.builder.AddSystem(WheelOdometry(s.odometry, s.plant.wheel_separation, s.plant.wheel_radius,
                                               s.random_seed))
    source.set_name("wheel_odometry")
    b.builder.Connect(b.plant.wheel_rates_output, source.wheel_rates_input)
    b.builder.Connect(b.plant.pose_output, source.true_pose_input)
    return PoseSource(source, s.odometry.rate_hz)


def slam_pose(b: Blocks) -> PoseSource:
    return PoseSource(b.slam, b.scenario.camera.rate_hz, b.scenario.slam.latency)


# A method's `pose_source` names one of these: add(blocks) -> PoseSource.
POSE_SOURCES = {"ground_truth": add_ground_truth_pose, "odometry": add_wheel_odometry, "slam": slam_pose}


@dataclass
class FeatureSource:
    """S(t) for trajectory servoing, the pose a replenishment queries, and when both are published."""

    features: OutputPort
    pose: OutputPort
    offset_s: float


def add_feature_source(b: Blocks) -> FeatureSource:
    s, builder = b.scenario, b.builder
    if b.method.feature_source == "ground_truth":
        points = wall_points(s.servo.ground_truth_points, s.random_seed)
        sensor = builder.AddSystem(GroundTruthFeatureSensor(s.camera, points))
        sensor.set_name("ground_truth_features")
        builder.Connect(b.plant.pose_output, sensor.true_pose_input)
        return FeatureSource(sensor.features_output, b.plant.pose_output, 0.0)
    consumer = b.camera_consumer
    pose = consumer.pose_output
    if b.method.replenish_from == "ground_truth":
        # Ground truth sampled with each image; the pose of the image whose features are published.
        config = dataclasses.replace(s.ground_truth, rate_hz=s.camera.rate_hz)
        # Its history spans the longest stall, and as long again of dropped frames.
        stall = s.disturbances.latency_spike_s if s.disturbances.latency_spike_prob > 0 else 0.0
        history = max(64, 2 * math.ceil((stall + s.slam.latency) * s.camera.rate_hz) + 2)
        sensor = builder.AddSystem(GroundTruthPoseAtImages(config, s.random_seed, history))
        sensor.set_name("ground_truth_pose_at_images")
        builder.Connect(b.plant.pose_output, sensor.true_pose_input)
        builder.Connect(consumer.features_output, sensor.features_input)
        pose = sensor.pose_output
    return FeatureSource(consumer.features_output, pose, consumer.latency)


def add_servo_loop(b: Blocks):
    """Feature source -> supervisor -> generator -> TrajectoryServoController."""
    s, builder, g = b.scenario, b.builder, b.trajectory
    source = add_feature_source(b)
    rate = s.camera.rate_hz
    replenishment = s.replenishment
    if b.method.replenish_from is None:
        replenishment = dataclasses.replace(replenishment, enabled=False)
    b.supervisor = builder.AddSystem(ReplenishmentSupervisor(replenishment, rate, source.offset_s))
    b.supervisor.set_name("replenishment_supervisor")
    # A miscalibrated estimator measures the pools with its camera model, and the law and the generator use the
    # same one (the robot's calibration); exact features come from the true camera.
    believed = servo_camera_model(s)
    generator = builder.AddSystem(FeatureTrajectoryGenerator(g, s.camera, None if believed is None else believed[0]))
    generator.set_name("feature_trajectory_generator")
    builder.Connect(source.features, b.supervisor.features_input)
    builder.Connect(source.pose, b.supervisor.pose_input)
    builder.Connect(b.supervisor.pool_output, generator.pool_input)
    builder.Connect(generator.desired_features_output, b.supervisor.desired_features_input)
    servo = s.servo
    law = ServoLaw.for_camera(s.camera, servo_gain(servo, s.trajectory.name, g.length), servo.feedforward,
                              servo.min_features, linear_velocity=servo.linear_velocity,
                              max_linear_velocity=servo.max_linear_velocity, weighting=servo.weighting,
                              smoothing_s=servo.smoothing_s,
                              disparity_sigma=s.slam.estimator.backend.disparity_sigma)
    if believed is not None:
        law = dataclasses.replace(law, K=believed[0], baseline=believed[1])
    b.controller = builder.AddSystem(TrajectoryServoController(
        law, rate_hz=rate, offset_s=source.offset_s, initial_command=g.twist(0.0),
        latency_compensation=servo.latency_compensation))
    b.controller.set_name("trajectory_servo_controller")
    builder.Connect(source.features, b.controller.features_input)
    builder.Connect(generator.desired_features_output, b.controller.desired_features_input)
    builder.Connect(b.source.twist_output, b.controller.desired_twist_input)
    b.estimate = b.slam


def add_pose_loop(b: Blocks):
    """Pose source -> PoseTrackingController."""
    pose_source = POSE_SOURCES[b.method.pose_source](b)
    b.controller = b.builder.AddSystem(PoseTrackingController(
        b.scenario.pose_controller, rate_hz=pose_source.rate_hz, offset_s=pose_source.offset_s,
        initial_command=b.trajectory.twist(0.0)))
    b.controller.set_name("pose_controller")
    b.builder.Connect(pose_source.system.pose_output, b.controller.pose_input)
    b.builder.Connect(b.source.pose_output, b.controller.desired_pose_input)
    b.builder.Connect(b.source.twist_output, b.controller.desired_twist_input)
    b.estimate = pose_source.system


# A method's `controller` names one of these: add(blocks) fills its controller, estimate and supervisor.
CONTROL_LOOPS = {"pose": add_pose_loop, "servo": add_servo_loop}


def close_the_loop(b: Blocks):
    """The command drives the plant, and the SLAM's commanded motion prior when it has one."""
    b.builder.Connect(b.controller.command_output, b.plant.command_input)
    if b.slam is not None and b.slam.command_input is not None:
        b.builder.Connect(b.controller.command_output, b.slam.command_input)


def add_meshcat(b: Blocks, meshcat):
    params = MeshcatVisualizerParams(publish_period=1.0 / b.scenario.outputs.replay_rate_hz, role=Role.kIllustration)
    b.meshcat_visualizer = MeshcatVisualizer.AddToBuilder(b.builder, b.geometry.scene_graph, meshcat, params)


def build_loop(scenario: Scenario, meshcat=None, recording=None) -> Loop:
    """Wires the scenario's diagram; reads like the block diagrams above. `recording`, a RunRecording,
    is handed to the system that samples the cameras (for the MCAP log)."""
    b = Blocks(DiagramBuilder(), scenario, method_of(scenario), make_trajectory(scenario.trajectory))
    add_trajectory_and_plant(b)
    cameras = uses_camera(scenario)
    if cameras or meshcat is not None:
        add_scene(b)
    if cameras:
        add_camera_consumer(b, recording)
    if meshcat is not None:
        add_meshcat(b, meshcat)
    CONTROL_LOOPS[b.method.controller](b)
    close_the_loop(b)

    log_period = scenario.outputs.log_period
    pose_log = LogVectorOutput(b.plant.pose_output, b.builder, log_period)
    estimate_log = LogVectorOutput(b.estimate.pose_output, b.builder, log_period) if b.estimate is not None else None
    command_log = LogVectorOutput(b.controller.command_output, b.builder, scenario.plant.time_step)
    diagram = b.builder.Build()
    diagram.set_name("ts_drake")
    return Loop(diagram, b.method, b.trajectory, b.plant, b.controller, pose_log, command_log, estimate_log,
                b.camera_consumer, b.slam, b.supervisor, b.meshcat_visualizer)
