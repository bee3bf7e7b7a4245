"""The SLAM's modules one by one, on synthetic data with known answers: the stereo measurement model, the
motion model and the command history, the search, motion-only bundle adjustment, the keyframe decision,
relocalisation and tracking's state machine."""

import cv2
import gtsam
import numpy as np
import pytest
import reference_pose_optimization  # tests/reference_pose_optimization.py
import reference_search  # tests/reference_search.py

from ts_drake.commands import CommandHistory
from ts_drake.se2 import integrate_unicycle, motion_under_commands
from ts_drake.sensors.camera_config import CameraConfig, left_camera_mount_matrix
from ts_drake.slam.bundle_adjustment import BackEndConfig
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.estimator import SlamConfig, StereoSlam
from ts_drake.slam.frame import Features
from ts_drake.slam.geometry import invert, planar_transform, transform
from ts_drake.slam.local_mapping import LocalMapper
from ts_drake.slam.map import SlamMap
from ts_drake.slam.measurement import CHI2_STEREO_95, StereoMeasurementModel
from ts_drake.slam.motion_model import MotionModel
from ts_drake.slam.pose_optimization import refine_pose_stereo
from ts_drake.slam.relocalisation import Relocaliser
from ts_drake.slam.search import match_by_projection

CAMERA = CameraConfig()
RIG = stereo_rig(CAMERA)
MOUNT = left_camera_mount_matrix(CAMERA)
MODEL = StereoMeasurementModel.of(RIG, BackEndConfig(), 1.15)


def pose(rotation_vector, translation):
    T = np.eye(4)
    T[:3, :3] = cv2.Rodrigues(np.asarray(rotation_vector, float))[0]
    T[:3, 3] = translation
    return T


