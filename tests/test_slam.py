"""The stereo SLAM estimator on rendered images: depth, persistent ids, faults, determinism, latency."""

import cv2
import numpy as np
import pytest
from scipy.spatial import cKDTree

from ts_drake.diagram import build_loop
from ts_drake.scenario import Scenario, load_scenario, world_sdf
from ts_drake.sensors.camera import CameraConfig, left_camera_pose, robot_pose_transform
from ts_drake.simulation import simulator_for
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.estimator import SlamConfig, StereoSlam
from ts_drake.slam.evaluation import walker_point_metrics
from ts_drake.slam.frontend import FrontEnd, FrontEndConfig
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.views import CameraViews
from ts_drake.world.walkers import walker_paths

MOUNT = left_camera_pose(Scenario().camera).GetAsMatrix4()  # the left camera on the robot


def slam_on_the_robot(rig, config=None):
    """The estimator as the robot runs it: its ground motion check knows the camera's mount."""
    return StereoSlam(rig, config, camera_mount=MOUNT)


@pytest.fixture(scope="module")
def rig():
    return stereo_rig(Scenario().camera)


@pytest.fixture(scope="module")
def lru():
    return make_trajectory(load_scenario(None, "{trajectory: {name: LRU}}").trajectory)


def bilinear(image, u, v):
    """Bilinear interpolation at OpenCV pixel coordinates."""
    u0, v0 = np.floor(u).astype(int), np.floor(v).astype(int)
    a, b = u - u0, v - v0
    return ((1 - a) * (1 - b) * image[v0, u0] + a * (1 - b) * image[v0, u0 + 1] + (1 - a) * b * image[v0 + 1, u0]
            + a * b * image[v0 + 1, u0 + 1])


def test_stereo_depth_matches_rendered_depth(camera_views, rig, lru):
    frontend = FrontEnd(rig, FrontEndConfig())
    errors = []
    for t in np.arange(6.0, 70.0, 8.0):
        camera_views.set_pose(lru.pose(t))
        gray = [cv2.cvtColor(camera_views.color(side), cv2.COLOR_RGB2GRAY) for side in ("left", "right")]
        f = frontend.process(*gray)
        ok = np.isfinite(f.depth) & (f.uv[:, 0] < rig.width - 1) & (f.uv[:, 1] < rig.height - 1)
        # Inverse depth is linear across a plane, so interpolate it at the sub-pixel keypoint.
        truth = 1.0 / bilinear(1.0 / camera_views.depth(), f.uv[ok, 0], f.uv[ok, 1])
        band = (truth > 1.0) & (truth < 5.0)
        errors.append(np.abs(f.depth[ok][band] - truth[band]) / truth[band])
    errors = np.concatenate(errors)
    assert len(errors) > 300
    assert np.median(errors) < 0.02


def _run(slam, views, poses, start=0, times=None):
    results = []
    for k, pose in enumerate(poses):
        views.set_pose(pose)
        t = times[k] if times is not None else (start + k) / 30.0
        results.append(slam.process(start + k, t, views.color(), views.color("right")))
    return results


@pytest.mark.slow
def test_ids_persist_and_are_recovered_after_leaving_the_view(camera_views, rig):
    # In a room: turn 80 deg left at 0.5 rad/s (the first view leaves the image), then back.
    x, y = -7.5, 9.0
    yaws = np.concatenate([np.linspace(0.0, 1.4, 84), np.linspace(1.4, 0.0, 84)])
    slam = slam_on_the_robot(rig)
    results = _run(slam, camera_views, [(x, y, yaw) for yaw in yaws])
    assert all(r.tracking for r in results)
    first, turned, last = set(results[0].ids), set(results[83].ids), set(results[-1].ids)
    assert len(first) > 100
    # Consecutive frames keep their ids.
    overlaps = [len(set(a.ids) & set(b.ids)) / max(len(a.ids), 1) for a, b in zip(results, results[1:])]
    assert np.median(overlaps) > 0.6
    # At the far end of the turn the first view is gone ...
    assert len(first & turned) < 0.1 * len(first)
    # ... and back where it started, its points that the map kept (culling drops the rarely found
    # ones) are found again under their old ids.
    kept = [i for i in first if slam.map.points.alive[i]]
    assert len(kept) > 0.5 * len(first)
    assert len(first & last) > 0.9 * len(kept)
    recovered = np.isin(results[-1].ids, list(first))
    u, v, _ = rig.project(results[-1].p_C[recovered])
    assert np.median(np.hypot(u - results[-1].uv[recovered, 0], v - results[-1].uv[recovered, 1])) < 1.0


