"""SlamEstimatorSystem: the SLAM estimator as an image feature source with modelled latency.

Each image is processed when it is taken and its estimate published one latency
later (see ImageFeatureSource). The map lives in the estimator object, outside
the context; it is reset when a simulation starts.
"""

import typing
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ts_drake.disturbances import DisturbanceConfig
from ts_drake.feature_set import FeatureSet, Published
from ts_drake.se2 import motion_under_commands
from ts_drake.sensors.camera import CameraConfig, left_camera_pose, robot_pose_transform
from ts_drake.sensors.faults import miscalibrated
from ts_drake.sensors.image_source import ImageFeatureSource
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.estimator import SlamConfig, StereoSlam


@dataclass
class SlamSystemConfig:
    # Delay from an image's capture to the publication of its estimate [s] (paper: ~0.028);
    # must be shorter than the frame period.
    latency: float = 0.028
    # The estimator: front end, tracking, mapping and back end.
    estimator: SlamConfig = field(default_factory=SlamConfig)
    # How tracking predicts a frame's pose: "constant_velocity" (the last velocity, as ORB-SLAM2) or
    # "commanded" (the motion of the robot's commands since the last frame, through the camera mount:
    # TS+'s coupling of the controller to the SLAM).
    motion_prior: str = "constant_velocity"


MOTION_PRIORS = ("constant_velocity", "commanded")


class SlamFrameRecord(typing.NamedTuple):
    """What the metrics and benchmarks keep of one frame's SlamResult.

    Not the result itself: its arrays (ids, pixels, positions) cost ~30 KB a frame,
    which would grow a 100 m run by ~300 MB.
    """

    time: float
    timings: dict  # seconds per stage, as SlamResult.timings
    status: str  # as SlamResult.status: "initialised", "ok", "relocalised" or "lost"


def planar(X):
    """(x, y, yaw) of a RigidTransform."""
    R = X.rotation().matrix()
    return np.array([X.translation()[0], X.translation()[1], np.arctan2(R[1, 0], R[0, 0])])


COMMANDS_KEPT = 64  # command changes kept: 2 s at 30 Hz, beyond any time the estimator goes without a frame