def scene(n=300, seed=0):
    """Points 2-8 m in front of the identity camera, inside its view."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(2.0, 8.0, n)
    u, v = rng.uniform(40, RIG.width - 40, n), rng.uniform(40, RIG.height - 40, n)
    return RIG.backproject(u, v, z)


def observe(T_MC, points_M, descriptors):
    """The exact stereo features of map points seen from T_MC."""
    p_C = transform(invert(T_MC), points_M)
    u, v, u_right = RIG.project(p_C)
    return Features(np.column_stack([u, v]), np.zeros(len(u), int), descriptors, u_right, p_C[:, 2])


def random_descriptors(n, seed=1):
    return np.random.default_rng(seed).integers(0, 256, (n, 32), dtype=np.uint8)


# -- the stereo measurement model ---------------------------------------------------------------------------
def test_the_whitened_residual_is_the_pixel_error_over_its_scaled_sigma():
    p_C = np.array([[0.3, -0.2, 4.0], [0.1, 0.2, 2.0]])
    u, v, u_right = RIG.project(p_C)
    octave = np.array([0, 2])
    sigma, sigma_d = MODEL.sigmas(octave)
    np.testing.assert_allclose(sigma, [1.0, 1.15**2])
    np.testing.assert_allclose(sigma_d, [0.15, 0.15 * 1.15**2])
    exact = MODEL.whitened(p_C, np.column_stack([u, v]), u_right, sigma, sigma_d)
    np.testing.assert_allclose(exact, 0.0, atol=1e-9)
    # 1 px off in uL with uR measured with it (the refined match moves with the keypoint): uL's residual only.
    r = MODEL.whitened(p_C, np.column_stack([u - 1.0, v]), u_right - 1.0, sigma, sigma_d)
    np.testing.assert_allclose(r[:, 0], 1.0 / sigma)
    np.testing.assert_allclose(r[:, 2], 0.0, atol=1e-9)
    # 0.15 px off in uR alone: one disparity sigma at level 0.
    r = MODEL.whitened(p_C, np.column_stack([u, v]), u_right + 0.15, sigma, sigma_d)
    np.testing.assert_allclose(np.abs(r[:, 2]), 0.15 / sigma_d)
    # Without stereo only (uL, v) count.
    r = MODEL.whitened(p_C, np.column_stack([u, v + 2.0]), np.full(2, np.nan), sigma, sigma_d)
    np.testing.assert_allclose(r[:, 1], -2.0 / sigma)  # predicted minus measured
    assert np.all(r[:, 2] == 0.0)


def test_the_back_ends_covariance_and_trackings_whitening_are_one_model():
    """GTSAM's (uL, uR, v) covariance gives the chi-square that tracking's independent (uL, v, disparity)
    residuals give."""
    rng = np.random.default_rng(3)
    for octave in range(4):
        sigma, sigma_d = MODEL.sigmas(np.array([octave]))
        covariance = MODEL.covariance(np.int64(octave))
        for _ in range(20):
            e_left, e_v, e_disparity = rng.normal(size=3)
            e = np.array([e_left, e_left + e_disparity, e_v])  # (uL, uR, v) errors
            chi2_gtsam = e @ np.linalg.solve(covariance, e)
            chi2_tracking = (e_left / sigma[0]) ** 2 + (e_v / sigma[0]) ** 2 + (e_disparity / sigma_d[0]) ** 2
            assert chi2_gtsam == pytest.approx(chi2_tracking, rel=1e-9)


def test_observations_beyond_the_chi_square_bound_or_behind_the_camera_are_outliers():
    p_C = np.array([[0.0, 0.0, 3.0]] * 3 + [[0.0, 0.0, -3.0]])
    u, v, u_right = RIG.project(np.abs(p_C))
    bound = np.sqrt(CHI2_STEREO_95)
    uv = np.column_stack([u + [0.0, 0.99 * bound, 1.01 * bound, 0.0], v])
    outliers = MODEL.outliers(p_C, uv, u_right + [0.0, 0.99 * bound, 1.01 * bound, 0.0], np.zeros(4, int))
    assert list(outliers) == [False, False, True, True]


# -- the motion model and the command history ----------------------------------------------------------
def test_the_constant_velocity_model_carries_the_last_twist_and_stops_when_lost_too_long():
    model = MotionModel("constant_velocity", lost_extrapolation_s=0.5)
    model.start()
    T0 = pose([0.0, 0.1, 0.0], [1.0, 0.0, 2.0])
    T1 = T0 @ pose([0.0, 0.02, 0.0], [0.0, 0.0, 0.01])
    model.update(T0, T1, 1 / 30)
    step = invert(T0) @ T1
    np.testing.assert_allclose(model.predict(T1, 1 / 30, 2 / 30, False, 1 / 30), T1 @ step, atol=1e-12)
    # Lost since 1/30 s: the extrapolation runs on to 0.5 s after the last good frame, then stands still.
    at_limit = gtsam.Pose3.Expmap(model.velocity * 0.5).matrix()
    np.testing.assert_allclose(model.predict(T1, 1 / 30, 2.0, True, 1 / 30), T1 @ at_limit, atol=1e-12)
    np.testing.assert_allclose(model.predict(T1, 2.0, 3.0, True, 1 / 30), T1, atol=1e-15)
    model.stop()
    np.testing.assert_allclose(model.predict(T1, 1 / 30, 2 / 30, False, 1 / 30), T1, atol=1e-15)


def test_the_commanded_model_moves_the_camera_by_the_commands_through_its_mount():
    model = MotionModel("commanded", camera_mount=MOUNT)
    model.start()
    assert model.commanded_motion(0.0, 0.1) is None  # no command yet: the constant velocity predicts
    model.record_command(0.0, 0.3, 0.0)
    model.record_command(0.005, 0.3, 0.0)  # unchanged: not kept
    model.record_command(0.05, 0.3, 0.5)
    assert [row[0] for row in model.commands.rows] == [0.0, 0.05]
    robot = integrate_unicycle(integrate_unicycle(np.zeros(3), 0.3, 0.0, 0.05), 0.3, 0.5, 0.05)
    expected = invert(MOUNT) @ planar_transform(*robot) @ MOUNT
    np.testing.assert_allclose(model.commanded_motion(0.0, 0.1), expected, atol=1e-15)
    # The camera, 0.1 m ahead of the axle, moves forward (its z) and sideways with the turn: not the robot's motion.
    assert expected[2, 3] == pytest.approx(0.03, abs=1e-3) and expected[0, 3] < 0
    with pytest.raises(ValueError, match="slam.motion_prior"):
        MotionModel("ballistic")


def test_the_command_history_keeps_its_capacity_and_survives_a_state_vector():
    history = CommandHistory(3)
    for k in range(5):
        history.record(0.1 * k, 0.3, 0.1 * k, only_changes=False)
    assert [row[0] for row in history.rows] == pytest.approx([0.2, 0.3, 0.4])
    assert np.isnan(CommandHistory(4, history.rows).as_array()[0]).all()
    back = CommandHistory.from_array(CommandHistory(4, history.rows).as_array())
    assert back.rows == history.rows and back.capacity == 4
    assert np.array_equal(back.motion(0.25, 0.5), motion_under_commands(history.rows, 0.25, 0.5))


# -- search and motion-only bundle adjustment ---------------------------------------------------------------
def test_projection_search_matches_each_point_to_its_own_feature_one_to_one():
    points = scene(200)
    descriptors = random_descriptors(200)
    features = observe(np.eye(4), points, descriptors)
    order = np.random.default_rng(2).permutation(200)
    shuffled = Features(features.uv[order], features.octave[order], descriptors[order], features.u_right[order],
                        features.depth[order])
    fi, pi = match_by_projection(shuffled, features.uv + 3.0, descriptors, 15.0, 80)
    assert len(fi) == 200 and len(set(fi)) == 200
    assert np.array_equal(order[fi], pi)


@pytest.mark.parametrize("seed", range(20))
def test_the_compiled_projection_search_matches_what_the_kd_tree_search_matched(seed):
    """Crowded features, descriptors from a small set (many equal distances), points on and off the image."""
    rng = np.random.default_rng(seed)
    n_features, n_points = int(rng.integers(1, 800)), int(rng.integers(1, 600))
    uv = rng.uniform(0, [640, 480], (n_features, 2))
    if seed % 2:
        uv = np.round(uv)  # level-0 keypoints sit on whole pixels
    palette = rng.integers(0, 256, (6, 32), dtype=np.uint8)
    descriptors = palette[rng.integers(0, 6, n_features)]
    features = Features(uv, np.zeros(n_features, int), descriptors, np.full(n_features, np.nan), np.ones(n_features))
    point_uv = rng.uniform(-20, [660, 500], (n_points, 2))
    point_descriptors = palette[rng.integers(0, 6, n_points)] ^ rng.integers(0, 2, (n_points, 32), dtype=np.uint8)
    for radius, max_hamming in ((4.0, 80), (15.0, 80), (45.0, 20)):
        got = match_by_projection(features, point_uv, point_descriptors, radius, max_hamming)
        expected = reference_search.match_by_projection(features, point_uv, point_descriptors, radius, max_hamming)
        assert np.array_equal(got[0], expected[0]) and np.array_equal(got[1], expected[1])


def test_motion_only_bundle_adjustment_recovers_a_perturbed_pose_from_exact_stereo():
    points = scene(150)
    T_true = pose([0.01, -0.03, 0.02], [0.05, -0.02, 0.1])
    f = observe(T_true, points, random_descriptors(150))
    sigma, sigma_d = MODEL.sigmas(f.octave)
    T_start = T_true @ pose([0.01, 0.01, -0.01], [0.03, 0.0, -0.04])
    T, error = refine_pose_stereo(MODEL, T_start, points, f.uv, f.u_right, sigma, sigma_d)
    np.testing.assert_allclose(T, T_true, atol=1e-9)
    assert error.max() < 1e-6


@pytest.mark.parametrize("seed", range(10))
def test_the_compiled_motion_only_bundle_adjustment_is_the_numpy_one(seed):
    """Noisy, partly stereo observations with outliers, at every pyramid level. On these machines (OpenBLAS's
    fused multiply-adds) the two agree to the bit, which the identical-output runs rely on; anywhere they
    agree to rounding."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(6, 400))
    z = rng.uniform(0.5, 15, n)
    u, v = rng.uniform(0, 640, n), rng.uniform(0, 480, n)
    points = RIG.backproject(u, v, z)
    u_right = u - RIG.fx_baseline / z + rng.normal(size=n) * 0.2
    u_right[rng.uniform(size=n) < 0.3] = np.nan
    uv = np.column_stack([u, v]) + rng.normal(size=(n, 2))
    uv[rng.uniform(size=n) < 0.05] += 30.0
    sigma, sigma_d = MODEL.sigmas(rng.integers(0, 12, n))
    T = pose(rng.normal(size=3) * 0.05, rng.normal(size=3) * 0.1)
    got = refine_pose_stereo(MODEL, T, points, uv, u_right, sigma, sigma_d)
    expected = reference_pose_optimization.refine_pose_stereo(MODEL, T, points, uv, u_right, sigma, sigma_d)
    np.testing.assert_allclose(got[0], expected[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got[1], expected[1], rtol=1e-12, atol=1e-12)


# -- local mapping ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("since, tracked, close_tracked, close_new, expected", [
    (15, 300, 200, 0, True),  # keyframe_max_interval frames since the last keyframe
    (1, 59, 59, 0, True),  # fewer than keyframe_min_tracked tracked points
    (2, 100, 100, 0, False),  # few, but within keyframe_min_interval of the last keyframe: not yet ...
    (3, 100, 100, 0, True),  # ... then: under 70 % of the 200 tracked at the last keyframe
    (3, 150, 150, 0, False),  # 75 %, enough close points
    (3, 150, 90, 80, True),  # ORB-SLAM2's stereo rule: few close points tracked, many close ones new ...
    (1, 200, 0, 80, False),  # ... not within keyframe_min_interval ...
    (3, 200, 100, 80, False),  # ... nor with enough close points tracked ...
    (3, 150, 90, 70, False),  # ... nor without more new close ones than keyframe_close_new
])
def test_the_keyframe_decision(since, tracked, close_tracked, close_new, expected):
    mapper = LocalMapper(RIG, SlamConfig(), MODEL)
    mapper.last_keyframe_frame, mapper.last_keyframe_tracked = 10, 200
    assert mapper.needs_keyframe(10 + since, tracked, close_tracked, close_new) == expected


