"""Builds the closed-loop diagram of a Scenario.

Pose-based methods (po, ro, slam):

    TrajectorySource --g*, u*--> PoseTrackingController --u--> UnicyclePlant --pose--> geometry --> cameras
                                        ^                          |                                 |
                                        +---- pose source <--------+                                 |
                                              po: GroundTruthPoseSensor, ro: WheelOdometry,          |
                                              slam: SlamEstimatorSystem <----- images ---------------+

Trajectory servoing (ts, ts_po, vs_plus):

    cameras --images--> feature source --S, pose--> ReplenishmentSupervisor --pool--> FeatureTrajectoryGenerator
                        ts, ts_po: SlamEstimatorSystem      ^ S* (nF)                       | S*(t)    ^ g*(t)
                        vs_plus: FrameTrackerSystem         +-------------------------------+          |
                        (any: GroundTruthFeatureSensor          TrajectoryServoController <--S*, S, u*--+
                         with servo.features "ground_truth")            | u --> plant

The pose the supervisor queries: ts: the SLAM estimate; ts_po: ground truth at
each image (GroundTruthPoseSensor at the camera rate); exact features: the true
pose; vs_plus: none (it never replenishes).
"""

import dataclasses
from dataclasses import dataclass

from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from ts_drake.control.pose_controller import PoseTrackingController
from ts_drake.features.frame_tracker_system import FrameTrackerSystem
from ts_drake.features.ground_truth import GroundTruthFeatureSensor, wall_points
from ts_drake.plant.geometry import add_scene_geometry
from ts_drake.plant.unicycle import UnicyclePlant
from ts_drake.scenario import SERVO_METHODS, Scenario, uses_camera, world_sdf
from ts_drake.sensors.camera import add_cameras
from ts_drake.sensors.frame_grabber import CameraFrameGrabber
from ts_drake.sensors.pose_sources import GroundTruthPoseSensor, WheelOdometry
from ts_drake.servo.controller import TrajectoryServoController, servo_gain
from ts_drake.servo.generator import FeatureTrajectoryGenerator
from ts_drake.servo.supervisor import ReplenishmentSupervisor
from ts_drake.slam.system import SlamEstimatorSystem
from ts_drake.trajectory.desired import make_desired_trajectory
from ts_drake.trajectory.source import TrajectorySource
from ts_drake.trajectory.templates import TEMPLATES


def make_trajectory(scenario: Scenario):
    """The scenario's desired trajectory g*(t), v*(t), w*(t) in the world."""
    t = scenario.trajectory
    template = TEMPLATES.get(t.name, TEMPLATES["SS"])
    waypoints = t.waypoints if t.name == "custom" else template.waypoints
    start = t.start_pose or template.start_pose
    return make_desired_trajectory(waypoints, start, t.speed, t.near_identity, t.sample_period)


@dataclass
class Loop:
    """Handles on the systems of a built diagram."""

    diagram: object
    trajectory: object
    plant: UnicyclePlant
    controller: object  # PoseTrackingController or TrajectoryServoController
    pose_log: object
    command_log: object
    estimate_log: object | None  # the pose source's output; None when nothing estimates the pose
    frame_grabber: CameraFrameGrabber | None = None
    meshcat_visualizer: MeshcatVisualizer | None = None
    slam: SlamEstimatorSystem | None = None
    frame_tracker: FrameTrackerSystem | None = None
    generator: FeatureTrajectoryGenerator | None = None
    supervisor: ReplenishmentSupervisor | None = None


def add_pose_source(builder, scenario, plant, slam):
    """The pose the pose-based controller feeds back on; returns (system, rate, offset)."""
    if scenario.method == "slam":
        return slam, scenario.camera.rate_hz, scenario.slam.latency
    if scenario.method == "po":
        source = builder.AddSystem(GroundTruthPoseSensor(scenario.ground_truth, scenario.random_seed))
        source.set_name("ground_truth_pose")
        rate = scenario.ground_truth.rate_hz
    else:  # "ro"
        source = builder.AddSystem(WheelOdometry(scenario.odometry, scenario.plant.wheel_separation,
                                                 scenario.plant.wheel_radius, scenario.random_seed))
        source.set_name("wheel_odometry")
        builder.Connect(plant.wheel_rates_output, source.wheel_rates_input)
        rate = scenario.odometry.rate_hz
    builder.Connect(plant.pose_output, source.true_pose_input)
    return source, rate, 0.0


def add_camera_consumer(builder, scenario, geometry, start_pose):
    """The cameras on the robot and the one system that samples them (rendering each frame once):
    the method's image feature source (SLAM, or the VS+ tracker), else a frame grabber (for timing)."""
    config = scenario.camera
    sensors = add_cameras(builder, geometry.scene_graph, geometry.base_frame_id, config)
    if scenario.method in ("slam", "ts", "ts_po"):
        consumer = builder.AddSystem(SlamEstimatorSystem(config, scenario.slam, start_pose, scenario.random_seed))
        consumer.set_name("slam_estimator")
    elif scenario.method == "vs_plus" and scenario.servo.features == "tracker":
        consumer = builder.AddSystem(FrameTrackerSystem(config, scenario.frame_tracker, start_pose,
                                                        scenario.random_seed))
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


