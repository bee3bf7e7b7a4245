"""SlamEstimatorSystem: the SLAM estimator (estimator.py) as a Drake image feature source with modelled
latency: the only module of ts_drake.slam that needs Drake.

Each image is processed when it is taken and its estimate published one latency
later (see ImageFeatureSource). The map lives in the estimator object, outside
the context; it is reset when a simulation starts.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ts_drake.checks import positive, require
from ts_drake.disturbances import DisturbanceConfig
from ts_drake.feature_set import FeatureSet, Published
from ts_drake.ranges import closed
from ts_drake.sensors.camera import CameraConfig, left_camera_pose, robot_pose_transform
from ts_drake.sensors.faults import miscalibrated
from ts_drake.sensors.image_source import ImageFeatureSource
from ts_drake.slam.camera_model import stereo_rig
from ts_drake.slam.estimator import SlamConfig, StereoSlam
from ts_drake.slam.evaluation import SlamFrameRecord, slam_metrics, walker_point_metrics
from ts_drake.slam.motion_model import MOTION_PRIORS
from ts_drake.yaml_schema import show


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
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"latency": closed(0, 1, " s")}


def check_slam(config: SlamSystemConfig):
    """ConfigError naming the field (`slam.`) for a bad value."""
    require(config.motion_prior in MOTION_PRIORS,
            f"slam.motion_prior must be one of {', '.join(MOTION_PRIORS)}, got {show(config.motion_prior)}")
    e = config.estimator
    positive(e.ground_motion_sigma_m, "slam.estimator.ground_motion_sigma_m", " [m]")
    positive(e.ground_motion_sigma_deg, "slam.estimator.ground_motion_sigma_deg", " [deg]")
    positive(e.ground_motion_gate_px, "slam.estimator.ground_motion_gate_px", " [px]")


def planar(X):
    """(x, y, yaw) of a RigidTransform."""
    R = X.rotation().matrix()
    return np.array([X.translation()[0], X.translation()[1], np.arctan2(R[1, 0], R[0, 0])])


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

    def __init__(self, camera: CameraConfig, config: SlamSystemConfig, *, start_pose, seed,
                 disturbances: DisturbanceConfig | None = None, command_period_s=0.005, walkers=(), recording=None):
        super().__init__(camera, latency=config.latency, start_pose=start_pose, seed=seed, disturbances=disturbances,
                         recording=recording)
        # With the commanded motion prior: the command the plant applies, read at the plant's period
        # (it changes only there for the plant), kept by the estimator's motion model outside the context.
        if config.motion_prior == "commanded":
            self.command_input = self.DeclareVectorInputPort("command", 2)
            self.DeclarePeriodicPublishEvent(command_period_s, 0.0, self._record_command)
        rig = miscalibrated(stereo_rig(camera), disturbances or DisturbanceConfig(), seed)
        self._X_RC = left_camera_pose(camera)
        self.estimator = StereoSlam(rig, config.estimator, seed, camera_mount=self._X_RC.GetAsMatrix4(),
                                    motion_prior=config.motion_prior)
        self._X_WM = None  # the map frame in the world, fixed when the map starts
        self.frame_records = []  # a SlamFrameRecord of every frame, for metrics and benchmarks (not state)
        self.estimates = []  # (image time, planar pose estimate) of every image
        self.lost_images = 0  # images reported lost (not state: for the failure monitor and metrics)
        self._recorded_keyframes = 0  # keyframes in the last map snapshot of `recording`
        self.walkers = list(walkers)  # the scene's WalkerPaths, to judge its map points by (metrics only)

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
        slam = {}
        if self.estimates:
            slam = slam_metrics(self.estimator, self.estimates, self.frame_records, log.times, log.actual,
                                log.trajectory.length)
        if self.walkers and self.estimates:
            slam.update(walker_point_metrics(self.estimator, self._X_RC.GetAsMatrix4(), log.times, log.actual,
                                             self.walkers))
        return {**slam, **super().metrics(log)}

    def reset_source(self):
        self.estimator.reset()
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
        self.estimator.motion_model.record_command(context.get_time(), v, w)

    def process(self, frame, latest):
        result = self.estimator.process(frame.index, frame.time, frame.left, frame.right, frame.depth)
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