def test_a_keyframe_adds_the_closest_untracked_features_with_depth_as_points():
    slam_map, config = SlamMap(), SlamConfig(keyframe_target_points=50, close_depth_m=3.0)
    points = scene(120)
    features = observe(np.eye(4), points, random_descriptors(120))
    features.depth[:10] = np.nan  # no stereo: never a point
    mapper = LocalMapper(RIG, config, MODEL)
    T = pose([0.0, 0.2, 0.0], [1.0, 0.0, -1.0])
    fi, ids = mapper.insert_keyframe(slam_map, 0, 0.0, T, features, np.zeros(0, int), np.zeros(0, int))
    with_depth = np.flatnonzero(np.isfinite(features.depth))
    expected = max(int(np.sum(features.depth[with_depth] < 3.0)), 50)
    assert len(ids) == expected and not set(fi) & set(range(10))
    assert np.all(features.depth[fi] <= np.sort(features.depth[with_depth])[expected - 1])
    # The points are where the keyframe's stereo puts them, in the map frame.
    np.testing.assert_allclose(slam_map.points.position[ids], transform(T, points[fi]), atol=1e-9)
    assert mapper.last_keyframe_frame == 0 and len(slam_map.keyframes) == 1


# -- relocalisation ------------------------------------------------------------------------------------------
def _map_with_keyframes(points, descriptors, keyframes=4):
    slam_map = SlamMap()
    ids = slam_map.points.add(points, descriptors, 0)
    mapper = LocalMapper(RIG, SlamConfig(), MODEL)
    from ts_drake.slam.map import Keyframe
    for k in range(keyframes):
        f = observe(np.eye(4), points, descriptors)
        slam_map.add_keyframe(Keyframe(k, k, np.eye(4), ids, f.uv[:, 0], f.uv[:, 1], f.u_right, f.octave))
    return slam_map, mapper


