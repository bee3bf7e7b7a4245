"""Simulates the closed-loop diagram of a Scenario (see ts_drake.diagram) and keeps its logs.

`simulate` only simulates; `ts_drake.measure` turns the log into metrics, and
`run` is the main job: simulate, measure, and make the Meshcat replay.
"""

import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from ts_drake.diagram import Loop, build_loop
from ts_drake.disturbances import blackout_seconds
from ts_drake.ending import end_if_received
from ts_drake.report.run_recording import RunRecording
from ts_drake.scenario import Scenario, mcap_image_stride, world_sdf
from ts_drake.world.floor_plan import floor_plan

ADVANCE_S = 0.5  # simulated seconds between progress updates (and `on_advance` calls)
# Simulators (and so their contexts) of loops drawn by ts_drake's OpenGL engine, kept for the life of the
# process: freeing such a context left the heap corrupt in 20-30 % of processes (the next Drake context's
# SetTime then segfaulted, in a test worker or a script that simulates twice), never with VTK's cameras and
# never with the context kept (0 of 20); the cause inside the freeing was not found. About 10 MB a run.
_KEPT_SIMULATORS = []
MIN_IMAGES = 30  # a SLAM lost in more than half of at least this many images fails the run


@dataclass
class SimulationLog:
    """What a simulation leaves: the diagram's handles (whose systems keep their diagnostics) and the logs."""

    scenario: Scenario
    loop: Loop
    times: np.ndarray  # log times [s]
    actual: np.ndarray  # true poses (N x 3)
    desired: np.ndarray  # time-matched desired poses (N x 3)
    estimate: np.ndarray | None  # the pose estimate the method has (N x 3); None if it has none
    command_times: np.ndarray
    command: np.ndarray  # applied (v, w) (M x 2)
    sim_time_s: float
    wall_time_s: float
    failure_reason: str  # "" when the run reached the end of its trajectory
    recording: object = None  # the RunRecording kept for the MCAP log; None when none was asked for

    @property
    def trajectory(self):
        return self.loop.trajectory

    def positions_at(self, times):
        """True (x, y) at the given times (N x 2), interpolated in the log."""
        return np.column_stack([np.interp(times, self.times, self.actual[:, i]) for i in range(2)])


def _sighted(seconds, t, disturbances):
    """Of the `seconds` before t, those outside the scenario's blackouts: while the cameras are blind, no
    method can see, so the loss timers below count from the light (the run still fails if the method
    does not recover, and `_blind_at_end` fails one that ends before it could)."""
    return seconds - blackout_seconds(disturbances, t, t - seconds)


def _slam_failure(slam, t, max_lost_s, disturbances):
    """Why the SLAM's pose cannot be trusted at time t, or "": no tracked pose for `max_lost_s` (never
    initialised, or lost) outside blackouts, or lost in more than half of at least MIN_IMAGES images
    since its map started (black images not counted)."""
    if _sighted(slam.seconds_without_pose(t), t, disturbances) > max_lost_s:
        return f"the SLAM had no tracked pose for {max_lost_s} s at t = {t:.2f} s ({_slam_loss(slam)})"
    images = len(slam.frame_records)
    if slam.initialised and images >= MIN_IMAGES and slam.lost_fraction() > 0.5:
        return f"the SLAM was lost in {slam.lost_images} of its {images} images by t = {t:.2f} s"
    return ""


def _slam_loss(slam):
    return "lost" if slam.initialised else "it never initialised its map"


def _blind_at_end(loop, scenario, servo_context, t):
    """Why a run that reached its end at time t did not do its job, or "": its SLAM never initialised or its
    servo never servoed (a run shorter than the loss timers), or it ended lost. The loss timers excuse a
    blackout's time so that a method may recover once the light is back, and one still without its pose or
    its features when the run ends had no chance to. Such a run is judged by the whole of its loss, blackout
    included (a blackout to the end of the run fails every method that needs the cameras)."""
    failure = scenario.failure
    if loop.slam is not None and not loop.slam.initialised:
        return f"the SLAM never initialised its map in the run's {t:.2f} s"
    servo = _servo(loop)
    if servo is not None and not any(not step.fallback for step in servo.steps):
        return f"the servo never had {scenario.servo.min_features} matched features in the run's {t:.2f} s"
    ended_blind = "which ended before it could recover from the blackout"
    if loop.slam is not None and (lost := loop.slam.seconds_without_pose(t)) > failure.max_slam_lost_s:
        return (f"the SLAM had no tracked pose for the last {lost:.2f} s of the run ({_slam_loss(loop.slam)}), "
                f"{ended_blind}")
    if servo_context is not None and (lost := t - loop.controller.last_servo_time(servo_context)) \
            > failure.max_servo_loss_s:
        return (f"lost the features: fewer than {scenario.servo.min_features} matched for the last "
                f"{lost:.2f} s of the run, {ended_blind}")
    return ""


def _servo(loop):
    return loop.controller if loop.method.controller == "servo" else None


def _servo_context(loop, root_context):
    servo = _servo(loop)
    return servo.GetMyContextFromRoot(root_context) if servo is not None else None


