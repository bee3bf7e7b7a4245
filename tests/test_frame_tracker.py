"""The VS+ frame-to-frame tracker on rendered images, and both servo methods in the closed loop."""

import numpy as np
import pytest

from ts_drake.features.frame_to_frame import FrameToFrameTracker
from ts_drake.scenario import Scenario, load_scenario
from ts_drake.sensors.camera import left_camera_pose, project_points, robot_pose_transform
from ts_drake.simulation import run
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.trajectory.desired import make_trajectory


@pytest.fixture(scope="module")
def ss():
    return make_trajectory(load_scenario(None, "{trajectory: {name: SS}}").trajectory)


def _world_points(tracked, pose):
    X_WC = robot_pose_transform(pose) @ left_camera_pose(Scenario().camera)
    return X_WC.multiply(tracked.p_C.T).T


@pytest.mark.slow
def test_kept_ids_are_the_same_points_and_a_missed_frame_breaks_every_track(camera_views, ss):
    tracker = FrameToFrameTracker(stereo_rig(Scenario().camera))
    frames, poses = [], []
    for t in np.arange(0.0, 1.0, 1 / 30):
        camera_views.set_pose(ss.pose(t))
        frames.append(tracker.process(camera_views.color(), camera_views.color("right")))
        poses.append(ss.pose(t))
    kept = [len(np.intersect1d(a.ids, b.ids)) / len(a.ids) for a, b in zip(frames, frames[1:])]
    assert np.median(kept) > 0.3
    # An id kept from one frame to the next is the same world point: the point seen in the first
    # frame projects, through the true motion, to where the second frame tracked it.
    config = Scenario().camera
    for a, b, pa, pb in zip(frames, frames[1:], poses, poses[1:]):
        common, i, j = np.intersect1d(a.ids, b.ids, return_indices=True)
        X_WC = robot_pose_transform(pb) @ left_camera_pose(config)
        u, v, _ = project_points(config, X_WC, _world_points(a, pa)[i])
        error = np.hypot(u - 0.5 - b.uv[j, 0], v - 0.5 - b.uv[j, 1])  # the tracker's pixels are OpenCV's
        # ORB keypoints jitter by about half a pixel; a wrong association is many pixels off.
        assert np.median(error) < 1.0 and np.mean(error < 3.0) > 0.9
    # A blank image (the camera covered for one frame) and every track ends: the next ids are all new.
    blank = np.full_like(camera_views.color(), 128)
    tracker.process(blank, blank)
    camera_views.set_pose(ss.pose(1.0))
    after = tracker.process(camera_views.color(), camera_views.color("right"))
    assert len(after.ids) > 100
    assert after.ids.min() > max(f.ids.max() for f in frames)
    assert after.matched == 0


def _servo_run(method, seed=0):
    text = f"{{method: {method}, trajectory: {{name: SS}}, outputs: {{replay: false, plots: false, mcap: false}}}}"
    return run(load_scenario(None, text, seed), progress=False).metrics


@pytest.mark.slow
def test_vs_plus_loses_its_features_within_a_metre():
    m = _servo_run("vs_plus")
    assert m["failed"] and "lost the features" in m["failure_reason"]
    assert 0.05 < m["servo_distance_m"] < 1.0  # the paper: about 0.4 m
    assert m["feature_lifetime_frames"] < 5.0
    assert m["sim_time_s"] < 5.0


@pytest.mark.slow
def test_ts_on_the_slam_map_servos_the_short_straight():
    m = _servo_run("ts")
    # The first pool runs out after about 3 m (seed 0); one replenishment from the SLAM pose carries on.
    assert not m["failed"] and m["replenishments"] >= 1
    assert m["servo_distance_m"] == pytest.approx(m["length_m"], rel=0.02)
    assert m["ale_cm"] < 1.5
    assert m["nf_min"] >= 2 and m["nf_mean"] > 20 and m["feature_lifetime_frames"] > 10.0
    assert 0.0 < m["control_ms_median"] < 5.0
