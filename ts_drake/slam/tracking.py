"""Tracking (ORB-SLAM2's Tracking): each frame's camera pose from the map, and what it keeps between frames.

States: "not_initialised" (no map yet) -> "ok" at the first frame with enough depth; "ok" -> "lost" when no
search gives a pose; "lost" -> "ok" when one does again (that frame is reported "relocalised").

Per frame: predict the pose (motion_model.py) -> find the last frame's tracked points by projection around
it -> PnP RANSAC and refinement -> the ground robot's motion check -> track the local map (a second, tighter
projection search with the refined pose, then motion-only bundle adjustment). As ORB-SLAM2's
TrackWithMotionModel, the first pose comes from the points of the last frame only: they share its drift, so
the pose cannot lock onto older points of the same scene made at another drift (a far wall re-seen after a
turn), which sit a few pixels off (a consensus of those moved the estimate 13 cm for one frame on LZZ).
When they give no pose the search takes the whole map, then a wider radius, then relocalisation
(relocalisation.py). Unlike ORB-SLAM2, the local map is the whole map: every map point in view is searched.
"""

import typing

import numpy as np

from ts_drake.slam.ground_motion import CHI2_4_99, off_ground_motion, planar_pose, robot_motion
from ts_drake.slam.measurement import CHI2_STEREO_95
from ts_drake.slam.pose_optimization import estimate_pose, refine_pose_stereo, reprojection_errors
from ts_drake.slam.search import match_by_projection, project_into


class TrackedPose(typing.NamedTuple):
    T: np.ndarray  # the camera pose found (4 x 4, in the map frame)
    fi: np.ndarray  # the frame's features tracked ...
    pids: np.ndarray  # ... and their map points, aligned
    relocalised: bool  # found by relocalisation
    T_guess: np.ndarray  # the motion model's prediction


