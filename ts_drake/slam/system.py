"""SlamEstimatorSystem: the SLAM estimator as a Drake LeafSystem with modelled latency.

At the camera rate an unrestricted update evaluates the images (which renders
them), runs the estimator and stores its result. The outputs are functions of
that state and the time: the result of the image taken at t_k appears at
exactly t_k + latency, and until then the previous one is shown. The map lives
in the estimator object, outside the context, so Drake never copies it; an
initialization event resets it, so each simulation starts with an empty map.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from ts_drake.sensors.camera import CameraConfig, camera_info, left_camera_pose, robot_pose_transform
from ts_drake.sensors.frame_grabber import capture_frame, declare_image_inputs
from ts_drake.slam.camera_model import StereoRig
from ts_drake.slam.estimator import SlamConfig, StereoSlam


@dataclass
class SlamSystemConfig:
    # Delay from an image's capture to the publication of its estimate [s] (paper: ~0.028);
    # must be shorter than the frame period.
    latency: float = 0.028
    # The estimator: front end, tracking, mapping and back end.
    estimator: SlamConfig = field(default_factory=SlamConfig)


@dataclass(frozen=True)
class FeatureSet:
    """Tracked map points of one image, as published. Pixels in Drake's convention."""

    frame: int  # image number; -1 before the first publication
    time: float  # when the image was taken [s]
    tracking: bool  # False while the estimator is lost
    ids: np.ndarray  # persistent map point ids
    uv: np.ndarray  # left-image pixels (N x 2)
    depth: np.ndarray  # depth in the left camera [m]
    p_C: np.ndarray  # points in the left camera frame (N x 3)
    p_M: np.ndarray  # points in the SLAM map frame (N x 3)

    def __deepcopy__(self, memo):
        return self


@dataclass(frozen=True)
class Published:
    """One estimate: the robot pose in the world and the feature set."""

    time: float
    pose: np.ndarray  # planar robot pose (x, y, theta)
    features: FeatureSet

    def __deepcopy__(self, memo):
        return self


def _empty_features():
    return FeatureSet(-1, -np.inf, False, np.zeros(0, int), np.zeros((0, 2)), np.zeros(0), np.zeros((0, 3)),
                      np.zeros((0, 3)))


def planar(X):
    """(x, y, yaw) of a RigidTransform."""
    R = X.rotation().matrix()
    return np.array([X.translation()[0], X.translation()[1], np.arctan2(R[1, 0], R[0, 0])])


class SlamEstimatorSystem(LeafSystem):
    """Inputs: `left_image` and `right_image` (stereo) or `depth_image` (rgbd).
    Outputs: `pose_estimate` (x, y, theta) of the robot in the world and `features` (FeatureSet).

    The map frame M is the left camera at the first tracked image; its place in
    the world is fixed from the robot's start pose (the robot knows where it
    starts, as odometry does), so estimates are comparable with ground truth.
    """

    def __init__(self, camera: CameraConfig, config: SlamSystemConfig, start_pose, seed):
        super().__init__()
        self._camera, self._config, self._seed = camera, config, seed
        info = camera_info(camera)
        rig = StereoRig.from_drake(info.focal_x(), info.focal_y(), info.center_x(), info.center_y(),
                                   camera.baseline, camera.width, camera.height)
        self.estimator = StereoSlam(rig, config.estimator, seed)
        self._X_RC = left_camera_pose(camera)
        self._X_WM = None  # the map frame in the world, fixed when the map starts
        self._start = np.asarray(start_pose, float)
        self.results = []  # every SlamResult, for metrics and benchmarks (diagnostics, not state)
        self.estimates = []  # (image time, planar pose estimate) of every image
        self.left_input, self.right_input, self.depth_input = declare_image_inputs(self, camera.mode)
        initial = Published(-np.inf, self._start.copy(), _empty_features())
        self._state = self.DeclareAbstractState(AbstractValue.Make((initial, initial)))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._reset)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / camera.rate_hz, 0.0, self._sample)
        tickets = {self.time_ticket(), self.abstract_state_ticket(self._state)}
        self.pose_output = self.DeclareVectorOutputPort(
            "pose_estimate", 3, lambda c, out: out.SetFromVector(self._published(c).pose),
            prerequisites_of_calc=tickets)
        self.features_output = self.DeclareAbstractOutputPort(
            "features", lambda: AbstractValue.Make(_empty_features()),
            lambda c, out: out.set_value(self._published(c).features), prerequisites_of_calc=tickets)

    def map_points_in_world(self):
        """Positions of the live map points in the world frame (N x 3)."""
        if self._X_WM is None:
            return np.zeros((0, 3))
        points = self.estimator.map.points
        return self._X_WM.multiply(points.position[points.alive_ids].T).T

    def _published(self, context):
        previous, latest = context.get_abstract_state(self._state).get_value()
        return latest if context.get_time() >= latest.time + self._config.latency - 1e-9 else previous

    def _reset(self, context, state):
        self.estimator.reset()
        self.results.clear()
        self.estimates.clear()
        self._X_WM = None
        initial = Published(-np.inf, self._start.copy(), _empty_features())
        state.get_mutable_abstract_state(0).set_value((initial, initial))

    def _sample(self, context, state):
        frame, _ = capture_frame(context, self.left_input, self.right_input, self.depth_input,
                                 self._camera.rate_hz, self._camera.pixel_noise_std, self._seed)
        result = self.estimator.process(frame.index, frame.time, frame.left, frame.right, frame.depth)
        self.results.append(result)
        previous, latest = context.get_abstract_state(self._state).get_value()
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
        state.get_mutable_abstract_state(0).set_value((self._published(context), Published(frame.time, pose,
                                                                                           features)))


def slam_metrics(system: SlamEstimatorSystem, log_times, true_poses, path_length):
    """SLAM quality of a run: ATE and drift against ground truth (no alignment), lifetime, losses, time."""
    times = np.array([t for t, _ in system.estimates])
    estimates = np.array([p for _, p in system.estimates])
    truth = np.column_stack([np.interp(times, log_times, true_poses[:, i]) for i in range(2)])
    errors = np.linalg.norm(estimates[:, :2] - truth, axis=1)
    points = system.estimator.map.points
    lifetimes = points.tracked_frames[: points.count]
    return {
        "slam_ate_cm": 100.0 * float(np.sqrt(np.mean(errors**2))),
        "slam_drift_pct": 100.0 * float(errors[-1]) / path_length,
        "feature_lifetime_frames": float(lifetimes.mean()) if len(lifetimes) else 0.0,
        "tracking_lost": int(system.estimator.losses),
        "slam_ms_median": 1e3 * float(np.median([r.timings["total"] for r in system.results])),
        # Medians per stage; the back end runs on keyframes only, so also its mean per frame.
        **{f"slam_{stage}_ms_median": 1e3 * float(np.median([r.timings.get(stage, 0.0) for r in system.results]))
           for stage in ("detection", "stereo", "tracking")},
        "slam_backend_ms_per_keyframe": 1e3 * float(np.median(
            [r.timings["backend"] for r in system.results if "backend" in r.timings] or [0.0])),
        "slam_backend_ms_mean_per_frame": 1e3 * float(np.mean([r.timings.get("backend", 0.0)
                                                               for r in system.results])),
        "map_points": int(points.count),
        "keyframes": len(system.estimator.map.keyframes),
    }