def add_feature_source(builder, scenario, plant, camera_consumer):
    """S(t) for trajectory servoing and the pose believed with it; returns (features port, pose port, offset)."""
    if scenario.servo.features == "ground_truth":
        points = wall_points(scenario.servo.ground_truth_points, scenario.random_seed)
        sensor = builder.AddSystem(GroundTruthFeatureSensor(scenario.camera, points))
        sensor.set_name("ground_truth_features")
        builder.Connect(plant.pose_output, sensor.true_pose_input)
        return sensor.features_output, plant.pose_output, 0.0
    pose = camera_consumer.pose_output
    if scenario.method == "ts_po":
        # Ground truth sampled with each image and held until its features are published.
        config = dataclasses.replace(scenario.ground_truth, rate_hz=scenario.camera.rate_hz)
        sensor = builder.AddSystem(GroundTruthPoseSensor(config, scenario.random_seed))
        sensor.set_name("ground_truth_pose_at_images")
        builder.Connect(plant.pose_output, sensor.true_pose_input)
        pose = sensor.pose_output
    return camera_consumer.features_output, pose, camera_consumer.latency


def add_servo_loop(builder, scenario, trajectory, source, plant, camera_consumer):
    """Feature source -> supervisor -> generator -> TrajectoryServoController; returns (supervisor, generator,
    controller)."""
    features, pose, offset = add_feature_source(builder, scenario, plant, camera_consumer)
    rate = scenario.camera.rate_hz
    replenishment = scenario.replenishment
    if scenario.method == "vs_plus":
        replenishment = dataclasses.replace(replenishment, enabled=False)  # no map, no pose: nothing to replenish from
    supervisor = builder.AddSystem(ReplenishmentSupervisor(replenishment, rate, offset))
    supervisor.set_name("replenishment_supervisor")
    generator = builder.AddSystem(FeatureTrajectoryGenerator(trajectory, scenario.camera))
    generator.set_name("feature_trajectory_generator")
    builder.Connect(features, supervisor.features_input)
    builder.Connect(pose, supervisor.pose_input)
    builder.Connect(supervisor.pool_output, generator.pool_input)
    builder.Connect(generator.desired_features_output, supervisor.desired_features_input)
    gain = servo_gain(scenario.servo, scenario.trajectory.name, trajectory.length)
    controller = builder.AddSystem(TrajectoryServoController(scenario.servo, gain, scenario.camera, rate, offset,
                                                             trajectory.twist(0.0)))
    controller.set_name("trajectory_servo_controller")
    builder.Connect(features, controller.features_input)
    builder.Connect(generator.desired_features_output, controller.desired_features_input)
    builder.Connect(source.twist_output, controller.desired_twist_input)
    return supervisor, generator, controller


def add_pose_loop(builder, scenario, trajectory, source, plant, slam):
    """Pose source -> PoseTrackingController; returns (pose source, controller)."""
    pose_source, pose_rate, offset = add_pose_source(builder, scenario, plant, slam)
    controller = builder.AddSystem(PoseTrackingController(scenario.pose_controller, pose_rate,
                                                          trajectory.twist(0.0), offset))
    controller.set_name("pose_controller")
    builder.Connect(pose_source.pose_output, controller.pose_input)
    builder.Connect(source.pose_output, controller.desired_pose_input)
    builder.Connect(source.twist_output, controller.desired_twist_input)
    return pose_source, controller


def build_loop(scenario: Scenario, meshcat=None):
    """Wires the scenario's diagram; reads like the block diagrams above."""
    builder = DiagramBuilder()
    trajectory = make_trajectory(scenario)
    source = builder.AddSystem(TrajectorySource(trajectory))
    source.set_name("trajectory_source")

    plant = builder.AddSystem(UnicyclePlant(scenario.plant, scenario.random_seed, trajectory.pose(0.0),
                                            trajectory.twist(0.0)))
    plant.set_name("unicycle_plant")

    camera_consumer = visualizer = None
    if uses_camera(scenario) or meshcat is not None:
        geometry = add_scene_geometry(builder, world_sdf(scenario))
        builder.Connect(plant.pose_output, geometry.to_pose.get_input_port())
        if uses_camera(scenario):
            camera_consumer = add_camera_consumer(builder, scenario, geometry, trajectory.pose(0.0))
        if meshcat is not None:
            params = MeshcatVisualizerParams(publish_period=1.0 / scenario.outputs.replay_rate_hz,
                                             role=Role.kIllustration)
            visualizer = MeshcatVisualizer.AddToBuilder(builder, geometry.scene_graph, meshcat, params)
    slam = camera_consumer if isinstance(camera_consumer, SlamEstimatorSystem) else None
    frame_tracker = camera_consumer if isinstance(camera_consumer, FrameTrackerSystem) else None

    supervisor = generator = None
    estimate_port = None
    if scenario.method in SERVO_METHODS:
        supervisor, generator, controller = add_servo_loop(builder, scenario, trajectory, source, plant,
                                                           camera_consumer)
        if slam is not None:
            estimate_port = slam.pose_output
    else:
        pose_source, controller = add_pose_loop(builder, scenario, trajectory, source, plant, slam)
        estimate_port = pose_source.pose_output
    builder.Connect(controller.command_output, plant.command_input)

    log_period = scenario.outputs.log_period
    pose_log = LogVectorOutput(plant.pose_output, builder, log_period)
    estimate_log = LogVectorOutput(estimate_port, builder, log_period) if estimate_port is not None else None
    command_log = LogVectorOutput(controller.command_output, builder, scenario.plant.time_step)
    diagram = builder.Build()
    diagram.set_name("ts_drake")
    grabber = camera_consumer if isinstance(camera_consumer, CameraFrameGrabber) else None
    return Loop(diagram, trajectory, plant, controller, pose_log, command_log, estimate_log, grabber, visualizer,
                slam, frame_tracker, generator, supervisor)
