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
                        (any: GroundTruthFeatureSensor          TrajectoryServoController <--S*, S, u*--+
                         with servo.features "ground_truth")            | u --> plant

The pose the supervisor queries is the method's `replenish_from`: the SLAM
estimate, or ground truth at the features' image (GroundTruthPoseAtImages); with exact features, the
true pose; a method that never replenishes takes its first pool with its
feature source's own pose.
"""

import dataclasses
import math
from dataclasses import dataclass

from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from ts_drake.control.pose_controller import PoseTrackingController
from ts_drake.features.frame_tracker_system import FrameTrackerSystem
from ts_drake.features.ground_truth import GroundTruthFeatureSensor, wall_points
from ts_drake.methods import METHODS, Method
from ts_drake.plant.geometry import add_scene_geometry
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
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.trajectory.source import TrajectorySource
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.walkers import WALKER_SDF, walker_paths


@dataclass
class Loop:
    """Handles on the systems of a built diagram."""

    diagram: object
    method: Method
    trajectory: object
    plant: UnicyclePlant
    controller: object  # PoseTrackingController or TrajectoryServoController
    pose_log: object
    command_log: object
    estimate_log: object | None  # the pose estimate the method has; None when nothing estimates the pose
    camera_consumer: object | None = None  # the one system that samples the cameras (renders them)
    slam: SlamEstimatorSystem | None = None
    supervisor: ReplenishmentSupervisor | None = None
    meshcat_visualizer: MeshcatVisualizer | None = None


@dataclass
class PoseSource:
    """What a pose-based controller feeds back on: a system's `pose_output`, when it publishes."""

    system: object
    rate_hz: float
    offset_s: float = 0.0


def add_ground_truth_pose(builder, scenario, plant, slam):
    source = builder.AddSystem(GroundTruthPoseSensor(scenario.ground_truth, scenario.random_seed))
    source.set_name("ground_truth_pose")
    builder.Connect(plant.pose_output, source.true_pose_input)
    return PoseSource(source, scenario.ground_truth.rate_hz)


def add_wheel_odometry(builder, scenario, plant, slam):
    source = builder.AddSystem(WheelOdometry(scenario.odometry, scenario.plant.wheel_separation,
                                             scenario.plant.wheel_radius, scenario.random_seed))
    source.set_name("wheel_odometry")
    builder.Connect(plant.wheel_rates_output, source.wheel_rates_input)
    builder.Connect(plant.pose_output, source.true_pose_input)
    return PoseSource(source, scenario.odometry.rate_hz)


def slam_pose(builder, scenario, plant, slam):
    return PoseSource(slam, scenario.camera.rate_hz, scenario.slam.latency)


# A method's `pose_source` names one of these: add(builder, scenario, plant, slam) -> PoseSource.
POSE_SOURCES = {"ground_truth": add_ground_truth_pose, "odometry": add_wheel_odometry, "slam": slam_pose}


def add_camera_consumer(builder, scenario, method, geometry, start_pose):
    """The cameras on the robot and the one system that samples them (rendering each frame once): the
    method's SLAM or frame-to-frame tracker, else a frame grabber (for timing)."""
    config = scenario.camera
    sensors = add_cameras(builder, geometry.scene_graph, geometry.base_frame_id, config)
    if method.runs_slam:
        consumer = builder.AddSystem(SlamEstimatorSystem(config, scenario.slam, start_pose, scenario.random_seed,
                                                         scenario.disturbances, scenario.plant.time_step))
        consumer.set_name("slam_estimator")
    elif method.feature_source == "frame_tracker" and scenario.servo.features == "tracker":
        consumer = builder.AddSystem(FrameTrackerSystem(config, scenario.frame_tracker, start_pose,
                                                        scenario.random_seed, scenario.disturbances))
        consumer.set_name("frame_to_frame_tracker")
    else:
        consumer = builder.AddSystem(CameraFrameGrabber(config.rate_hz, config.mode, config.pixel_noise_std,
                                                        scenario.random_seed))
        consumer.set_name("camera_frame_grabber")
    builder.Connect(sensors["left"].color_image_output_port(), consumer.left_input)
    if config.mode == "stereo":
        builder.Connect(sensors["right"].color_image_output_port(), consumer.right_input)
    else:
        builder.Connect(sensors["left"].depth_image_32F_output_port(), consumer.depth_input)
    return consumer


