"""The pose-based law (eq. 14) and its convergence in closed loop."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from ts_drake.control.pose_controller import PoseControllerConfig, PoseTrackingController, pose_tracking_law
from ts_drake.plant.unicycle import PlantConfig, UnicyclePlant
from ts_drake.scenario import load_scenario
from ts_drake.se2 import lateral_offsets
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.trajectory.source import TrajectorySource


def test_law_on_the_trajectory_is_feedforward():
    config = PoseControllerConfig()
    pose = np.array([1.0, 2.0, 0.4])
    np.testing.assert_allclose(pose_tracking_law(pose, pose, (0.3, 0.1), config), [0.3, 0.1])


def test_law_signs():
    config = PoseControllerConfig()
    # Desired pose to the robot's left (+y in the robot frame): turn left.
    assert pose_tracking_law(np.zeros(3), np.array([0.0, 0.1, 0.0]), (0.3, 0.0), config)[1] == pytest.approx(0.1)
    # Robot heading rotated 0.2 rad left of the desired heading: turn right, whatever the frame.
    pose = np.array([5.0, -1.0, 1.2])
    assert pose_tracking_law(pose, np.array([5.0, -1.0, 1.0]), (0.3, 0.0), config)[1] == pytest.approx(-0.2)


def test_converges_from_an_offset():
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SS}}").trajectory)
    builder = DiagramBuilder()
    source = builder.AddSystem(TrajectorySource(g))
    start = g.pose(0.0) + [0.0, 0.15, -0.1]  # 15 cm left, heading 0.1 rad right
    plant = builder.AddSystem(UnicyclePlant(PlantConfig(slip_std=0.0), 0, start, g.twist(0.0)))
    controller = builder.AddSystem(PoseTrackingController(PoseControllerConfig(), rate_hz=100.0,
                                                          initial_command=g.twist(0.0)))
    builder.Connect(plant.pose_output, controller.pose_input)  # perfect pose feedback
    builder.Connect(source.pose_output, controller.desired_pose_input)
    builder.Connect(source.twist_output, controller.desired_twist_input)
    builder.Connect(controller.command_output, plant.command_input)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    errors = []
    for t in np.arange(0.0, g.duration, 1.0):
        simulator.AdvanceTo(t)
        pose = plant.pose_output.Eval(plant.GetMyContextFromRoot(simulator.get_context()))
        errors.append(lateral_offsets(pose[None], g.pose(t)[None])[0])
    errors = np.abs(errors)
    assert errors[0] == pytest.approx(0.15, abs=1e-3)
    assert errors[-1] < 0.01
    assert np.all(np.diff(errors[3:]) < 1e-3)  # no oscillation once it has turned in


def test_po_acts_on_the_pose_of_its_own_instant():
    # The ground-truth sensor and the controller both sample at 100 Hz, offset 0: the command at t_k is the
    # law at the true pose of t_k (the sensor's sample of that instant, not the one 10 ms before).
    from ts_drake.sensors.pose_sources import GroundTruthPoseConfig, GroundTruthPoseSensor

    g = make_trajectory(load_scenario(None, "{trajectory: {name: STT}}").trajectory)
    builder = DiagramBuilder()
    source = builder.AddSystem(TrajectorySource(g))
    plant = builder.AddSystem(UnicyclePlant(PlantConfig(slip_std=0.05), 3, g.pose(0.0) + [0.0, 0.05, 0.05],
                                            g.twist(0.0)))
    sensor = builder.AddSystem(GroundTruthPoseSensor(GroundTruthPoseConfig(), 0))
    config = PoseControllerConfig()
    controller = builder.AddSystem(PoseTrackingController(config, rate_hz=100.0, initial_command=g.twist(0.0)))
    builder.Connect(plant.pose_output, sensor.true_pose_input)
    builder.Connect(sensor.pose_output, controller.pose_input)
    builder.Connect(source.pose_output, controller.desired_pose_input)
    builder.Connect(source.twist_output, controller.desired_twist_input)
    builder.Connect(controller.command_output, plant.command_input)
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    for k in (10, 57, 133, 400):
        t = k / 100
        simulator.AdvanceTo(t)  # the state of t_k, before the updates at t_k
        pose = plant.pose_output.Eval(plant.GetMyContextFromRoot(root)).copy()
        simulator.AdvanceTo(t + 1e-6)
        command = controller.command_output.Eval(controller.GetMyContextFromRoot(root))
        np.testing.assert_allclose(command, pose_tracking_law(pose, g.pose(t), g.twist(t), config), atol=1e-12)