@pytest.mark.slow
def test_pose_and_points_agree_with_ground_truth_on_a_short_path(camera_views, rig):
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SS}}").trajectory)
    times = np.arange(0.0, 4.0, 1 / 30)
    slam = slam_on_the_robot(rig)
    results = _run(slam, camera_views, [g.pose(t) for t in times], times=times)
    X_RC = left_camera_pose(Scenario().camera).GetAsMatrix4()
    X_WM = robot_pose_transform(g.pose(0.0)).GetAsMatrix4() @ X_RC
    truth = [np.linalg.inv(X_WM) @ robot_pose_transform(g.pose(t)).GetAsMatrix4() @ X_RC for t in times]
    errors = np.array([np.linalg.norm(r.T_MC[:3, 3] - T[:3, 3]) for r, T in zip(results, truth)])
    assert np.sqrt(np.mean(errors**2)) < 0.02
    # Tracked points, on the first frame and the last: their depth is their z in the camera, and
    # they project to where they were tracked, within their keypoint's precision (scale^octave px):
    # ids, pixels and points stay aligned.
    frontend = FrontEnd(rig, FrontEndConfig())
    for k in (0, -1):
        r = results[k]
        np.testing.assert_allclose(r.depth, r.p_C[:, 2])
        camera_views.set_pose(g.pose(times[k]))
        features = frontend.process(*[cv2.cvtColor(camera_views.color(side), cv2.COLOR_RGB2GRAY)
                                      for side in ("left", "right")])
        distance, keypoint = cKDTree(features.uv).query(r.uv)
        assert np.all(distance == 0)  # a tracked pixel is a keypoint of its frame
        u, v, _ = rig.project(r.p_C)
        precision = frontend.config.scale_factor ** features.octave[keypoint]
        assert np.median(np.hypot(u - r.uv[:, 0], v - r.uv[:, 1]) / precision) < 1.0


def test_bad_images_are_reported(rig):
    slam = slam_on_the_robot(rig)
    grey = np.full((rig.height, rig.width, 3), 128, np.uint8)
    with pytest.raises(ValueError, match="left image is 320x240, expected 640x480"):
        slam.process(0, 0.0, np.zeros((240, 320, 3), np.uint8), grey)
    with pytest.raises(ValueError, match="type float64, expected uint8"):
        slam.process(0, 0.0, grey.astype(float), grey)
    with pytest.raises(ValueError, match="right image .* or a depth image"):
        slam.process(0, 0.0, grey)
    # A textureless view: reported lost, no crash.
    result = slam.process(0, 0.0, grey, grey)
    assert result.status == "lost" and not result.tracking and len(result.ids) == 0
    assert slam.losses == 1


def test_a_start_in_the_dark_is_not_a_relocalisation(camera_views, rig):
    # The first two images black (a blackout at t = 0): the map starts on the third, and the images after
    # it are tracked as usual, not relocalised (the ground motion check runs on them).
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SWT}}").trajectory)
    slam = slam_on_the_robot(rig)
    black = np.zeros((rig.height, rig.width, 3), np.uint8)
    statuses = [slam.process(k, k / 30, black, black).status for k in range(2)]
    for k in range(2, 6):
        camera_views.set_pose(g.pose(k / 30))
        statuses.append(slam.process(k, k / 30, camera_views.color(), camera_views.color("right")).status)
    assert statuses == ["lost", "lost", "initialised", "ok", "ok", "ok"]
    assert slam.losses == 1 and len(slam.prediction_errors) == 3


