"""Sensor disturbances: seeded fates per frame, their rates, what reaches the estimator and when."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from ts_drake.diagram import build_loop
from ts_drake.disturbances import DisturbanceConfig, blackout_seconds
from ts_drake.feature_set import FeatureSet
from ts_drake.scenario import Scenario, ScenarioError, load_scenario, world_sdf
from ts_drake.sensors.faults import calibration_scales, expose, frame_fate, miscalibrated, rotation_blur
from ts_drake.servo.controller import TrajectoryServoController
from ts_drake.servo.generator import DesiredFeatures
from ts_drake.servo.law import ServoLaw
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.system import time_lost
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
    simulator = Simulator(loop.diagram)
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
    controller = TrajectoryServoController(law, 30.0, offset=0.02)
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
    simulator = Simulator(loop.diagram)
    simulator.Initialize()
    simulator.AdvanceTo(0.21)
    slam = loop.slam
    assert len(slam.frame_records) == 7 and all(r.status != "lost" for r in slam.frame_records)
    assert slam.robot_twist_input.HasValue(slam.GetMyContextFromRoot(simulator.get_context()))


def test_after_a_blackout_ts_replenishes_from_the_recovered_pose():
    # TS on SS with a 0.5 s horizon, so that segments end on their own, and both cameras black
    # from 0.6 to 1.2 s: no pool is made from the lost feature sets, and the first pool after the
    # light is posed with the relocalised estimate of its image, within 2 cm of the truth.
    text = ("{method: ts, trajectory: {name: SS}, replenishment: {horizon_s: 0.5}, outputs: {replay: false}, "
            "disturbances: {blackouts: [[0.6, 1.2]]}}")
    scenario = load_scenario(None, text)
    loop = build_loop(scenario)
    simulator = Simulator(loop.diagram)
    simulator.AdvanceTo(2.0)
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


def test_the_slam_judges_its_map_points_by_the_scenes_walkers():
    # The SLAM system holds the walkers that the cameras render (for metrics.json's walker_points).
    scenario = load_scenario(None, "{method: ts, trajectory: {name: STT}, outputs: {replay: false}, "
                                   "disturbances: {walkers: 2}}")
    walkers = build_loop(scenario).slam.walkers
    again = walker_paths(make_trajectory(scenario.trajectory), floor_plan(world_sdf(scenario)), 2,
                         scenario.random_seed)
    assert [w.crossing_time for w in walkers] == [w.crossing_time for w in again]
    assert build_loop(load_scenario(None, "{method: ts, trajectory: {name: STT}}")).slam.walkers == []