@pytest.mark.parametrize("near", [True, False])
def test_relocalisation_finds_the_pose_near_the_last_one_or_anywhere_by_place_recognition(near):
    points, descriptors = scene(300), random_descriptors(300)
    slam_map, _ = _map_with_keyframes(points, descriptors)
    T_true = pose([0.0, 0.3, 0.0], [0.4, 0.0, 0.3])
    features = observe(T_true, points, descriptors)
    # The last good pose: close by, or far beyond relocalise_radius_m from every point (only place recognition).
    T_good = np.eye(4) if near else pose([0, 0, 0], [0.0, 50.0, 0.0])
    seen = []
    relocaliser = Relocaliser(RIG, SlamConfig(relocalise_globally=not near), seed=0)

    def confirm(T0):
        seen.append(T0)
        return T0, np.arange(len(features)), np.arange(len(points))

    T, fi, pids = relocaliser.relocalise(slam_map, features, T_good, confirm)
    assert T is not None and len(seen) == 1
    np.testing.assert_allclose(T, T_true, atol=1e-4)
    if not near:  # and without place recognition, nothing
        assert Relocaliser(RIG, SlamConfig(relocalise_globally=False)).relocalise(
            slam_map, features, T_good, confirm)[0] is None


# -- tracking's state machine --------------------------------------------------------------------------------
def textured_pair(disparity=8):
    """A textured wall fx B / disparity ahead, as the stereo pair sees it."""
    texture = np.random.default_rng(0).integers(0, 256, (60, 80), dtype=np.uint8)
    image = cv2.GaussianBlur(cv2.resize(texture, (RIG.width + disparity, RIG.height),
                                        interpolation=cv2.INTER_NEAREST), (3, 3), 0)
    return image[:, :-disparity], image[:, disparity:]


def test_tracking_starts_on_texture_loses_in_the_dark_and_relocalises():
    slam = StereoSlam(RIG, seed=0, camera_mount=MOUNT)
    left, right = textured_pair()
    black = np.zeros_like(left)
    assert slam.tracker.state == "not_initialised"
    assert slam.process(0, 0.0, black, black).status == "lost"
    assert slam.tracker.state == "not_initialised"  # a start in the dark: nothing to lose yet
    assert slam.process(1, 1 / 30, left, right).status == "initialised"
    assert slam.tracker.state == "ok" and slam.losses == 1
    assert slam.process(2, 2 / 30, left, right).status == "ok"
    assert slam.process(3, 3 / 30, black, black).status == "lost"
    assert slam.tracker.state == "lost" and slam.losses == 2
    back = slam.process(4, 4 / 30, left, right)
    assert back.status == "relocalised" and slam.tracker.state == "ok"
    np.testing.assert_allclose(back.T_MC, np.eye(4), atol=2e-3)