def _failure_monitor(loop, scenario, reasons):
    plant_context = None
    max_error, min_wall = scenario.failure.max_position_error_m, scenario.failure.min_wall_distance_m
    max_loss, max_slam_lost = scenario.failure.max_servo_loss_s, scenario.failure.max_slam_lost_s
    servo = _servo(loop)
    servo_context = None
    near_wall = floor_plan(world_sdf(scenario)).closer_than(min_wall)

    def monitor(root_context):
        nonlocal plant_context, servo_context
        if plant_context is None:
            plant_context = loop.plant.GetMyContextFromRoot(root_context)
            servo_context = _servo_context(loop, root_context)
        t = root_context.get_time()
        pose = loop.plant.pose_output.Eval(plant_context)
        error = np.linalg.norm(pose[:2] - loop.trajectory.pose(t)[:2])
        if error > max_error:
            reasons.append(f"position error {error:.2f} m exceeded {max_error} m at t = {t:.2f} s")
        elif near_wall(pose[:2]):
            reasons.append(f"hit a wall at t = {t:.2f} s")
        elif loop.slam is not None and (slam := _slam_failure(loop.slam, t, max_slam_lost, scenario.disturbances)):
            reasons.append(slam)
        elif servo is not None and _sighted(t - servo.last_servo_time(servo_context), t,
                                            scenario.disturbances) > max_loss:
            reasons.append(f"lost the features: fewer than {scenario.servo.min_features} matched for "
                           f"{max_loss} s at t = {t:.2f} s")
        else:
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(loop.diagram, reasons[-1])

    return monitor


def _progress_bar(scenario, end):
    from tqdm import tqdm

    return tqdm(total=round(end, 1), unit="sim s", desc=f"{scenario.method} {scenario.trajectory.name}",
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")


def simulator_for(loop: Loop, scenario: Scenario) -> Simulator:
    """A Simulator of the loop's diagram; kept for the life of the process when the loop's cameras are drawn by
    ts_drake's OpenGL engine (see _KEPT_SIMULATORS). Every simulation of a loop with cameras makes its simulator
    here."""
    simulator = Simulator(loop.diagram)
    if loop.camera_consumer is not None and scenario.camera.renderer == "moderngl":
        _KEPT_SIMULATORS.append(simulator)
    return simulator


def simulate(scenario: Scenario, meshcat=None, progress=True, on_advance=None, recording=None):
    """Simulates the scenario to the end of its trajectory, or to a failure; returns its SimulationLog.

    `meshcat`, if given, records the replay; `recording`, a RunRecording, keeps the images and features
    for the MCAP log; `on_advance(loop, simulator)`, if given, is called after every ADVANCE_S of
    simulated time (the performance benchmark samples wall time and memory there).
    """
    loop = build_loop(scenario, meshcat, recording)
    simulator = simulator_for(loop, scenario)
    reasons = []
    simulator.set_monitor(_failure_monitor(loop, scenario, reasons))
    if loop.meshcat_visualizer is not None:
        loop.meshcat_visualizer.StartRecording(False)

    wall_start = time.perf_counter()
    simulator.Initialize()
    end = loop.trajectory.duration
    bar = _progress_bar(scenario, end) if progress else None
    t = 0.0
    while t < end and not reasons:
        t = min(t + ADVANCE_S, end)
        simulator.AdvanceTo(t)
        end_if_received()  # a signal whose exception a library swallowed still ends the simulation
        if on_advance is not None:
            on_advance(loop, simulator)
        if bar is not None:
            bar.n = round(simulator.get_context().get_time(), 1)
            bar.refresh()
    if bar is not None:
        bar.close()
    wall_time = time.perf_counter() - wall_start

    context = simulator.get_context()
    if not reasons and (blind := _blind_at_end(loop, scenario, _servo_context(loop, context), context.get_time())):
        reasons.append(blind)
    pose_log = loop.pose_log.FindLog(context)
    times, actual = pose_log.sample_times(), pose_log.data().T.copy()
    estimate = loop.estimate_log.FindLog(context).data().T.copy() if loop.estimate_log is not None else None
    command_log = loop.command_log.FindLog(context)
    return SimulationLog(scenario, loop, times, actual, loop.trajectory.poses_at(times), estimate,
                         command_log.sample_times(), command_log.data().T.copy(), float(context.get_time()),
                         wall_time, reasons[0] if reasons else "", recording)


@dataclass
class RunResult:
    """The main job's result: the simulation's log, its metrics, and the replay's HTML (None without one)."""

    log: SimulationLog
    metrics: dict
    replay_html: str | None = None

    # The log's signals, read as the result's.
    times = property(lambda self: self.log.times)
    actual = property(lambda self: self.log.actual)
    desired = property(lambda self: self.log.desired)
    estimate = property(lambda self: self.log.estimate)
    trajectory = property(lambda self: self.log.trajectory)


def run(scenario: Scenario, replay=None, progress=True, on_advance=None):
    """Simulates the scenario, measures it, and (with `outputs.replay`) makes the Meshcat replay; with
    `outputs.mcap` it keeps what the MCAP log needs (written with the other outputs)."""
    from ts_drake.measure import measure

    replay = scenario.outputs.replay if replay is None else replay
    meshcat = Meshcat(MeshcatParams(host="localhost", show_stats_plot=False)) if replay else None
    recording = (RunRecording(mcap_image_stride(scenario), scenario.outputs.mcap_jpeg_quality)
                 if scenario.outputs.mcap else None)
    log = simulate(scenario, meshcat, progress, on_advance, recording)
    html = None
    if meshcat is not None:
        from ts_drake.report.replay import make_replay

        html = make_replay(meshcat, log)
    return RunResult(log, measure(log), html)
