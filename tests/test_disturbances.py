"""Sensor disturbances: seeded fates per frame, their rates, what reaches the estimator and when."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from ts_drake.diagram import build_loop
from ts_drake.disturbances import DisturbanceConfig, blackout_seconds
from ts_drake.feature_set import FeatureSet
from ts_drake.scenario import Scenario, ScenarioError, load_scenario, world_sdf
from ts_drake.sensors.camera import intrinsic_matrix, left_camera_pose, project_camera_points
from ts_drake.sensors.faults import (
    FrameFate,
    believed_intrinsics,
    calibration_scales,
    expose,
    frame_fate,
    miscalibrated,
    received_images,
    rotation_blur,
)
from ts_drake.sensors.pose_sources import GroundTruthPoseAtImages, GroundTruthPoseConfig
from ts_drake.servo.controller import TrajectoryServoController
from ts_drake.servo.feature_trajectory import desired_features
from ts_drake.servo.generator import NO_DESIRED_FEATURES, DesiredFeatures, FeaturePool
from ts_drake.servo.law import ServoLaw
from ts_drake.servo.supervisor import ReplenishmentConfig, ReplenishmentSupervisor
from ts_drake.simulation import simulator_for
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.evaluation import time_lost
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.walkers import walker_paths


@pytest.mark.parametrize("text, message", [
    ("{frame_drop_prob: 1.5}", "disturbances.frame_drop_prob must be a probability in [0, 1], got 1.5"),
    ("{latency_spike_prob: -0.1}", "disturbances.latency_spike_prob must be a probability in [0, 1]"),
    ("{latency_spike_s: 0}", "disturbances.latency_spike_s must be a positive number [s], got 0"),
    ("{blackouts: [[3, 1]]}", "disturbances.blackouts[0] must be [t0, t1] with 0 <= t0 < t1 [s]"),
    ("{blackouts: [[1, 2], [4]]}", "disturbances.blackouts[1] must be [t0, t1]"),
    ("{exposure_gain_std: -1}", "disturbances.exposure_gain_std must be >= 0"),
    ("{calibration_error_pct: 60}", "disturbances.calibration_error_pct must be in [0, 50) %, got 60"),
    ("{slip_patches: [[0, 0, 1, 1]]}", "disturbances.slip_patches[0] must be [x0, y0, x1, y1, slip_std]"),
    ("{slip_patches: [[2, 0, 1, 1, 0.05]]}",
     "with x0 < x1, y0 < y1 [m] and slip_std >= 0, got [2.0, 0.0, 1.0, 1.0, 0.05]"),
    ("{textureless: [[0, 0, 1]]}", "disturbances.textureless[0] must be [x0, y0, x1, y1] with x0 < x1, y0 < y1"),
    ("{motion_blur: true, exposure_s: 0.5}", "disturbances.exposure_s must be in (0, 0.1] s, got 0.5"),
    ("{frame_drops: 0.1}", "unknown scenario field 'disturbances.frame_drops'"),
])
def test_bad_values_are_one_line_errors_naming_the_field(text, message):
    with pytest.raises(ScenarioError) as error:
        load_scenario(None, f"{{disturbances: {text}}}")
    assert message in str(error.value) and "\n" not in str(error.value)


def test_a_sensor_disturbance_without_an_estimator_is_an_error():
    for text, message in (
            ("{method: po, disturbances: {frame_drop_prob: 0.1}}",
             "disturbances.frame_drop_prob acts between the cameras and an estimator, and method po has none"),
            ("{method: ts, servo: {features: ground_truth}, disturbances: {motion_blur: true}}",
             "disturbances.motion_blur acts between the cameras and an estimator, and method ts with "
             "servo.features ground_truth has none")):
        with pytest.raises(ScenarioError) as error:
            load_scenario(None, text)
        assert message in str(error.value) and "\n" not in str(error.value)
    # The world's and the plant's disturbances act on any method.
    load_scenario(None, "{method: po, disturbances: {walkers: 3, slip_patches: [[0, 0, 1, 1, 0.05]]}}")


def test_the_defaults_disturb_nothing():
    config = Scenario().disturbances
    image = np.full((4, 4, 3), 100, np.uint8)
    for k in range(50):
        fate = frame_fate(config, 0, k, k / 30)
        assert not fate.dropped and fate.stall_s == 0 and not fate.dark and fate.gain == 1.0
        assert expose(image, fate) is image
    np.testing.assert_array_equal(calibration_scales(config, 0), [1.0, 1.0, 1.0])


def test_drops_and_stalls_come_at_their_rates_from_the_seed_alone():
    config = DisturbanceConfig(frame_drop_prob=0.1, latency_spike_prob=0.05, latency_spike_s=0.1)
    n = 6000
    fates = [frame_fate(config, 3, k, k / 30) for k in range(n)]
    dropped = np.array([f.dropped for f in fates])
    stalled = np.array([f.stall_s > 0 for f in fates])
    # Within 4 binomial standard deviations of the stated probabilities.
    assert abs(dropped.mean() - 0.1) < 4 * np.sqrt(0.1 * 0.9 / n)
    assert abs(stalled.mean() - 0.05) < 4 * np.sqrt(0.05 * 0.95 / n)
    assert all(f.stall_s == 0.1 for f in fates if f.stall_s > 0)
    # Independent streams: a stall is as likely on a dropped frame as on any other.
    assert abs(stalled[dropped].mean() - 0.05) < 4 * np.sqrt(0.05 * 0.95 / dropped.sum())
    # A frame's fate depends on (seed, frame) only: the same in any order, another with another seed.
    assert [frame_fate(config, 3, k, k / 30) for k in reversed(range(100))][::-1] == fates[:100]
    other = np.array([frame_fate(config, 4, k, k / 30).dropped for k in range(n)])
    assert (other != dropped).sum() > 0.1 * n


def test_exposure_gain_is_lognormal_and_saturates():
    config = DisturbanceConfig(exposure_gain_std=0.3)
    gains = np.array([frame_fate(config, 0, k, 0.0).gain for k in range(4000)])
    assert np.std(np.log(gains)) == pytest.approx(0.3, rel=0.05)
    assert abs(np.mean(np.log(gains))) < 0.02
    image = np.array([[[10, 100, 250]]], np.uint8)
    fate = frame_fate(config, 0, int(np.argmax(gains)), 0.0)  # the brightest frame: gain > 2
    assert fate.gain > 2
    np.testing.assert_array_equal(expose(image, fate), [[[np.rint(10 * fate.gain), 255, 255]]])


def test_blackouts_cover_their_intervals():
    config = DisturbanceConfig(blackouts=[[1.0, 2.0], [1.5, 3.0], [10.0, 20.0]])
    assert frame_fate(config, 0, 30, 1.0).dark and frame_fate(config, 0, 89, 2.97).dark
    assert not frame_fate(config, 0, 90, 3.0).dark
    assert np.all(expose(np.full((2, 2, 3), 200, np.uint8), frame_fate(config, 0, 30, 1.0)) == 0)
    assert blackout_seconds(config, 12.0) == pytest.approx(2.0 + 2.0)  # overlaps once, clipped to the run


def test_calibration_error_scales_the_estimators_camera():
    config = DisturbanceConfig(calibration_error_pct=1.0)
    rig = stereo_rig(Scenario().camera)
    wrong = miscalibrated(rig, config, 7)
    scales = np.array([wrong.fx / rig.fx, wrong.fy / rig.fy, wrong.baseline / rig.baseline])
    np.testing.assert_allclose(np.abs(scales - 1.0), 0.01)
    np.testing.assert_allclose(scales, calibration_scales(config, 7), rtol=1e-12)
    assert (wrong.cx, wrong.cy, wrong.width, wrong.height) == (rig.cx, rig.cy, rig.width, rig.height)
    signs = {tuple(np.sign(calibration_scales(config, seed) - 1)) for seed in range(20)}
    assert len(signs) > 2  # the signs come from the seed


def _measured_by_miscalibrated_stereo(camera, scales, n=50):
    """(pixels from the true camera, the points a rig with fx, fy, B scaled by `scales` triangulates from them)."""
    sx, sy, sb = scales
    K = intrinsic_matrix(camera)
    rng = np.random.default_rng(3)
    p_true = np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-1, 1, n), rng.uniform(2, 8, n)])
    u, v, z = project_camera_points(camera, p_true)
    z_b = z * sx * sb  # the disparity d = fx B / Z, read as depth fx_b B_b / d
    return np.column_stack([u, v]), np.column_stack([(u - K[0, 2]) / (sx * K[0, 0]) * z_b,
                                                     (v - K[1, 2]) / (sy * K[1, 1]) * z_b, z_b])


def test_the_servo_projects_pools_with_the_estimators_calibration():
    # A pool measured by the miscalibrated rig, projected back with the same belief, gives S* = S at the
    # pool's own pose; with the true intrinsics it would be 1 % of (u - cx) off, an error no robot sees.
    camera = Scenario().camera
    config = DisturbanceConfig(calibration_error_pct=1.0)
    scales = calibration_scales(config, 0)
    uv, p_C = _measured_by_miscalibrated_stereo(camera, scales)
    X_RC, pose, K = left_camera_pose(camera), np.array([1.0, 2.0, 0.3]), intrinsic_matrix(camera)
    K_b, baseline_b = believed_intrinsics(camera, config, 0)
    u, v, _, _ = desired_features(p_C, pose, pose, X_RC, camera, K=K_b)
    np.testing.assert_allclose(np.column_stack([u, v]), uv, atol=1e-9)
    u_true, _, _, _ = desired_features(p_C, pose, pose, X_RC, camera)
    np.testing.assert_allclose(u_true - K[0, 2], (uv[:, 0] - K[0, 2]) / scales[0], rtol=1e-9)
    assert np.abs(u_true - uv[:, 0]).max() > 1.0
    # In the diagram the law and the generator use the estimator's own rig, and the generator's S* of such
    # a pool at its pose is S.
    loop = build_loop(load_scenario(None, "{method: ts, trajectory: {name: SS}, outputs: {replay: false}, "
                                          "disturbances: {calibration_error_pct: 1.0}}"))
    rig, law = loop.slam.estimator.rig, loop.controller.law
    assert (law.K[0, 0], law.K[1, 1], law.baseline) == pytest.approx((rig.fx, rig.fy, rig.baseline), rel=1e-12)
    assert baseline_b == pytest.approx(rig.baseline, rel=1e-12)
    generator = loop.diagram.GetSubsystemByName("feature_trajectory_generator")
    context = generator.CreateDefaultContext()
    context.SetTime(0.0)
    ids = np.arange(len(uv))
    generator.pool_input.FixValue(context, FeaturePool(0, 0.0, loop.trajectory.pose(0.0), ids, p_C))
    desired = generator.desired_features_output.Eval(context)
    np.testing.assert_allclose(desired.uv, uv[desired.ids], atol=1e-9)
    assert len(desired.ids) > 40
    # Without the error nothing changes: the camera's own intrinsics.
    exact = build_loop(load_scenario(None, "{method: ts, trajectory: {name: SS}, outputs: {replay: false}}"))
    np.testing.assert_array_equal(exact.controller.law.K, K)


def test_the_read_noise_comes_after_the_blur_and_the_gain():
    # A flat grey pair, blurred at a fast turn and brightened 1.5x: what the estimator receives has the
    # gained mean and the stated noise; blurring the noise first would average it down (to ~1.3 grey
    # levels at 0.38 rad/s), and a gain after it would scale it.
    grey = np.full((480, 640, 3), 100, np.uint8)
    K = np.array([[381.4, 0, 319.5], [0, 381.4, 239.5], [0, 0, 1]])
    fate = FrameFate(False, 0.0, False, 1.5)
    left, right = received_images(grey, grey, fate, 2.0, 7, 11, (K, [0.0, -0.38, 0.0], 0.01))
    for image in (left, right):
        assert image.mean() == pytest.approx(150.0, abs=0.05)
        assert image[40:-40, 40:-40].std() == pytest.approx(2.0, rel=0.03)
    assert not np.array_equal(left, right)  # each image its own draws
    again = received_images(grey, grey, fate, 2.0, 7, 11, (K, [0.0, -0.38, 0.0], 0.01))
    np.testing.assert_array_equal(again[0], left)  # the same frame of the same seed, the same noise
    # No noise, no gain, no blur: the rendered pair itself.
    plain = received_images(grey, None, FrameFate(False, 0.0, False, 1.0), 0.0, 7, 11)
    assert plain[0] is grey and plain[1] is None


def test_ts_po_poses_each_feature_set_at_its_image():
    # The ground truth of a replenishment is the pose of the image whose features are published: a set
    # held over a dropped frame, or published late, is posed at its image, not at the latest tick.
    sensor = GroundTruthPoseAtImages(GroundTruthPoseConfig(rate_hz=30.0), seed=0, history=4)
    context = sensor.CreateDefaultContext()

    def tick(k):
        context.SetTime(k / 30)
        sensor.true_pose_input.FixValue(context, [float(k), 0.5 * k, 0.0])
        context.SetDiscreteState(sensor.EvalUniquePeriodicDiscreteUpdate(context).value(0))

    def pose_of(frame):
        features = FeatureSet(frame, frame / 30, True, np.zeros(0, int), np.zeros((0, 2)), np.zeros(0),
                              np.zeros((0, 3)), np.zeros((0, 3)))
        sensor.features_input.FixValue(context, features)
        return sensor.pose_output.Eval(context)

    for k in range(6):
        tick(k)
    np.testing.assert_array_equal(pose_of(5), [5.0, 2.5, 0.0])
    np.testing.assert_array_equal(pose_of(3), [3.0, 1.5, 0.0])  # two ticks late
    assert np.all(np.isnan(pose_of(1)))  # older than the history of 4
    # Without a pose of its image the supervisor takes no pool, and takes it on the next set that has one.
    supervisor = ReplenishmentSupervisor(ReplenishmentConfig(), 30.0)
    simulator = Simulator(supervisor)
    sup = simulator.get_mutable_context()
    ids = np.arange(20)
    features = FeatureSet(7, 7 / 30, True, ids, np.zeros((20, 2)), np.ones(20), np.ones((20, 3)), np.ones((20, 3)))
    supervisor.features_input.FixValue(sup, features)
    supervisor.desired_features_input.FixValue(sup, NO_DESIRED_FEATURES)
    supervisor.pose_input.FixValue(sup, np.full(3, np.nan))
    simulator.AdvanceTo(0.05)  # two updates
    assert supervisor.pool(sup).index == -1 and not supervisor.pools
    supervisor.pose_input.FixValue(sup, [7.0, 3.5, 0.0])
    simulator.AdvanceTo(0.08)
    assert supervisor.pool(sup).index == 0
    np.testing.assert_array_equal(supervisor.pool(sup).pose, [7.0, 3.5, 0.0])


def test_time_lost_runs_from_each_lost_image_to_the_next_processed_one():
    class Record:
        def __init__(self, time, status):
            self.time, self.status = time, status

    records = [Record(0.0, "ok"), Record(0.1, "lost"), Record(0.2, "lost"), Record(0.5, "relocalised"),
               Record(0.6, "lost")]
    assert time_lost(records, 1.0) == pytest.approx(0.4 + 0.4)


def test_dropped_and_stalled_frames_in_the_slam_loop():
    # With seed 0 and these rates frame 3 of SS stalls 0.1 s and frame 5 is dropped (frame_fate
    # says which): frame 3 is published 0.1 s after its latency, frames 4 and 6 arrive while the
    # estimator is busy and are skipped, and until then the published estimate is the one before.
    text = ("{method: slam, trajectory: {name: SS}, slam: {latency: 0.02}, outputs: {replay: false}, "
            "disturbances: {frame_drop_prob: 0.2, latency_spike_prob: 0.2, latency_spike_s: 0.1}}")
    scenario = load_scenario(None, text)
    period = 1 / scenario.camera.rate_hz
    fates = [frame_fate(scenario.disturbances, 0, k, k * period) for k in range(12)]
    stall = next(k for k in range(2, 12) if fates[k].stall_s > 0 and not fates[k].dropped)
    loop = build_loop(scenario)
    simulator = simulator_for(loop, scenario)
    simulator.Initialize()
    slam = loop.slam
    frames = []
    for step in range(1, int((stall * period + 0.2) / 0.005)):
        simulator.AdvanceTo(step * 0.005)
        frames.append(slam.features_output.Eval(slam.GetMyContextFromRoot(simulator.get_context())).frame)
    times = np.arange(1, len(frames) + 1) * 0.005
    published = {}
    for t, frame in zip(times, frames):
        published.setdefault(frame, t)
    processed = sorted(k for k in published if k >= 0)
    # Every processed frame appears one latency after its image, the stalled one 0.1 s later still.
    for k in processed:
        delay = 0.02 + (0.1 if k == stall else 0.0)
        assert published[k] == pytest.approx(k * period + delay, abs=0.005 + 1e-9)
    # Dropped frames never appear; frames that arrive during the stall do not either.
    busy_until = stall * period + 0.12
    expected = [k for k in range(stall + 6) if not fates[k].dropped
                and not (stall * period < k * period < busy_until)]
    assert processed[:len(expected)] == expected[:len(processed)]
    counts = slam.fault_counts
    assert counts["latency_spikes"] >= 1 and counts["frames_dropped"] >= 1 and counts["frames_skipped"] >= 1


def test_the_servo_law_applies_the_feedforward_to_a_stale_feature_set():
    law = ServoLaw.for_camera(Scenario().camera, 7.0)
    controller = TrajectoryServoController(law, rate_hz=30.0, offset_s=0.02)
    context = controller.CreateDefaultContext()
    context.SetTime(1.02)
    rng = np.random.default_rng(0)
    uv = rng.uniform(100, 500, (20, 2))
    depth = rng.uniform(2, 5, 20)
    ids = np.arange(20)
    p = np.column_stack([uv, depth])
    desired = DesiredFeatures(1.02, 0, ids, uv + 5.0, depth)
    controller.desired_features_input.FixValue(context, desired)
    controller.desired_twist_input.FixValue(context, np.array([0.3, 0.1]))
    for image_time, stale in ((1.0, False), (1.0 - 1 / 30, True)):
        controller.features_input.FixValue(context, FeatureSet(0, image_time, True, ids, uv, depth, p, p))
        command = controller.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).get_value()
        assert controller.steps[-1].fallback == stale
        assert (np.allclose(command, [0.3, 0.1])) == stale


def test_rotation_blur_smears_along_the_turn_by_its_length():
    # A vertical white line on black, seen by a camera turning left (about its -y axis): the blurred
    # line spreads over fx * w * exposure pixels (at the image centre) to its left, where the line was
    # earlier in the exposure, keeping its total brightness; turning right smears it to the right; no
    # turn, no blur.
    K = np.array([[400.0, 0, 319.5], [0, 400.0, 239.5], [0, 0, 1]])
    image = np.zeros((480, 640), np.uint8)
    image[:, 320] = 250
    w, exposure = 1.0, 0.02  # 8 px at the centre
    row = rotation_blur(image, K, [0.0, -w, 0.0], exposure)[240].astype(float)
    lit = np.flatnonzero(row > 0)
    assert lit.max() - lit.min() == pytest.approx(400 * w * exposure, abs=1.5)
    assert row.sum() == pytest.approx(250.0, rel=0.05)
    assert lit.max() <= 321 and lit.mean() < 320
    other = rotation_blur(image, K, [0.0, w, 0.0], exposure)[240]
    assert np.flatnonzero(other > 0).mean() - 320 == pytest.approx(-(lit.mean() - 320), abs=0.5)
    assert rotation_blur(image, K, [0.0, 0.0, 0.0], exposure) is image


def test_motion_blur_in_the_loop_follows_the_robots_yaw_rate():
    scenario = load_scenario(None, "{method: slam, trajectory: {name: STT}, outputs: {replay: false}, "
                                   "disturbances: {motion_blur: true, exposure_s: 0.02}}")
    loop = build_loop(scenario)
    simulator = simulator_for(loop, scenario)
    simulator.Initialize()
    simulator.AdvanceTo(0.21)
    slam = loop.slam
    assert len(slam.frame_records) == 7 and all(r.status != "lost" for r in slam.frame_records)
    assert slam.robot_twist_input.HasValue(slam.GetMyContextFromRoot(simulator.get_context()))


def _run_loop(text, seconds):
    """(scenario, loop, simulator) of the scenario text, simulated for `seconds`."""
    scenario = load_scenario(None, text)
    loop = build_loop(scenario)
    simulator = simulator_for(loop, scenario)
    simulator.AdvanceTo(seconds)
    return scenario, loop, simulator


@pytest.mark.slow
def test_after_a_blackout_ts_replenishes_from_the_recovered_pose():
    # TS on SS with a 0.5 s horizon, so that segments end on their own, and both cameras black
    # from 0.6 to 1.2 s: no pool is made from the lost feature sets, and the first pool after the
    # light is posed with the relocalised estimate of its image, within 2 cm of the truth.
    text = ("{method: ts, trajectory: {name: SS}, replenishment: {horizon_s: 0.5}, outputs: {replay: false}, "
            "disturbances: {blackouts: [[0.6, 1.2]]}}")
    scenario, loop, simulator = _run_loop(text, 2.0)
    slam, supervisor, latency = loop.slam, loop.supervisor, scenario.slam.latency
    records = slam.frame_records
    relocalised = next(r.time for r in records if r.time >= 1.2 and r.status == "relocalised")
    assert relocalised < 1.2 + 1.0 and all(r.status == "lost" for r in records if 0.6 <= r.time < 1.2)
    times = [r.time for r in supervisor.replenishments]
    assert not any(0.6 + latency < t < relocalised for t in times)
    k, after = next((k, r) for k, r in enumerate(supervisor.replenishments) if r.time > relocalised)
    # The pose it took is the estimate of the latest image published by then: a tracked one.
    image_time, estimate = [e for e in slam.estimates if e[0] + latency <= after.time + 1e-9][-1]
    assert next(r.status for r in records if r.time == image_time) in ("ok", "relocalised")
    np.testing.assert_array_equal(after.pose, estimate)
    truth = loop.pose_log.FindLog(simulator.get_context())
    sample = np.argmin(np.abs(truth.sample_times() - image_time))
    print(f"replenished at {after.time:.3f} s from the image of {image_time:.3f} s (relocalised {relocalised:.3f} s),"
          f" {100 * np.linalg.norm(after.pose[:2] - truth.data()[:2, sample]):.2f} cm from the truth")
    assert np.linalg.norm(after.pose[:2] - truth.data()[:2, sample]) < 0.02
    pool = supervisor.pools[k + 1]
    assert pool.time == image_time
    np.testing.assert_array_equal(pool.pose, after.pose)


@pytest.mark.slow
def test_ts_po_in_the_loop_poses_its_pools_at_their_images_under_drops_and_stalls():
    # TS+PO on SS with short segments, 10 % of the frames dropped and half of them stalled 0.1 s: some
    # pools are taken from a feature set published late. Each is posed at the true pose of its own image
    # (within a plant step's travel), not at the latest camera tick (3 cm on).
    text = ("{method: ts_po, trajectory: {name: SS}, replenishment: {horizon_s: 0.2}, outputs: {replay: false}, "
            "disturbances: {frame_drop_prob: 0.1, latency_spike_prob: 0.5}}")
    scenario, loop, simulator = _run_loop(text, 2.0)
    supervisor, period, latency = loop.supervisor, 1 / scenario.camera.rate_hz, scenario.slam.latency
    truth = loop.pose_log.FindLog(simulator.get_context())
    times, poses = truth.sample_times(), truth.data()
    late = [r for r, pool in zip(supervisor.replenishments, supervisor.pools[1:])
            if pool.time + latency < r.time - 0.5 * period]
    assert len(supervisor.pools) >= 5 and late
    for pool in supervisor.pools:
        at_image = [np.interp(pool.time, times, poses[i]) for i in range(2)]
        assert np.linalg.norm(pool.pose[:2] - at_image) < 0.003


def test_the_slam_judges_its_map_points_by_the_scenes_walkers():
    # The SLAM system holds the walkers that the cameras render (for metrics.json's walker_points).
    scenario = load_scenario(None, "{method: ts, trajectory: {name: STT}, outputs: {replay: false}, "
                                   "disturbances: {walkers: 2}}")
    walkers = build_loop(scenario).slam.walkers
    again = walker_paths(make_trajectory(scenario.trajectory), floor_plan(world_sdf(scenario)), 2,
                         scenario.random_seed)
    assert [w.crossing_time for w in walkers] == [w.crossing_time for w in again]
    assert build_loop(load_scenario(None, "{method: ts, trajectory: {name: STT}}")).slam.walkers == []
