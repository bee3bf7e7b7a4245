"""The unicycle plant against closed-form motion."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from ts_drake.plant.unicycle import PlantConfig, UnicyclePlant, body_twist, wheel_rates


def simulate_plant(config, command, duration, initial_pose=(0.0, 0.0, 0.0), initial_twist=(0.0, 0.0), seed=0):
    builder = DiagramBuilder()
    plant = builder.AddSystem(UnicyclePlant(config, seed, initial_pose, initial_twist))
    source = builder.AddSystem(ConstantVectorSource(np.asarray(command, float)))
    builder.Connect(source.get_output_port(), plant.command_input)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    return plant.pose_output.Eval(context), plant.twist_output.Eval(context)


def test_wheel_rates_round_trip():
    rates = wheel_rates(0.3, 0.4, 0.23, 0.035)
    np.testing.assert_allclose(body_twist(*(0.035 * rates), 0.23), [0.3, 0.4])
    assert rates[1] > rates[0]  # turning left spins the right wheel faster


def test_constant_twist_follows_the_closed_form_arc():
    config = PlantConfig(slip_std=0.0)
    v, w, T = 0.3, 0.2, 4.0
    start = (1.0, -2.0, 0.5)
    pose, twist = simulate_plant(config, (v, w), T, start, initial_twist=(v, w))
    th = start[2] + w * T
    expected = [start[0] + v / w * (math.sin(th) - math.sin(start[2])),
                start[1] - v / w * (math.cos(th) - math.cos(start[2])), th]
    np.testing.assert_allclose(pose, expected, atol=1e-9)
    np.testing.assert_allclose(twist, [v, w], atol=1e-12)


def test_first_order_velocity_response():
    config = PlantConfig(slip_std=0.0, velocity_time_constant=0.2)
    T = 0.3
    pose, twist = simulate_plant(config, (0.3, 0.0), T)
    assert twist[0] == pytest.approx(0.3 * (1 - math.exp(-T / 0.2)), rel=1e-9)
    # Distance is the integral of the response, to the step's trapezoid accuracy.
    distance = 0.3 * (T - 0.2 * (1 - math.exp(-T / 0.2)))
    assert pose[0] == pytest.approx(distance, abs=1e-4)
    assert pose[1] == pytest.approx(0.0, abs=1e-12)


def test_wheel_slip_is_seeded_and_perturbs_the_path():
    config = PlantConfig(slip_std=0.02)
    a, _ = simulate_plant(config, (0.3, 0.0), 5.0, initial_twist=(0.3, 0.0), seed=1)
    b, _ = simulate_plant(config, (0.3, 0.0), 5.0, initial_twist=(0.3, 0.0), seed=1)
    c, _ = simulate_plant(config, (0.3, 0.0), 5.0, initial_twist=(0.3, 0.0), seed=2)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert abs(a[2]) > 1e-4  # slip turns the robot ...
    assert abs(a[0] - 1.5) < 0.05  # ... a little
