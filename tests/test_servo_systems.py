"""The feature-trajectory generator and TS controller systems, exact features, and TS in the closed loop."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from ts_drake.feature_set import FeatureSet, empty_features
from ts_drake.features.ground_truth import occluded, visible_features, wall_points
from ts_drake.scenario import Scenario, load_scenario
from ts_drake.sensors.camera import left_camera_pose, project_points, robot_pose_transform
from ts_drake.servo.controller import ServoConfig, TrajectoryServoController, servo_gain
from ts_drake.servo.generator import FeatureTrajectoryGenerator, desired_feature_set, pool_from
from ts_drake.servo.law import ServoLaw
from ts_drake.servo.supervisor import ReplenishmentConfig, ReplenishmentSupervisor
from ts_drake.simulation import run
from ts_drake.trajectory.desired import make_trajectory

CAMERA = Scenario().camera


@pytest.fixture(scope="module")
def stt():
    return make_trajectory(load_scenario(None, "{trajectory: {name: STT}}").trajectory)


@pytest.fixture(scope="module")
def points():
    return wall_points(3000, seed=0)


def test_wall_points_lie_on_wall_faces_and_walls_occlude(points):
    assert points.shape == (3000, 3)
    assert np.all((points[:, 2] > 0) & (points[:, 2] < 2.5))
    from ts_drake.world.layout import distance_to_walls

    np.testing.assert_allclose(distance_to_walls(points[:, :2]), 1e-3, atol=1e-6)
    # From the corridor, a point in a room behind the corridor wall is hidden; one in the corridor is not.
    assert occluded([0.0, 0.0], [[3.0, 5.0]])[0]
    assert not occluded([0.0, 0.0], [[3.0, 1.5]])[0]


def test_exact_features_agree_with_the_rendered_depth(camera_views, points):
    # Each visible wall point is where the renderer sees a surface at the point's depth: the
    # projection, the camera frame and the occlusion test all agree with the images.
    for pose in ([-10.0, 0.0, 0.0], [-10.0, 0.5, 0.6], [-7.5, 9.0, -1.2]):
        features = visible_features(points, np.array(pose), CAMERA)
        assert len(features) > 30
        camera_views.set_pose(pose)
        depth = camera_views.depth()
        rendered = depth[np.floor(features.uv[:, 1]).astype(int), np.floor(features.uv[:, 0]).astype(int)]
        np.testing.assert_allclose(features.depth, features.p_C[:, 2])
        error = np.abs(rendered - features.depth) / features.depth
        assert np.median(error) < 0.01
        # Far along a wall one pixel spans a long stretch of it: check the points within 8 m.
        near = features.depth < 8.0
        assert near.sum() > 20 and np.mean(error[near] < 0.05) > 0.97


def _generator_context(trajectory, features, pose, offset=0.0, config=None):
    """Supervisor and generator wired as in the diagram, fed a fixed feature set and pose."""
    builder = DiagramBuilder()
    supervisor = builder.AddSystem(ReplenishmentSupervisor(config or ReplenishmentConfig(), 30.0, offset))
    generator = builder.AddSystem(FeatureTrajectoryGenerator(trajectory, CAMERA))
    builder.Connect(supervisor.pool_output, generator.pool_input)
    builder.Connect(generator.desired_features_output, supervisor.desired_features_input)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    context = supervisor.GetMyMutableContextFromRoot(root)
    supervisor.features_input.FixValue(context, features)
    supervisor.pose_input.FixValue(context, pose)
    simulator.AdvanceTo(offset + 1e-6)
    return supervisor, generator, simulator


def test_generator_projects_its_pool_through_the_desired_camera(stt, points):
    start = stt.pose(0.0)
    features = visible_features(points, start, CAMERA, frame=0, time=0.0)
    supervisor, generator, simulator = _generator_context(stt, features, start)
    root = simulator.get_mutable_context()
    assert supervisor.pool(supervisor.GetMyContextFromRoot(root)).index == 0 and len(supervisor.pools) == 1
    context = generator.GetMyContextFromRoot(root)
    X_RC = left_camera_pose(CAMERA)
    for t in (0.0, 3.0, 7.0, 12.0, 20.0):
        simulator.get_mutable_context().SetTime(t)
        desired = generator.desired_features_output.Eval(context)
        # Independently: the pool's world points seen from the desired camera pose g*(t) X_RC.
        u, v, z = project_points(CAMERA, robot_pose_transform(stt.pose(t)) @ X_RC, features.p_M)
        inside = (z > CAMERA.near) & (u >= 0) & (u < CAMERA.width) & (v >= 0) & (v < CAMERA.height)
        np.testing.assert_array_equal(desired.ids, features.ids[inside])
        np.testing.assert_allclose(desired.uv, np.column_stack([u, v])[inside], atol=1e-6)
        np.testing.assert_allclose(desired.depth, z[inside], atol=1e-9)
        if t == 0.0:
            np.testing.assert_allclose(desired.uv, features.uv, atol=1e-6)  # S*(0) = S(0)
    # Points leave S* as the path turns away from them.
    assert len(desired.ids) < len(features.ids)


def test_generator_waits_for_a_tracked_feature_set(stt):
    empty = empty_features()
    supervisor, generator, simulator = _generator_context(stt, empty, stt.pose(0.0))
    simulator.AdvanceTo(1.0)
    root = simulator.get_context()
    assert supervisor.pool(supervisor.GetMyContextFromRoot(root)).index == -1
    assert len(generator.desired_features_output.Eval(generator.GetMyContextFromRoot(root)).ids) == 0


def _controller_step(tracked, desired, twist):
    law = ServoLaw.for_camera(CAMERA, 7.0)
    controller = TrajectoryServoController(law, rate_hz=30.0)
    context = controller.CreateDefaultContext()
    controller.features_input.FixValue(context, tracked)
    controller.desired_features_input.FixValue(context, desired)
    controller.desired_twist_input.FixValue(context, twist)
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    return values.get_vector(0).get_value(), values.get_vector(1).get_value(), controller


def test_controller_with_s_equal_to_s_star_returns_the_feedforward_exactly(stt, points):
    pose = stt.pose(5.0)
    features = visible_features(points, pose, CAMERA)
    desired = desired_feature_set(pool_from(features, pose), stt, 5.0, left_camera_pose(CAMERA), CAMERA)
    twist = stt.twist(5.0)
    command, status, controller = _controller_step(features, desired, twist)
    np.testing.assert_allclose(command, twist, atol=1e-12)
    assert status[0] == len(features) and not controller.steps[-1].fallback


@pytest.mark.parametrize("count", [0, 1])
def test_controller_falls_back_to_the_feedforward_with_too_few_features(stt, points, count):
    pose = stt.pose(5.0)
    features = visible_features(points, pose, CAMERA)
    desired = desired_feature_set(pool_from(features, pose), stt, 5.0, left_camera_pose(CAMERA), CAMERA)
    keep = slice(0, count)
    few = FeatureSet(0, 5.0, True, features.ids[keep], features.uv[keep] + 3.0, features.depth[keep],
                     features.p_C[keep], features.p_M[keep])
    command, status, controller = _controller_step(few, desired, np.array([0.3, 0.2]))
    np.testing.assert_array_equal(command, [0.3, 0.2])
    assert status[0] == count and controller.steps[-1].fallback


def test_default_gains_follow_the_paper():
    assert servo_gain(ServoConfig(), "STT", 6.0) == 7.0
    assert servo_gain(ServoConfig(), "LRU", 25.0) == 5.0
    assert servo_gain(ServoConfig(), "custom", 12.0) == 5.0
    assert servo_gain(ServoConfig(gain=3.0), "SS", 4.0) == 3.0


def test_ts_with_exact_features_tracks_stt_to_half_a_centimetre():
    # Exact features and a noise-free plant: what is left is the law's own tracking error.
    text = ("{method: ts, trajectory: {name: STT}, servo: {features: ground_truth}, plant: {slip_std: 0.0}, "
            "outputs: {replay: false, plots: false, mcap: false}}")
    m = run(load_scenario(None, text), progress=False).metrics
    assert not m["failed"]
    assert m["ale_cm"] < 0.5 and m["te_cm"] < 1.0
    assert m["nf_min"] > 50 and m["fallback_steps"] == 0
    assert m["servo_distance_m"] == pytest.approx(m["length_m"], rel=0.01)
    # Without the feedforward terms the same loop lags: eq. (13)'s feedforward earns its place.
    variant = run(load_scenario(None, text.replace("ground_truth}", "ground_truth, feedforward: false}")),
                  progress=False).metrics
    assert variant["ale_cm"] > 3 * m["ale_cm"]


def test_ts_with_exact_features_rejects_the_plant_slip():
    # With the calibrated wheel slip the feedback must do the work: a wrong sign or frame would
    # diverge, and a near-zero gain leaves the slip uncorrected.
    text = ("{method: ts, trajectory: {name: STT}, servo: {features: ground_truth, gain: %s}, "
            "outputs: {replay: false, plots: false, mcap: false}}")
    servoed = run(load_scenario(None, text % 7.0), progress=False).metrics
    open_loop = run(load_scenario(None, text % 0.01), progress=False).metrics
    assert not servoed["failed"] and servoed["ale_cm"] < 1.5
    assert open_loop["ale_cm"] > 3 * servoed["ale_cm"]