def test_dropped_frames_and_a_blank_view_mid_run(camera_views, rig):
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SWT}}").trajectory)
    slam = slam_on_the_robot(rig)
    frames = [0, 1, 2, 3, 6, 7, 8]  # frames 4 and 5 were dropped
    results = _run(slam, camera_views, [g.pose(k / 30) for k in frames], times=[k / 30 for k in frames])
    assert all(r.tracking for r in results)
    grey = np.full((rig.height, rig.width, 3), 128, np.uint8)
    blank = slam.process(9, 9 / 30, grey, grey)
    assert blank.status == "lost"
    camera_views.set_pose(g.pose(10 / 30))
    back = slam.process(10, 10 / 30, camera_views.color(), camera_views.color("right"))
    assert back.status == "relocalised" and slam.losses == 1


def test_same_images_same_estimates(camera_views, rig, lru):
    poses = [lru.pose(20.0 + k / 30) for k in range(12)]
    a = _run(slam_on_the_robot(rig), camera_views, poses)
    b = _run(slam_on_the_robot(rig), camera_views, poses)
    for ra, rb in zip(a, b):
        np.testing.assert_array_equal(ra.T_MC, rb.T_MC)
        np.testing.assert_array_equal(ra.ids, rb.ids)


def test_estimates_are_published_exactly_one_latency_after_their_image():
    scenario = load_scenario(None, "{method: slam, trajectory: {name: SS}, slam: {latency: 0.02}, "
                                   "outputs: {replay: false}}")
    loop = build_loop(scenario)
    simulator = simulator_for(loop, scenario)
    simulator.Initialize()
    slam = loop.slam
    period = 1 / scenario.camera.rate_hz
    for k in (2, 3):
        image_time = k * period
        simulator.AdvanceTo(image_time + 0.02 - 1e-6)
        context = slam.GetMyContextFromRoot(simulator.get_context())
        assert slam.features_output.Eval(context).frame == k - 1
        simulator.AdvanceTo(image_time + 0.02)
        context = slam.GetMyContextFromRoot(simulator.get_context())
        features = slam.features_output.Eval(context)
        assert features.frame == k and features.time == pytest.approx(image_time)
        assert features.tracking and len(features.ids) > 100
        np.testing.assert_allclose(slam.pose_output.Eval(context), slam.estimates[k][1])


@pytest.mark.slow
def test_rgbd_mode_tracks_with_the_depth_image(rig):
    from ts_drake.scenario import world_sdf
    from ts_drake.world.views import CameraViews

    views = CameraViews(world_sdf(Scenario()), CameraConfig(mode="rgbd"))
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SWT}}").trajectory)
    times = np.arange(0.0, 3.0, 1 / 30)
    slam = slam_on_the_robot(rig)
    X_RC = left_camera_pose(Scenario().camera).GetAsMatrix4()
    X_WM = robot_pose_transform(g.pose(0.0)).GetAsMatrix4() @ X_RC
    errors = []
    for k, t in enumerate(times):
        views.set_pose(g.pose(t))
        result = slam.process(k, t, views.color(), depth=views.depth())
        assert result.tracking
        truth = np.linalg.inv(X_WM) @ robot_pose_transform(g.pose(t)).GetAsMatrix4() @ X_RC
        errors.append(np.linalg.norm(result.T_MC[:3, 3] - truth[:3, 3]))
    assert np.sqrt(np.mean(np.square(errors))) < 0.02


@pytest.mark.slow
def test_back_end_lowers_the_error_of_front_end_only_tracking(vtk_camera_views, rig, lru):
    camera_views = vtk_camera_views  # its bound (half the error) was measured on VTK's images
    # LRU from 12 s to 25 s (the end of the 7.5 m straight, into the turn) with pixel noise:
    # without bundle adjustment the map degrades as the room's far wall comes closer. Measured
    # at a234bd9: ATE 1.20 cm with it, 4.03 cm without (from 0 s: 1.10 and 4.09 cm, twice the time).
    from ts_drake.sensors.frame_grabber import add_pixel_noise
    from ts_drake.slam.estimator import SlamConfig

    with_ba, without_ba = slam_on_the_robot(rig), slam_on_the_robot(rig, SlamConfig())
    without_ba.config.backend.enabled = False
    X_RC = left_camera_pose(Scenario().camera).GetAsMatrix4()
    X_WM = robot_pose_transform(lru.pose(12.0)).GetAsMatrix4() @ X_RC
    errors = {True: [], False: []}
    for k, t in enumerate(np.arange(12.0, 25.0, 1 / 30)):
        camera_views.set_pose(lru.pose(t))
        rng = np.random.default_rng([1, k])
        left = add_pixel_noise(camera_views.color(), 4.0, rng)
        right = add_pixel_noise(camera_views.color("right"), 4.0, rng)
        truth = np.linalg.inv(X_WM) @ robot_pose_transform(lru.pose(t)).GetAsMatrix4() @ X_RC
        for enabled, slam in ((True, with_ba), (False, without_ba)):
            errors[enabled].append(np.linalg.norm(slam.process(k, t, left, right).T_MC[:3, 3] - truth[:3, 3]))
    ate = {enabled: np.sqrt(np.mean(np.square(e))) for enabled, e in errors.items()}
    assert ate[True] < 0.05
    assert ate[True] < 0.5 * ate[False]