class Tracker:
    def __init__(self, rig, config, measurement_model, motion_model, relocaliser, seed=0, camera_mount=None):
        """config: the estimator's SlamConfig; camera_mount: the camera in the robot frame (4 x 4), for the ground
        robot's motion check."""
        self.rig, self.config, self.seed = rig, config, seed
        self.measurement_model = measurement_model
        self.motion_model = motion_model
        self.relocaliser = relocaliser
        self.camera_mount = camera_mount
        self.reset()

    def reset(self):
        self.T_last = None  # last estimated pose
        self.T_good = None  # last pose tracked for sure
        self.last_time = self.last_good_time = None
        self.last_tracked_ids = np.zeros(0, int)  # map points tracked in the last frame
        self.lost = False
        self.losses = 0  # transitions to lost
        self.outliers_rejected = 0  # observations refused by the motion-only bundle adjustment's chi-square test
        self.off_ground_poses = 0  # first poses that failed the ground robot's motion check
        self.off_ground_shifts = []  # metres from each of those to the pose solved again, when one was
        self.prediction_errors = []  # metres between the predicted and the tracked pose, per frame tracked from one

    @property
    def state(self):
        if self.T_last is None:
            return "not_initialised"
        return "lost" if self.lost else "ok"

    def start(self, T, time_s, ids):
        """The map's first frame, at pose T, with map points `ids`: tracking is ok from here."""
        self.lost = False  # a start that failed on earlier frames (black, plain) is over: nothing to relocalise
        self.T_last = self.T_good = T
        self.last_time = self.last_good_time = time_s
        self.motion_model.start()
        self.last_tracked_ids = ids

    def mark_lost(self):
        if not self.lost:
            self.losses += 1
        self.lost = True

    def track(self, slam_map, features, time_s) -> typing.Optional[TrackedPose]:
        """The frame's pose and tracked points, or None when every search and relocalisation failed."""
        cfg, points = self.config, slam_map.points
        T_guess = self.motion_model.predict(self.T_last, self.last_time, time_s, self.lost, self.last_good_time)
        relocalised = False
        last = self.last_tracked_ids[points.alive[self.last_tracked_ids]]
        T, fi, pids = self._track_from(slam_map, T_guess, features, cfg.search_radius_px, last)
        if T is None:
            T, fi, pids = self._track_from(slam_map, T_guess, features, cfg.search_radius_px)
        if T is None:
            T, fi, pids = self._track_from(slam_map, T_guess, features, 3 * cfg.search_radius_px)
        if T is None:
            T, fi, pids = self.relocaliser.relocalise(
                slam_map, features, self.T_good, lambda T0: self._track_local_map(slam_map, T0, features))
            relocalised = T is not None
        if T is None:
            self._lose(time_s, T_guess)
            return None
        self._count_visibility(points, T, pids)
        return TrackedPose(T, fi, pids, relocalised, T_guess)

    def accept(self, slam_map, tracked: TrackedPose, T, time_s):
        """Tracking is ok at pose T (the tracked pose, or its keyframe's refinement); returns the tracked map points
        still in the map, as a mask of `tracked.pids`."""
        if not self.lost:
            self.prediction_errors.append(float(np.linalg.norm(T[:3, 3] - tracked.T_guess[:3, 3])))
        dt = time_s - self.last_time
        # After a loss T_last is only the extrapolation: a velocity from it would be the error of
        # that guess, and throw the next prediction as far off. Keep the velocity from before.
        if dt > 0 and not self.lost:
            self.motion_model.update(self.T_last, T, dt)
        self.lost = False
        self.T_last = self.T_good = T
        self.last_time = self.last_good_time = time_s
        keep = slam_map.points.alive[tracked.pids]
        self.last_tracked_ids = tracked.pids[keep]
        return keep

    def _lose(self, time_s, T_guess):
        self.mark_lost()
        if time_s - self.last_good_time > self.config.lost_extrapolation_s:
            self.motion_model.stop()
        self.T_last = T_guess  # keep predicting; reported as lost, never as tracked
        self.last_time = time_s
        self.last_tracked_ids = np.zeros(0, int)

    def _count_visibility(self, points, T, pids):
        """What was predicted in view and what was found: the map's culling reads the ratio."""
        u, v, z, visible = project_into(self.rig, T, points.position[points.alive_ids])
        points.visible[points.alive_ids[visible]] += 1
        points.found[pids] += 1
        points.tracked_frames[pids] += 1

    def _track_from(self, slam_map, T_guess, features, radius, ids=None):
        """Projection search of map points `ids` (default: all) around T_guess, pose, then the local
        map with the refined pose."""
        cfg, points = self.config, slam_map.points
        if len(features) == 0:
            return None, None, None
        ids = points.alive_ids if ids is None else ids
        u, v, _, visible = project_into(self.rig, T_guess, points.position[ids])
        ids, uv = ids[visible], np.column_stack([u[visible], v[visible]])
        fi, pi = match_by_projection(features, uv, points.descriptor[ids], radius, cfg.max_hamming)
        if len(fi) < cfg.min_tracked:
            return None, None, None
        T, inliers = estimate_pose(self.rig, points.position[ids[pi]], features.uv[fi], T_guess,
                                   cfg.inlier_threshold_px, seed=self.seed)
        if T is None or inliers.sum() < cfg.min_tracked:
            return None, None, None
        if cfg.ground_motion_check and not self.lost:
            T = self._on_the_ground(T, T_guess, features, points.position[ids[pi]], fi)
        return self._track_local_map(slam_map, T, features)

    def _on_the_ground(self, T, T_guess, features, points_M, fi):
        """T if the robot's motion since the last frame is a ground robot's; else the pose from the matches
        (map points, feature indices) that the planar prediction explains, when they give one."""
        cfg = self.config
        off = off_ground_motion(robot_motion(self.camera_mount, self.T_last, T), cfg.ground_motion_sigma_m,
                                np.radians(cfg.ground_motion_sigma_deg))
        if off @ off <= CHI2_4_99:
            return T
        self.off_ground_poses += 1
        T_planar = planar_pose(self.camera_mount, self.T_last, T_guess)
        explained = reprojection_errors(self.rig, T_planar, points_M, features.uv[fi]) < cfg.ground_motion_gate_px
        if explained.sum() < cfg.min_tracked:
            return T
        T_static, inliers = estimate_pose(self.rig, points_M[explained], features.uv[fi[explained]], T_planar,
                                          cfg.inlier_threshold_px, seed=self.seed)
        if T_static is None or inliers.sum() < cfg.min_tracked:
            return T
        self.off_ground_shifts.append(float(np.linalg.norm(T_static[:3, 3] - T[:3, 3])))
        return T_static

    def _track_local_map(self, slam_map, T, features):
        """The local map's points in view, searched tightly around pose T, then motion-only bundle adjustment (twice,
        dropping the observations beyond the chi-square bound). (T, feature indices, map point ids) or Nones."""
        cfg, points, model = self.config, slam_map.points, self.measurement_model
        ids = points.alive_ids
        u, v, _, visible = project_into(self.rig, T, points.position[ids])
        ids, uv = ids[visible], np.column_stack([u[visible], v[visible]])
        fi, pi = match_by_projection(features, uv, points.descriptor[ids], cfg.refine_radius_px, cfg.max_hamming)
        if len(fi) < cfg.min_tracked:
            return None, None, None
        sigma, sigma_d = model.sigmas(features.octave[fi])
        inliers = np.ones(len(fi), bool)
        for _ in range(2):
            T2, error = refine_pose_stereo(model, T, points.position[ids[pi[inliers]]], features.uv[fi[inliers]],
                                           features.u_right[fi[inliers]], sigma[inliers], sigma_d[inliers])
            keep = error < np.sqrt(CHI2_STEREO_95)
            inliers[np.nonzero(inliers)[0][~keep]] = False
            T = T2
        if inliers.sum() < cfg.min_tracked:
            return None, None, None
        self.outliers_rejected += int((~inliers).sum())
        np.add.at(points.rejected, ids[pi[~inliers]], 1)
        return T, fi[inliers], ids[pi[inliers]]