def add_feature_source(builder, scenario, method, plant, camera_consumer):
    """S(t) for trajectory servoing and the pose a replenishment queries; returns (features port, pose port,
    offset of their publication)."""
    if scenario.servo.features == "ground_truth":
        points = wall_points(scenario.servo.ground_truth_points, scenario.random_seed)
        sensor = builder.AddSystem(GroundTruthFeatureSensor(scenario.camera, points))
        sensor.set_name("ground_truth_features")
        builder.Connect(plant.pose_output, sensor.true_pose_input)
        return sensor.features_output, plant.pose_output, 0.0
    pose = camera_consumer.pose_output
    if method.replenish_from == "ground_truth":
        # Ground truth sampled with each image; the pose of the image whose features are published.
        config = dataclasses.replace(scenario.ground_truth, rate_hz=scenario.camera.rate_hz)
        # Its history spans the longest stall, and as long again of dropped frames.
        stall = scenario.disturbances.latency_spike_s if scenario.disturbances.latency_spike_prob > 0 else 0.0
        history = max(64, 2 * math.ceil((stall + scenario.slam.latency) * scenario.camera.rate_hz) + 2)
        sensor = builder.AddSystem(GroundTruthPoseAtImages(config, scenario.random_seed, history))
        sensor.set_name("ground_truth_pose_at_images")
        builder.Connect(plant.pose_output, sensor.true_pose_input)
        builder.Connect(camera_consumer.features_output, sensor.features_input)
        pose = sensor.pose_output
    return camera_consumer.features_output, pose, camera_consumer.latency


@dataclass
class ControlLoop:
    """What a controller's loop adds: the controller (its `command_output` drives the plant), the system whose
    `pose_output` is the method's pose estimate (None: it has none), and the replenishment supervisor."""

    controller: object
    estimate: object | None
    supervisor: ReplenishmentSupervisor | None = None


def add_servo_loop(builder, scenario, method, trajectory, source, plant, camera_consumer, slam):
    """Feature source -> supervisor -> generator -> TrajectoryServoController."""
    features, pose, offset = add_feature_source(builder, scenario, method, plant, camera_consumer)
    rate = scenario.camera.rate_hz
    replenishment = scenario.replenishment
    if method.replenish_from is None:
        replenishment = dataclasses.replace(replenishment, enabled=False)
    supervisor = builder.AddSystem(ReplenishmentSupervisor(replenishment, rate, offset))
    supervisor.set_name("replenishment_supervisor")
    # A miscalibrated estimator measures the pools with its camera model, and the law and the generator use the
    # same one (the robot's calibration); exact features come from the true camera.
    believed = servo_camera_model(scenario)
    generator = builder.AddSystem(FeatureTrajectoryGenerator(trajectory, scenario.camera,
                                                             None if believed is None else believed[0]))
    generator.set_name("feature_trajectory_generator")
    builder.Connect(features, supervisor.features_input)
    builder.Connect(pose, supervisor.pose_input)
    builder.Connect(supervisor.pool_output, generator.pool_input)
    builder.Connect(generator.desired_features_output, supervisor.desired_features_input)
    servo = scenario.servo
    law = ServoLaw.for_camera(scenario.camera, servo_gain(servo, scenario.trajectory.name, trajectory.length),
                              servo.feedforward, servo.min_features, linear_velocity=servo.linear_velocity,
                              max_linear_velocity=servo.max_linear_velocity, weighting=servo.weighting,
                              smoothing_s=servo.smoothing_s,
                              disparity_sigma=scenario.slam.estimator.backend.disparity_sigma)
    if believed is not None:
        law = dataclasses.replace(law, K=believed[0], baseline=believed[1])
    controller = builder.AddSystem(TrajectoryServoController(law, rate, offset, trajectory.twist(0.0),
                                                             servo.latency_compensation))
    controller.set_name("trajectory_servo_controller")
    builder.Connect(features, controller.features_input)
    builder.Connect(generator.desired_features_output, controller.desired_features_input)
    builder.Connect(source.twist_output, controller.desired_twist_input)
    return ControlLoop(controller, slam, supervisor)


