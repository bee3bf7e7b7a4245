"""Builds and runs the closed-loop diagram of a Scenario.

    TrajectorySource --g*, u*--> PoseTrackingController --u--> UnicyclePlant --pose--> geometry --> cameras
                                        ^                          |                                 |
                                        +---- pose source <--------+                                 |
                                              po: GroundTruthPoseSensor, ro: WheelOdometry,          |
                                              slam: SlamEstimatorSystem <----- images ---------------+
"""

import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from ts_drake import metrics
from ts_drake.control.pose_controller import PoseTrackingController
from ts_drake.plant.geometry import add_scene_geometry
from ts_drake.plant.unicycle import UnicyclePlant
from ts_drake.scenario import IMAGE_METHODS, Scenario, uses_camera, world_sdf
from ts_drake.sensors.camera import add_cameras
from ts_drake.sensors.frame_grabber import CameraFrameGrabber
from ts_drake.sensors.pose_sources import GroundTruthPoseSensor, WheelOdometry
from ts_drake.slam.system import SlamEstimatorSystem, slam_metrics
from ts_drake.trajectory.desired import make_desired_trajectory
from ts_drake.trajectory.source import TrajectorySource
from ts_drake.trajectory.templates import TEMPLATES
from ts_drake.world.layout import distance_to_walls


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
    pose_source: object
    controller: PoseTrackingController
    pose_log: object
    command_log: object
    estimate_log: object
    frame_grabber: CameraFrameGrabber | None = None
    meshcat_visualizer: MeshcatVisualizer | None = None
    slam: SlamEstimatorSystem | None = None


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
    the SLAM estimator for methods that use images, else a frame grabber (for timing)."""
    config = scenario.camera
    sensors = add_cameras(builder, geometry.scene_graph, geometry.base_frame_id, config)
    if scenario.method in IMAGE_METHODS:
        consumer = builder.AddSystem(SlamEstimatorSystem(config, scenario.slam, start_pose, scenario.random_seed))
        consumer.set_name("slam_estimator")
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


def build_loop(scenario: Scenario, meshcat=None):
    """Wires the scenario's diagram; reads like the block diagram above."""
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
    pose_source, pose_rate, offset = add_pose_source(builder, scenario, plant, slam)
    controller = builder.AddSystem(PoseTrackingController(scenario.pose_controller, pose_rate,
                                                          trajectory.twist(0.0), offset))
    controller.set_name("pose_controller")
    builder.Connect(pose_source.pose_output, controller.pose_input)
    builder.Connect(source.pose_output, controller.desired_pose_input)
    builder.Connect(source.twist_output, controller.desired_twist_input)
    builder.Connect(controller.command_output, plant.command_input)

    log_period = scenario.outputs.log_period
    pose_log = LogVectorOutput(plant.pose_output, builder, log_period)
    estimate_log = LogVectorOutput(pose_source.pose_output, builder, log_period)
    command_log = LogVectorOutput(controller.command_output, builder, scenario.plant.time_step)
    diagram = builder.Build()
    diagram.set_name("ts_drake")
    grabber = camera_consumer if isinstance(camera_consumer, CameraFrameGrabber) else None
    return Loop(diagram, trajectory, plant, pose_source, controller, pose_log, command_log, estimate_log,
                grabber, visualizer, slam)


@dataclass
class RunResult:
    metrics: dict
    times: np.ndarray  # log times [s]
    actual: np.ndarray  # true poses (N x 3)
    desired: np.ndarray  # time-matched desired poses (N x 3)
    estimate: np.ndarray  # the pose source's output (N x 3)
    command_times: np.ndarray
    command: np.ndarray  # applied (v, w) (M x 2)
    trajectory: object
    replay_html: str | None = None
    extras: dict = field(default_factory=dict)


def _failure_monitor(loop, scenario, reasons):
    plant_context = None
    max_error, min_wall = scenario.failure.max_position_error_m, scenario.failure.min_wall_distance_m

    def monitor(root_context):
        nonlocal plant_context
        if plant_context is None:
            plant_context = loop.plant.GetMyContextFromRoot(root_context)
        pose = plant_context.get_discrete_state(0).value()[:3]
        error = np.linalg.norm(pose[:2] - loop.trajectory.pose(root_context.get_time())[:2])
        if error > max_error:
            reasons.append(f"position error {error:.2f} m exceeded {max_error} m at t = {root_context.get_time():.2f} s")
        elif distance_to_walls(pose[None, :2])[0] < min_wall:
            reasons.append(f"hit a wall at t = {root_context.get_time():.2f} s")
        else:
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(loop.diagram, reasons[-1])

    return monitor


def run(scenario: Scenario, replay=None, progress=True):
    """Simulates the scenario to the end of its trajectory; returns logs and metrics."""
    replay = scenario.outputs.replay if replay is None else replay
    meshcat = Meshcat(MeshcatParams(host="localhost", show_stats_plot=False)) if replay else None
    loop = build_loop(scenario, meshcat)
    simulator = Simulator(loop.diagram)
    reasons = []
    simulator.set_monitor(_failure_monitor(loop, scenario, reasons))
    if loop.meshcat_visualizer is not None:
        loop.meshcat_visualizer.StartRecording(False)

    wall_start = time.perf_counter()
    simulator.Initialize()
    end = loop.trajectory.duration
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=round(end, 1), unit="sim s", desc=f"{scenario.method} {scenario.trajectory.name}",
                   bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")
    t = 0.0
    while t < end and not reasons:
        t = min(t + 0.5, end)
        simulator.AdvanceTo(t)
        if bar is not None:
            bar.n = round(simulator.get_context().get_time(), 1)
            bar.refresh()
    if bar is not None:
        bar.close()
    wall_time = time.perf_counter() - wall_start

    context = simulator.get_context()
    pose_log = loop.pose_log.FindLog(context)
    times, actual = pose_log.sample_times(), pose_log.data().T.copy()
    estimate = loop.estimate_log.FindLog(context).data().T.copy()
    command_log = loop.command_log.FindLog(context)
    command_times, command = command_log.sample_times(), command_log.data().T.copy()
    desired = loop.trajectory.poses_at(times)

    result_metrics = {
        "method": scenario.method,
        "trajectory": scenario.trajectory.name,
        "seed": scenario.random_seed,
        **metrics.tracking_metrics(times, actual, desired, command_times, command[:, 1], loop.trajectory.length),
        "length_m": loop.trajectory.length,
        "sim_time_s": float(context.get_time()),
        "wall_time_s": wall_time,
        "failed": bool(reasons),
        "failure_reason": reasons[0] if reasons else "",
    }
    if loop.slam is not None and loop.slam.estimates:
        result_metrics.update(slam_metrics(loop.slam, times, actual, loop.trajectory.length))
    if loop.frame_grabber is not None and loop.frame_grabber.render_seconds:
        result_metrics["render_ms_median"] = 1e3 * float(np.median(loop.frame_grabber.render_seconds))
        result_metrics["frames"] = len(loop.frame_grabber.render_seconds)

    html = None
    if meshcat is not None:
        from ts_drake.report.replay import finish_replay
        estimated = estimate if scenario.method != "po" else None
        cloud = loop.slam.map_points_in_world() if loop.slam is not None else None
        html = finish_replay(meshcat, loop.meshcat_visualizer, loop.trajectory, actual, estimated, cloud)
    return RunResult(result_metrics, times, actual, desired, estimate, command_times, command, loop.trajectory, html)