def test_largest_jump_is_the_change_of_the_error_between_images():
    from ts_drake.slam.evaluation import largest_jump

    times = np.arange(10) / 30.0
    errors = np.tile([0.02, -0.01], (10, 1))  # a constant offset is no jump
    errors[6:] += [0.3, 0.4]  # the estimate leaps 50 cm away from the truth at image 6
    errors[8:] -= [0.0, 0.1]
    jump, when = largest_jump(times, errors)
    assert jump == pytest.approx(0.5) and when == pytest.approx(times[6])
    assert largest_jump(times[:1], errors[:1])[0] == 0.0


def test_the_pose_follows_the_last_frame_not_an_inconsistent_copy_of_the_scene(camera_views, rig):
    # The mechanism of the long templates' one-frame jumps: after a turn, the map holds the same
    # corners twice, made at two drifts (older points re-seen, and newer ones). Here every point
    # gets a copy displaced as a 1 deg / 6 cm older drift would place it (LZZ's was 0.96 deg and
    # 12 cm), with the exact descriptor; the originals' descriptors are 12 bits off, so a
    # whole-map search prefers the copies. The pose must still come from the last frame's points
    # (with the whole map searched first, it moved 5.8 cm and tracked 97 % copies).
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SS}}").trajectory)
    times = np.arange(0.0, 1.2, 1 / 30)
    slam = slam_on_the_robot(rig)
    results = _run(slam, camera_views, [g.pose(t) for t in times[:-1]], times=times[:-1])
    assert all(r.tracking for r in results)
    points = slam.map.points
    ids = points.alive_ids
    T = results[-1].T_MC
    c, angle = T[:3, 3], np.radians(1.0)
    R_y = np.array([[np.cos(angle), 0, np.sin(angle)], [0, 1, 0], [-np.sin(angle), 0, np.cos(angle)]])
    R = T[:3, :3] @ R_y @ T[:3, :3].T  # about the camera's vertical, through its centre
    copies = (points.position[ids] - c) @ R.T + c + T[:3, :3] @ np.array([0.06, 0.0, 0.0])
    copy_ids = points.add(copies, points.descriptor[ids].copy(), len(slam.map.keyframes) - 1)
    points.descriptor[ids, :2] ^= np.array([0xFF, 0x0F], np.uint8)
    camera_views.set_pose(g.pose(times[-1]))
    last = slam.process(len(times) - 1, times[-1], camera_views.color(), camera_views.color("right"))
    # The estimate moves as the camera does, to within a centimetre, and tracks the originals.
    X_RC = left_camera_pose(Scenario().camera).GetAsMatrix4()
    true_step = [robot_pose_transform(g.pose(t)).GetAsMatrix4() @ X_RC for t in times[-2:]]
    true_motion = np.linalg.inv(true_step[0]) @ true_step[1]
    estimated_motion = np.linalg.inv(T) @ last.T_MC
    assert np.linalg.norm(estimated_motion[:3, 3] - true_motion[:3, 3]) < 0.01
    assert len(last.ids) > 100
    assert np.isin(last.ids, copy_ids).mean() < 0.1


def _truth_in_map(first_pose, poses):
    """True left-camera poses T_MC for robot poses, in the map frame of a run that began at first_pose."""
    X_RC = left_camera_pose(Scenario().camera).GetAsMatrix4()
    X_WM = robot_pose_transform(first_pose).GetAsMatrix4() @ X_RC
    return [np.linalg.inv(X_WM) @ robot_pose_transform(pose).GetAsMatrix4() @ X_RC for pose in poses]