class SlamEstimatorSystem(ImageFeatureSource):
    """The stereo (or RGB-D) SLAM as an image feature source: tracked map points and the pose estimate.

    .. pydrake_system::

        name: SlamEstimatorSystem
        input_ports:
        - left_image
        - right_image (stereo)
        - depth_image (rgbd)
        - robot_twist (with motion blur)
        - command (with the commanded motion prior)
        output_ports:
        - pose_estimate
        - features

    The map frame M is the left camera at the first tracked image; its place in
    the world is fixed from the robot's start pose (the robot knows where it
    starts, as odometry does), so estimates are comparable with ground truth.
    """

    def __init__(self, camera: CameraConfig, config: SlamSystemConfig, start_pose, seed,
                 disturbances: DisturbanceConfig | None = None, command_period_s=0.005):
        super().__init__(camera, config.latency, start_pose, seed, disturbances)
        # With the commanded motion prior: the command the plant applies, read at the plant's period
        # (it changes only there for the plant), kept as (start time, v, w) rows outside the context.
        self.command_input = None
        self._commands = []
        if config.motion_prior == "commanded":
            self.command_input = self.DeclareVectorInputPort("command", 2)
            self.DeclarePeriodicPublishEvent(command_period_s, 0.0, self._record_command)
        rig = miscalibrated(stereo_rig(camera), disturbances or DisturbanceConfig(), seed)
        self._X_RC = left_camera_pose(camera)
        self.estimator = StereoSlam(rig, config.estimator, seed, camera_mount=self._X_RC.GetAsMatrix4())
        self._X_WM = None  # the map frame in the world, fixed when the map starts
        self.frame_records = []  # a SlamFrameRecord of every frame, for metrics and benchmarks (not state)
        self.estimates = []  # (image time, planar pose estimate) of every image
        self.lost_images = 0  # images reported lost (not state: for the failure monitor and metrics)
        self._recorded_keyframes = 0  # keyframes in the last map snapshot of `recording`
        self.walkers = ()  # the scene's WalkerPaths, to judge its map points by (metrics only, never estimation)

    def map_points_in_world(self):
        """Positions of the live map points in the world frame (N x 3)."""
        if self._X_WM is None:
            return np.zeros((0, 3))
        points = self.estimator.map.points
        return self._X_WM.multiply(points.position[points.alive_ids].T).T

    @property
    def initialised(self):
        """Whether the estimator has started its map."""
        return self.estimator.T_good is not None

    def lost_fraction(self):
        """The fraction of the images so far that the estimator reported lost, black images (blackouts,
        all lost) left out."""
        dark = self.fault_counts.get("dark_frames", 0)
        return (self.lost_images - dark) / max(len(self.frame_records) - dark, 1)

    def seconds_without_pose(self, t):
        """How long before `t` the estimator last tracked an image (since the start, before it initialised);
        0 while it tracks."""
        estimator = self.estimator
        if estimator.T_good is not None and not estimator.lost:
            return 0.0
        return t - (estimator.last_good_time if estimator.last_good_time is not None else 0.0)

    def metrics(self, log):
        slam = slam_metrics(self, log.times, log.actual, log.trajectory.length) if self.estimates else {}
        if self.walkers and self.estimates:
            slam.update(walker_point_metrics(self.estimator, self._X_RC, log.times, log.actual, self.walkers))
        return {**slam, **super().metrics(log)}

    def reset_source(self):
        self.estimator.reset()
        self._commands.clear()
        self.frame_records.clear()
        self.estimates.clear()
        self.lost_images = 0
        self._recorded_keyframes = 0
        self._X_WM = None

    def record(self, frame, result, publish_time):
        """The image and its features, and the map as it stands whenever this image added a keyframe."""
        super().record(frame, result, publish_time)
        keyframes = len(self.estimator.map.keyframes)
        if keyframes != self._recorded_keyframes and self._X_WM is not None:
            self._recorded_keyframes = keyframes
            self.recording.add_map(publish_time, keyframes, self.map_points_in_world())

    def _record_command(self, context):
        v, w = self.command_input.Eval(context)
        if not self._commands or (self._commands[-1][1], self._commands[-1][2]) != (v, w):
            self._commands.append((context.get_time(), v, w))
            del self._commands[:-COMMANDS_KEPT]

    def _commanded_motion(self, time_s):
        """T_prev_curr of the left camera from the estimator's last frame to `time_s` under the commands."""
        last = self.estimator.last_time
        if self.command_input is None or last is None or not self._commands:
            return None
        X_R = robot_pose_transform(motion_under_commands(self._commands, last, time_s))
        return (self._X_RC.inverse() @ X_R @ self._X_RC).GetAsMatrix4()

    def process(self, frame, latest):
        result = self.estimator.process(frame.index, frame.time, frame.left, frame.right, frame.depth,
                                        motion=self._commanded_motion(frame.time))
        self.lost_images += not result.tracking
        self.frame_records.append(SlamFrameRecord(result.time, result.timings, result.status))
        if self._X_WM is None and result.tracking:
            # Anchor the map where the robot believes it is when the map starts.
            self._X_WM = robot_pose_transform(latest.pose) @ self._X_RC
        if self._X_WM is None:
            pose = latest.pose
        else:
            X_MC = RigidTransform(RotationMatrix.ProjectToRotationMatrix(result.T_MC[:3, :3]), result.T_MC[:3, 3])
            pose = planar(self._X_WM @ X_MC @ self._X_RC.inverse())
        self.estimates.append((frame.time, pose))
        features = FeatureSet(frame.index, frame.time, result.tracking, result.ids, result.uv + 0.5, result.depth,
                              result.p_C, result.p_M)
        return Published(frame.time, pose, features)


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


