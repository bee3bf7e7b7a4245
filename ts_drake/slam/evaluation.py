"""How good a SLAM run was, against ground truth: ATE, drift, the largest jump, time lost, and the map points
made on walkers. Evaluation only: nothing here feeds back into the estimator."""

import typing

import numpy as np


class SlamFrameRecord(typing.NamedTuple):
    """What the metrics and benchmarks keep of one frame's SlamResult.

    Not the result itself: its arrays (ids, pixels, positions) cost ~30 KB a frame,
    which would grow a 100 m run by ~300 MB.
    """

    time: float
    timings: dict  # seconds per stage, as SlamResult.timings
    status: str  # as SlamResult.status: "initialised", "ok", "relocalised" or "lost"


def largest_jump(times, position_errors):
    """(metres, time) of the largest change of the position error vector (N x 2) between consecutive
    images: how far one estimate moved beyond, or against, the true motion since the last."""
    if len(times) < 2:
        return 0.0, float("nan")
    jumps = np.linalg.norm(np.diff(position_errors, axis=0), axis=1)
    return float(jumps.max()), float(times[1:][np.argmax(jumps)])


def time_lost(records, end_time):
    """Seconds spent lost: from each image reported lost to the next image processed (or the end)."""
    times = [r.time for r in records] + [end_time]
    return float(sum(times[i + 1] - times[i] for i, r in enumerate(records) if r.status == "lost"))


def slam_metrics(estimator, estimates, frame_records, log_times, true_poses, path_length):
    """SLAM quality of a run: ATE and drift against ground truth (no alignment), lifetime, losses, time.

    estimator: the StereoSlam; estimates: (image time, planar pose estimate) of every image; frame_records: a
    SlamFrameRecord of every frame."""
    times = np.array([t for t, _ in estimates])
    estimates = np.array([p for _, p in estimates])
    truth = np.column_stack([np.interp(times, log_times, true_poses[:, i]) for i in range(2)])
    errors = np.linalg.norm(estimates[:, :2] - truth, axis=1)
    max_jump_m, max_jump_time = largest_jump(times, estimates[:, :2] - truth)
    points = estimator.map.points
    lifetimes = points.tracked_frames[: points.count]
    timings = [r.timings for r in frame_records]
    return {
        "slam_ate_cm": 100.0 * float(np.sqrt(np.mean(errors**2))),
        "slam_drift_pct": 100.0 * float(errors[-1]) / path_length,
        "feature_lifetime_frames": float(lifetimes.mean()) if len(lifetimes) else 0.0,
        "tracking_lost": int(estimator.losses),
        "slam_max_jump_cm": 100.0 * max_jump_m,
        "slam_max_jump_time_s": max_jump_time,
        "relocalisations": sum(r.status == "relocalised" for r in frame_records),
        "time_lost_s": time_lost(frame_records, float(log_times[-1])),
        "outliers_rejected": int(estimator.outliers_rejected),
        # Frames whose first pose failed the ground robot's motion check (slam.estimator.ground_motion_check).
        "off_ground_poses": int(estimator.off_ground_poses),
        # How far the pose solved again lay from those first poses (median over the frames it was found in).
        "off_ground_shift_cm_median": 100.0 * float(np.median(estimator.off_ground_shifts or [0.0])),
        # How far the motion prior's guess was from the tracked pose (frames tracked after a tracked one).
        "slam_prediction_cm_median": 100.0 * float(np.median(estimator.prediction_errors or [0.0])),
        "slam_ms_median": 1e3 * float(np.median([t["total"] for t in timings])),
        "slam_s_total": float(np.sum([t["total"] for t in timings])),
        # Medians per stage; the back end runs on keyframes only, so also its mean per frame.
        **{f"slam_{stage}_ms_median": 1e3 * float(np.median([t.get(stage, 0.0) for t in timings]))
           for stage in ("detection", "stereo", "tracking")},
        "slam_backend_ms_per_keyframe": 1e3 * float(np.median(
            [t["backend"] for t in timings if "backend" in t] or [0.0])),
        "slam_backend_ms_mean_per_frame": 1e3 * float(np.mean([t.get("backend", 0.0) for t in timings])),
        "map_points": int(points.count),
        "keyframes": len(estimator.map.keyframes),
    }


def points_on_walkers(estimator, X_RC, log_times, true_poses, walkers):
    """(ids, walker): the map points the estimator made (those with a creation time), and for each the
    walker it was made on, or -1: the point as seen from the true camera pose of its keyframe's image, against the
    walkers as they stood then (ts_drake.world.walkers.on_walkers, with a margin of 0.1 m plus three
    stereo depth stds along the ray). X_RC: the camera in the robot frame (4 x 4). Evaluation only: the
    estimator never sees it."""
    from ts_drake.world.walkers import on_walkers

    points = estimator.map.points
    ids = np.flatnonzero(np.isfinite(points.created_s[: points.count]))
    t = points.created_s[ids]
    x, y, theta = (np.interp(t, log_times, a) for a in (true_poses[:, 0], true_poses[:, 1],
                                                          np.unwrap(true_poses[:, 2])))
    c, s = np.cos(theta), np.sin(theta)

    def in_world(p_R):  # robot-frame points (N x 3), one per pose
        return np.column_stack([x + c * p_R[:, 0] - s * p_R[:, 1], y + s * p_R[:, 0] + c * p_R[:, 1], p_R[:, 2]])

    X_RC = np.asarray(X_RC, float)
    R_RC, p_RC = X_RC[:3, :3], X_RC[:3, 3]
    p_C = points.created_p_C[ids]
    margin = 0.1 + 3.0 * np.square(p_C[:, 2]) * estimator.config.backend.disparity_sigma / estimator.rig.fx_baseline
    return ids, on_walkers(in_world(np.tile(p_RC, (len(ids), 1))), in_world(p_C @ R_RC.T + p_RC), t, walkers,
                           margin)


def walker_point_metrics(estimator, X_RC, log_times, true_poses, walkers):
    """The map points made on walkers (points_on_walkers), how many observations of them were refused as
    outliers, how many are still in the map at the end, and how many of those are stale: their walker
    has moved on since."""
    points = estimator.map.points
    ids, walker = points_on_walkers(estimator, X_RC, log_times, true_poses, walkers)
    on, left, t = walker >= 0, points.alive[ids], points.created_s[ids]
    # A point left in the map is stale when its walker has since moved away from where it was made.
    end = float(log_times[-1])
    moved = np.zeros(len(ids), bool)
    for i, path in enumerate(walkers):
        mine = walker == i
        moved[mine] = np.linalg.norm(path.positions(np.full(mine.sum(), end)) - path.positions(t[mine]), axis=1) > 0.05
    return {"walker_points": int(on.sum()), "walker_points_left": int((on & left).sum()),
            "walker_points_stale": int((on & left & moved).sum()),
            "walker_outliers_rejected": int(points.rejected[ids[on]].sum())}
