"""The unicycle plant against closed-form motion."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from ts_drake.plant.unicycle import PlantConfig, UnicyclePlant, body_twist, slip_std_at, wheel_rates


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


def test_slip_std_is_the_patchs_inside_a_slippery_patch():
    patches = np.array([[0.0, 0.0, 2.0, 1.0, 0.05], [1.0, 0.0, 3.0, 1.0, 0.09]])
    assert slip_std_at((0.5, 0.5), 0.01, patches) == 0.05
    assert slip_std_at((1.5, 0.5), 0.01, patches) == 0.09  # the last patch holding the point
    assert slip_std_at((2.5, 1.5), 0.01, patches) == 0.01
    assert slip_std_at((0.5, 0.5), 0.01, np.zeros((0, 5))) == 0.01


def test_a_robot_slips_only_on_the_slippery_patch():
    # Straight at 0.3 m/s from x = 0 with no slip outside a patch over 1 <= x < 4 whose slip std is 0.05.
    config = PlantConfig(slip_std=0.0)
    builder = DiagramBuilder()
    plant = builder.AddSystem(UnicyclePlant(config, 0, (0.0, 0.0, 0.0), (0.3, 0.0), [[1.0, -1.0, 4.0, 1.0, 0.05]]))
    source = builder.AddSystem(ConstantVectorSource(np.array([0.3, 0.0])))
    builder.Connect(source.get_output_port(), plant.command_input)
    simulator = Simulator(builder.Build())
    context = plant.GetMyContextFromRoot(simulator.get_context())
    x, slip = [], []
    for k in range(1, int(20.0 / config.time_step)):
        simulator.AdvanceTo(k * config.time_step)
        state = context.get_discrete_state(0).value()
        x.append(state[0])
        slip.append(state[5:7].copy())
    x, slip = np.array(x), np.array(slip)
    assert np.all(slip[x < 1.0] == 0.0)
    settled = (x > 1.0 + 0.3 * 3 * config.slip_correlation_time) & (x < 4.0)  # three correlation times in
    assert np.std(slip[settled]) == pytest.approx(0.05, rel=0.35)
    assert np.all(np.abs(slip[x > 4.0 + 0.3 * 10 * config.slip_correlation_time]) < 0.05 * 1e-3)
