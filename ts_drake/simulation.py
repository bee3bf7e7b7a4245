"""Runs the closed-loop diagram of a Scenario (see ts_drake.diagram) and measures it."""

import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from ts_drake import metrics
from ts_drake.diagram import build_loop
from ts_drake.scenario import Scenario
from ts_drake.servo.controller import TrajectoryServoController
from ts_drake.servo.metrics import servo_metrics
from ts_drake.slam.system import slam_metrics
from ts_drake.world.layout import distance_to_walls


@dataclass
class RunResult:
    metrics: dict
    times: np.ndarray  # log times [s]
    actual: np.ndarray  # true poses (N x 3)
    desired: np.ndarray  # time-matched desired poses (N x 3)
    estimate: np.ndarray | None  # the pose estimate the method has (N x 3); None if it has none
    command_times: np.ndarray
    command: np.ndarray  # applied (v, w) (M x 2)
    trajectory: object
    replay_html: str | None = None
    extras: dict = field(default_factory=dict)


def _failure_monitor(loop, scenario, reasons):
    plant_context = None
    max_error, min_wall = scenario.failure.max_position_error_m, scenario.failure.min_wall_distance_m
    max_loss = scenario.failure.max_servo_loss_s
    servo = loop.controller if isinstance(loop.controller, TrajectoryServoController) else None
    servo_context = None

    def monitor(root_context):
        nonlocal plant_context, servo_context
        if plant_context is None:
            plant_context = loop.plant.GetMyContextFromRoot(root_context)
            servo_context = servo.GetMyContextFromRoot(root_context) if servo is not None else None
        t = root_context.get_time()
        pose = plant_context.get_discrete_state(0).value()[:3]
        error = np.linalg.norm(pose[:2] - loop.trajectory.pose(t)[:2])
        if error > max_error:
            reasons.append(f"position error {error:.2f} m exceeded {max_error} m at t = {t:.2f} s")
        elif distance_to_walls(pose[None, :2])[0] < min_wall:
            reasons.append(f"hit a wall at t = {t:.2f} s")
        elif servo is not None and t - servo.last_servo_time(servo_context) > max_loss:
            reasons.append(f"lost the features: fewer than {scenario.servo.min_features} matched for "
                           f"{max_loss} s at t = {t:.2f} s")
        else:
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(loop.diagram, reasons[-1])

    return monitor


def run(scenario: Scenario, replay=None, progress=True, on_advance=None):
    """Simulates the scenario to the end of its trajectory; returns logs and metrics.

    `on_advance(loop, simulator)`, if given, is called after every 0.5 s of simulated time
    (the performance benchmark samples wall time and memory there).
    """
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
        if on_advance is not None:
            on_advance(loop, simulator)
        if bar is not None:
            bar.n = round(simulator.get_context().get_time(), 1)
            bar.refresh()
    if bar is not None:
        bar.close()
    wall_time = time.perf_counter() - wall_start

    context = simulator.get_context()
    pose_log = loop.pose_log.FindLog(context)
    times, actual = pose_log.sample_times(), pose_log.data().T.copy()
    estimate = loop.estimate_log.FindLog(context).data().T.copy() if loop.estimate_log is not None else None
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
    if isinstance(loop.controller, TrajectoryServoController):
        result_metrics["servo_gain"] = loop.controller.gain
        result_metrics.update(servo_metrics(loop.controller.steps, scenario.servo.min_features, times, actual))
        replenishments = len(loop.supervisor.replenishments)
        result_metrics.update({"pools": len(loop.supervisor.pools), "replenishments": replenishments,
                               "replenishments_per_m": replenishments / loop.trajectory.length,
                               # TS queries the pose only to replenish.
                               "pose_queries_per_m": replenishments / loop.trajectory.length})
    else:
        # Pose-based control queries its pose source at the source's rate.
        rate = {"po": scenario.ground_truth.rate_hz, "ro": scenario.odometry.rate_hz,
                "slam": scenario.camera.rate_hz}[scenario.method]
        result_metrics["pose_queries_per_m"] = rate * float(context.get_time()) / loop.trajectory.length
    if loop.frame_tracker is not None:
        result_metrics.update(loop.frame_tracker.metrics())
    rendered = render_seconds(loop)
    if rendered:
        result_metrics["render_ms_median"] = 1e3 * float(np.median(rendered))
        result_metrics["frames"] = len(rendered)
        result_metrics["render_s_total"] = float(np.sum(rendered))

    extras = {}
    if isinstance(loop.controller, TrajectoryServoController):
        extras["servo_steps"] = list(loop.controller.steps)
        extras["replenishments"] = list(loop.supervisor.replenishments)
        # Where the robot was at each replenishment (N x 2), for the plot and the replay.
        marks = [r.time for r in loop.supervisor.replenishments]
        extras["replenishment_xy"] = np.column_stack([np.interp(marks, times, actual[:, i]) for i in range(2)])
    html = None
    if meshcat is not None:
        from ts_drake.report.replay import finish_replay
        estimated = estimate if scenario.method != "po" else None
        cloud = loop.slam.map_points_in_world() if loop.slam is not None else None
        pools = pools_in_world(loop, scenario, float(context.get_time()))
        html = finish_replay(meshcat, loop.meshcat_visualizer, loop.trajectory, actual, estimated, cloud, pools,
                             extras.get("replenishment_xy", ()))
    return RunResult(result_metrics, times, actual, desired, estimate, command_times, command, loop.trajectory, html,
                     extras)


def render_seconds(loop):
    """Wall seconds of each camera frame's rendering, from whichever system evaluates the images."""
    for system in (loop.frame_grabber, loop.slam, loop.frame_tracker):
        if system is not None and getattr(system, "render_seconds", None):
            return system.render_seconds
    return []


def pools_in_world(loop, scenario, end_time):
    """[(start s, end s, pool points in the world N x 3)] of the feature pools used, for the replay."""
    if loop.supervisor is None:
        return []
    from ts_drake.sensors.camera import left_camera_pose, robot_pose_transform

    X_RC = left_camera_pose(scenario.camera)
    pools = loop.supervisor.pools
    starts = [p.time for p in pools]
    ends = starts[1:] + [end_time]
    return [(t0, t1, (robot_pose_transform(p.pose) @ X_RC).multiply(p.p_C.T).T)
            for t0, t1, p in zip(starts, ends, pools)]