def add_pose_loop(builder, scenario, method, trajectory, source, plant, camera_consumer, slam):
    """Pose source -> PoseTrackingController."""
    pose_source = POSE_SOURCES[method.pose_source](builder, scenario, plant, slam)
    controller = builder.AddSystem(PoseTrackingController(scenario.pose_controller, pose_source.rate_hz,
                                                          trajectory.twist(0.0), pose_source.offset_s))
    controller.set_name("pose_controller")
    builder.Connect(pose_source.system.pose_output, controller.pose_input)
    builder.Connect(source.pose_output, controller.desired_pose_input)
    builder.Connect(source.twist_output, controller.desired_twist_input)
    return ControlLoop(controller, pose_source.system)


# A method's `controller` names one of these: add(builder, scenario, method, trajectory, source, plant,
# camera_consumer, slam) -> ControlLoop.
CONTROL_LOOPS = {"pose": add_pose_loop, "servo": add_servo_loop}


def add_meshcat(builder, scenario, geometry, meshcat):
    params = MeshcatVisualizerParams(publish_period=1.0 / scenario.outputs.replay_rate_hz, role=Role.kIllustration)
    return MeshcatVisualizer.AddToBuilder(builder, geometry.scene_graph, meshcat, params)


def build_loop(scenario: Scenario, meshcat=None, recording=None):
    """Wires the scenario's diagram; reads like the block diagrams above. `recording`, a RunRecording,
    is handed to the system that samples the cameras (for the MCAP log)."""
    method = METHODS[scenario.method]
    builder = DiagramBuilder()
    trajectory = make_trajectory(scenario.trajectory)
    source = builder.AddSystem(TrajectorySource(trajectory))
    source.set_name("trajectory_source")
    plant = builder.AddSystem(UnicyclePlant(scenario.plant, scenario.random_seed, trajectory.pose(0.0),
                                            trajectory.twist(0.0), scenario.disturbances.slip_patches))
    plant.set_name("unicycle_plant")

    camera_consumer = visualizer = None
    if uses_camera(scenario) or meshcat is not None:
        walkers = walker_paths(trajectory, floor_plan(world_sdf(scenario)), scenario.disturbances.walkers,
                               scenario.random_seed)
        geometry = add_scene_geometry(builder, rendered_world_sdf(scenario), walkers, WALKER_SDF)
        builder.Connect(plant.pose_output, geometry.robot_pose_input)
        if uses_camera(scenario):
            camera_consumer = add_camera_consumer(builder, scenario, method, geometry, trajectory.pose(0.0))
            camera_consumer.recording = recording
        if meshcat is not None:
            visualizer = add_meshcat(builder, scenario, geometry, meshcat)
    slam = camera_consumer if camera_consumer is not None and method.runs_slam else None
    if slam is not None:
        slam.walkers = walkers  # to report its map points on walkers against the scene
    if getattr(camera_consumer, "robot_twist_input", None) is not None:  # motion blur follows the yaw rate
        builder.Connect(plant.twist_output, camera_consumer.robot_twist_input)

    loop = CONTROL_LOOPS[method.controller](builder, scenario, method, trajectory, source, plant, camera_consumer,
                                            slam)
    builder.Connect(loop.controller.command_output, plant.command_input)
    if getattr(camera_consumer, "command_input", None) is not None:  # the SLAM's commanded motion prior
        builder.Connect(loop.controller.command_output, camera_consumer.command_input)

    log_period = scenario.outputs.log_period
    pose_log = LogVectorOutput(plant.pose_output, builder, log_period)
    estimate = loop.estimate
    estimate_log = LogVectorOutput(estimate.pose_output, builder, log_period) if estimate is not None else None
    command_log = LogVectorOutput(loop.controller.command_output, builder, scenario.plant.time_step)
    diagram = builder.Build()
    diagram.set_name("ts_drake")
    return Loop(diagram, method, trajectory, plant, loop.controller, pose_log, command_log, estimate_log,
                camera_consumer, slam, loop.supervisor, visualizer)