@pytest.mark.slow
def test_a_kidnapped_camera_relocalises_by_place_recognition(camera_views, rig):
    # Map a room while turning 70 deg left and back, then black frames for 1 s while the camera is
    # turned 60 deg left, where the constant-velocity prediction cannot find it. The search near the
    # last good pose is narrowed to nothing here: without place recognition it stays lost for 1 s,
    # with it, it relocalises at once.
    x, y = -7.5, 9.0
    yaws = np.concatenate([np.linspace(0.0, 1.2, 60), np.linspace(1.2, 0.0, 60)])
    slam = slam_on_the_robot(rig, SlamConfig(relocalise_radius_m=1e-3, relocalise_globally=False))
    assert all(r.tracking for r in _run(slam, camera_views, [(x, y, yaw) for yaw in yaws]))
    black = np.zeros((rig.height, rig.width, 3), np.uint8)
    frame = len(yaws)
    for k in range(30):
        assert not slam.process(frame + k, (frame + k) / 30, black, black).tracking
    camera_views.set_pose((x, y, 1.05))
    left, right = camera_views.color(), camera_views.color("right")
    frame += 30
    for k in range(30):
        assert not slam.process(frame + k, (frame + k) / 30, left, right).tracking
    slam.config.relocalise_globally = True
    frame += 30
    r = slam.process(frame, frame / 30, left, right)
    assert r.status == "relocalised"
    truth = _truth_in_map((x, y, 0.0), [(x, y, 1.05)])[0]
    assert np.linalg.norm(r.T_MC[:3, 3] - truth[:3, 3]) < 0.05
    rotation = r.T_MC[:3, :3].T @ truth[:3, :3]
    assert np.degrees(np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1))) < 1.0
    assert len(r.ids) > 50


@pytest.mark.slow
def test_after_a_blackout_during_motion_the_slam_relocalises_within_a_second(camera_views, rig):
    # SS with both cameras black from 1.5 to 2.5 s while the robot keeps moving along it (30 cm).
    g = make_trajectory(load_scenario(None, "{trajectory: {name: SS}}").trajectory)
    times = np.arange(0.0, 3.5, 1 / 30)
    slam = slam_on_the_robot(rig)
    black = np.zeros((rig.height, rig.width, 3), np.uint8)
    results = []
    for k, t in enumerate(times):
        if 1.5 <= t < 2.5:
            results.append(slam.process(k, t, black, black))
            continue
        camera_views.set_pose(g.pose(t))
        results.append(slam.process(k, t, camera_views.color(), camera_views.color("right")))
    dark = (times >= 1.5) & (times < 2.5)
    assert not any(r.tracking for r, d in zip(results, dark) if d)
    first = next(k for k, t in enumerate(times) if t >= 2.5 and results[k].tracking)
    assert times[first] - 2.5 < 1.0 and results[first].status == "relocalised"
    truth = _truth_in_map(g.pose(0.0), [g.pose(t) for t in times])
    errors = [np.linalg.norm(r.T_MC[:3, 3] - T[:3, 3]) for r, T in zip(results[first:], truth[first:])]
    assert max(errors) < 0.05
    assert slam.losses == 1
    # While blind the published pose goes on at the last velocity for lost_extrapolation_s (0.5 s) after
    # the last tracked image, then stands: on the straight, 15 frames' steps in all, not 16.
    good = max(k for k, t in enumerate(times) if t < 1.5)
    lost = [r.T_MC[:3, 3] for r, d in zip(results, dark) if d]
    step = np.linalg.norm(lost[1] - lost[0])
    # The last tracked step, whatever its jitter about the true 10.4 mm (0.31 m/s at 30 Hz): 4.9 mm here.
    assert step == pytest.approx(np.linalg.norm(results[good].T_MC[:3, 3] - results[good - 1].T_MC[:3, 3]), rel=1e-3)
    assert step > 0.002
    standing = [k for k in range(1, len(lost)) if np.linalg.norm(lost[k] - lost[k - 1]) < 1e-12]
    assert standing and times[good] + 0.5 < times[good + 1 + standing[0]] <= times[good] + 0.5 + 1 / 30 + 1e-9
    travelled = np.linalg.norm(lost[-1] - results[good].T_MC[:3, 3])
    assert travelled == pytest.approx(step * 0.5 * 30, rel=1e-3)