def slam_metrics(system: SlamEstimatorSystem, log_times, true_poses, path_length):
    """SLAM quality of a run: ATE and drift against ground truth (no alignment), lifetime, losses, time."""
    times = np.array([t for t, _ in system.estimates])
    estimates = np.array([p for _, p in system.estimates])
    truth = np.column_stack([np.interp(times, log_times, true_poses[:, i]) for i in range(2)])
    errors = np.linalg.norm(estimates[:, :2] - truth, axis=1)
    max_jump_m, max_jump_time = largest_jump(times, estimates[:, :2] - truth)
    points = system.estimator.map.points
    lifetimes = points.tracked_frames[: points.count]
    timings = [r.timings for r in system.frame_records]
    return {
        "slam_ate_cm": 100.0 * float(np.sqrt(np.mean(errors**2))),
        "slam_drift_pct": 100.0 * float(errors[-1]) / path_length,
        "feature_lifetime_frames": float(lifetimes.mean()) if len(lifetimes) else 0.0,
        "tracking_lost": int(system.estimator.losses),
        "slam_max_jump_cm": 100.0 * max_jump_m,
        "slam_max_jump_time_s": max_jump_time,
        "relocalisations": sum(r.status == "relocalised" for r in system.frame_records),
        "time_lost_s": time_lost(system.frame_records, float(log_times[-1])),
        "outliers_rejected": int(system.estimator.outliers_rejected),
        # Frames whose first pose failed the ground robot's motion check (slam.estimator.ground_motion_check).
        "off_ground_poses": int(system.estimator.off_ground_poses),
        # How far the pose solved again lay from those first poses (median over the frames it was found in).
        "off_ground_shift_cm_median": 100.0 * float(np.median(system.estimator.off_ground_shifts or [0.0])),
        # How far the motion prior's guess was from the tracked pose (frames tracked after a tracked one).
        "slam_prediction_cm_median": 100.0 * float(np.median(system.estimator.prediction_errors or [0.0])),
        "slam_ms_median": 1e3 * float(np.median([t["total"] for t in timings])),
        "slam_s_total": float(np.sum([t["total"] for t in timings])),
        # Medians per stage; the back end runs on keyframes only, so also its mean per frame.
        **{f"slam_{stage}_ms_median": 1e3 * float(np.median([t.get(stage, 0.0) for t in timings]))
           for stage in ("detection", "stereo", "tracking")},
        "slam_backend_ms_per_keyframe": 1e3 * float(np.median(
            [t["backend"] for t in timings if "backend" in t] or [0.0])),
        "slam_backend_ms_mean_per_frame": 1e3 * float(np.mean([t.get("backend", 0.0) for t in timings])),
        "map_points": int(points.count),
        "keyframes": len(system.estimator.map.keyframes),
    }


def points_on_walkers(estimator: StereoSlam, X_RC, log_times, true_poses, walkers):
    """(ids, walker): the map points the estimator made (those with a creation time), and for each the
    walker it was made on, or -1: the point as seen from the true camera pose of its keyframe's image, against the
    walkers as they stood then (ts_drake.world.walkers.on_walkers, with a margin of 0.1 m plus three
    stereo depth stds along the ray). Evaluation only: the estimator never sees it."""
    from ts_drake.world.walkers import on_walkers

    points = estimator.map.points
    ids = np.flatnonzero(np.isfinite(points.created_s[: points.count]))
    t = points.created_s[ids]
    x, y, theta = (np.interp(t, log_times, a) for a in (true_poses[:, 0], true_poses[:, 1],
                                                          np.unwrap(true_poses[:, 2])))
    c, s = np.cos(theta), np.sin(theta)

    def in_world(p_R):  # robot-frame points (N x 3), one per pose
        return np.column_stack([x + c * p_R[:, 0] - s * p_R[:, 1], y + s * p_R[:, 0] + c * p_R[:, 1], p_R[:, 2]])

    R_RC, p_RC = X_RC.rotation().matrix(), X_RC.translation()
    p_C = points.created_p_C[ids]
    margin = 0.1 + 3.0 * np.square(p_C[:, 2]) * estimator.config.backend.disparity_sigma / estimator.rig.fx_baseline
    return ids, on_walkers(in_world(np.tile(p_RC, (len(ids), 1))), in_world(p_C @ R_RC.T + p_RC), t, walkers,
                           margin)


def walker_point_metrics(estimator: StereoSlam, X_RC, log_times, true_poses, walkers):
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