@pytest.mark.slow
def test_back_at_the_start_of_a_loop_place_recognition_finds_its_first_keyframes(vtk_camera_views, rig):
    camera_views = vtk_camera_views  # its bounds (15 and 8 cm) were measured on VTK's images
    # A 1 m radius circle in the NW room at 0.6 rad/s. Both cameras are black over the last 70 deg
    # of the loop and the search near the last good pose is narrowed to nothing, so when light
    # returns at the start place, facing as at the start, only place recognition over all keyframes
    # can find the camera, on the loop's first keyframes.
    cx, cy, radius, rate = -7.5, 9.0, 1.0, 0.6
    times = np.arange(0.0, 2 * np.pi / rate + 0.5, 1 / 30)
    poses = [(cx + radius * np.sin(rate * t), cy - radius * np.cos(rate * t), rate * t) for t in times]
    dark = (times >= 2 * np.pi / rate - np.radians(70) / rate) & (times < 2 * np.pi / rate)
    slam = slam_on_the_robot(rig, SlamConfig(relocalise_radius_m=1e-3))
    black = np.zeros((rig.height, rig.width, 3), np.uint8)
    results = []
    for k, (t, pose) in enumerate(zip(times, poses)):
        if dark[k]:
            results.append(slam.process(k, t, black, black))
            continue
        camera_views.set_pose(pose)
        results.append(slam.process(k, t, camera_views.color(), camera_views.color("right")))
    light = np.nonzero(dark)[0][-1] + 1
    assert all(r.tracking for r in results[:np.nonzero(dark)[0][0]])
    assert not any(r.tracking for r in results[light - 1:light])
    found = next(k for k in range(light, len(times)) if results[k].tracking)
    truth = _truth_in_map(poses[0], poses)
    error = lambda k: np.linalg.norm(results[k].T_MC[:3, 3] - truth[k][:3, 3])  # noqa: E731
    drift = error(np.nonzero(dark)[0][0] - 1)
    print(f"loop: relocalised {times[found] - times[light]:.2f} s after light, "
          f"{sum(r.status == 'relocalised' for r in results)} relocalisation(s), "
          f"error {100 * drift:.2f} cm before the blackout, {100 * error(found):.2f} cm after")
    assert times[found] - times[light] < 1.0 and results[found].status == "relocalised"
    assert sum(r.status == "relocalised" for r in results) == 1 and slam.losses == 1
    # Most points it found again were made in the loop's first second, 300 frames earlier.
    first_second = max(kf.index for kf in slam.map.keyframes if kf.frame < 30)
    assert np.mean(slam.map.points.first_keyframe[results[found].ids] <= first_second) > 0.5
    # The right place: PnP on the first keyframes' points gives the pose to 1 cm. But no loop
    # closure follows, so the map now holds the start's scene twice, at the start's drift and at
    # the loop's (5 cm): the keyframe made at once is pulled by bundle adjustment to 12 cm, and the
    # next frames' poses lie between the two copies, 1-6 cm off (docs/disturbances.md).
    rotation = results[found].T_MC[:3, :3].T @ truth[found][:3, :3]
    assert np.degrees(np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1))) < 1.0
    assert error(found) < 0.15 and max(error(k) for k in range(found + 1, len(times))) < 0.08


@pytest.mark.slow
def test_points_made_on_a_walker_leave_the_map_and_do_not_move_the_pose(rig):
    # LRU's first walker crosses the corridor ahead (ts_drake.world.walkers), seen at 15 Hz from the
    # desired poses, from 0.5 s before it sets off to 0.5 s after it stops; and the same views without it.
    scenario = load_scenario(None, "{trajectory: {name: LRU}, disturbances: {walkers: 3}}")
    g = make_trajectory(scenario.trajectory)
    walker = walker_paths(g, floor_plan(world_sdf(scenario)), 3, scenario.random_seed)[0]
    times = np.arange(walker.crossing_time - walker.reach - 0.5, walker.crossing_time + walker.reach + 0.5, 1 / 15)
    poses = np.array([g.pose(t) for t in times])
    truth = _truth_in_map(poses[0], poses)
    runs = {}
    for walkers in ([walker], []):
        views, slam = CameraViews(world_sdf(scenario), walkers=walkers), slam_on_the_robot(rig)
        errors = []
        for k, (t, T) in enumerate(zip(times, truth)):
            views.set_time(t)
            views.set_pose(poses[k])
            result = slam.process(k, t, views.color(), views.color("right"))
            assert result.tracking
            errors.append(np.linalg.norm(result.T_MC[:3, 3] - T[:3, 3]))
        counts = walker_point_metrics(slam, left_camera_pose(scenario.camera).GetAsMatrix4(), times, poses, [walker])
        runs[bool(walkers)] = counts, max(errors)
    (seen, error), (unseen, error_without) = runs[True], runs[False]
    # The SLAM makes points on the walker, and the test finds them (and next to none without it: static points
    # that lie where the walker would be, 8 against 327; at most 2 on the world before its textures were turned) ...
    assert seen["walker_points"] > 100 and unseen["walker_points"] < 0.05 * seen["walker_points"]
    # ... but the walker has moved on from each before the next frames: none is left in the map, and
    # the poses are as good as without the walker.
    assert seen["walker_points_left"] == 0
    assert error < error_without + 0.01


@pytest.mark.slow
def test_the_ground_motion_check_keeps_a_close_walker_from_moving_the_pose(rig):
    # LRU's third walker crosses 1.4 m ahead while every static point is beyond 5 m (45.2-49.2 s), seen
    # at 30 Hz from the desired poses, the map started 1.0 and 1.6 s after the walker sets off. A sideways
    # slide with the turn that holds the far points explains the walker's points, so ORB-SLAM2's tracking
    # can follow the walker (whether it does depends on the start and the images: both these starts do on
    # VTK's, by 45 and 15 cm, by 30 cm or more on the world before its textures were turned; on the default
    # engine's, by 8 and 19 cm then). A ground robot cannot slide.
    scenario = load_scenario(None, "{trajectory: {name: LRU}, disturbances: {walkers: 3}}")
    g = make_trajectory(scenario.trajectory)
    walker = walker_paths(g, floor_plan(world_sdf(scenario)), 3, scenario.random_seed)[2]
    views = CameraViews(world_sdf(scenario), CameraConfig(renderer="vtk"), walkers=[walker])
    worst = {}
    for after in (1.0, 1.6):
        times = np.arange(walker.crossing_time - walker.reach + after, walker.crossing_time + walker.reach + 0.1,
                          1 / 30)
        poses = np.array([g.pose(t) for t in times])
        truth = _truth_in_map(poses[0], poses)
        slams = {check: slam_on_the_robot(rig, SlamConfig(ground_motion_check=check)) for check in (False, True)}
        errors = {check: [] for check in slams}
        for k, (t, T) in enumerate(zip(times, truth)):
            views.set_time(t)
            views.set_pose(poses[k])
            left, right = views.color(), views.color("right")  # one render, both estimators
            for check, slam in slams.items():
                errors[check].append(np.linalg.norm(slam.process(k, t, left, right).T_MC[:3, 3] - T[:3, 3]))
        for check, slam in slams.items():
            worst[after, check] = max(errors[check])
            assert (slam.off_ground_poses > 0) == check
            assert 0 < len(slam.off_ground_shifts) <= slam.off_ground_poses or not check
    # Without the check the walker pulls the pose by more than 25 cm from one start at least, and the check
    # halves the worst error from each.
    assert max(worst[after, False] for after in (1.0, 1.6)) > 0.25, worst
    assert all(worst[after, True] < 0.5 * worst[after, False] for after in (1.0, 1.6)), worst
    # With the check: below 6 cm on an Intel Xeon host, 7.3 cm with the same code on an AMD EPYC one (what
    # differs is not known: docs/testing.md, "Numbers that depend on the host").
    assert max(worst[after, True] for after in (1.0, 1.6)) < 0.1, worst


def test_a_ground_motion_check_without_the_mount_is_refused(rig):
    with pytest.raises(ValueError, match="ground_motion_check needs the camera's mount"):
        StereoSlam(rig, SlamConfig(ground_motion_check=True))
