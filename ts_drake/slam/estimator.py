"""StereoSlam: one call per frame, from images to the camera pose and the tracked map points.

Per frame: features (frontend) -> predict the pose with a constant-velocity
model -> find the last frame's tracked points by projection around the
prediction -> PnP RANSAC and refinement -> the ground robot's motion check
(solve again from the matches a planar prediction explains, when the pose
slides, lifts, rolls or pitches the robot) -> track the local map (a second,
tighter projection search of the whole map with the refined pose) -> keyframe
decision: new map points, local bundle adjustment, culling. When the last
frame's points do not give a pose, the first search takes the whole map. When
too few points are tracked the frame is reported "lost" and the next frames
try to relocalise: against the map points near the last good pose, then by
place recognition over the whole map.
"""

import time
from dataclasses import dataclass, field

import cv2
import gtsam
import numpy as np

from ts_drake.slam.backend import CHI2_STEREO_95, BackEndConfig, local_bundle_adjustment
from ts_drake.slam.camera_model import StereoRig, gray_image
from ts_drake.slam.frontend import FrontEnd, FrontEndConfig
from ts_drake.slam.ground_motion import CHI2_4_99, off_ground_motion, planar_pose, robot_motion
from ts_drake.slam.map import Keyframe, SlamMap
from ts_drake.slam.tracking import (
    estimate_pose,
    feature_tree,
    from_rvec_tvec,
    invert,
    match_by_projection,
    project_into,
    refine_pose_stereo,
    reprojection_errors,
    transform,
)


@dataclass
class SlamConfig:
    frontend: FrontEndConfig = field(default_factory=FrontEndConfig)
    backend: BackEndConfig = field(default_factory=BackEndConfig)
    # Projection search radius around the predicted pixel [px], and the tighter one after refinement.
    search_radius_px: float = 15.0
    refine_radius_px: float = 4.0
    # Largest Hamming distance of a map point to its feature.
    max_hamming: int = 80
    # Reprojection error bound of an inlier [px].
    inlier_threshold_px: float = 2.5
    # Fewer tracked points than this and the frame is lost.
    min_tracked: int = 25
    # Features with depth needed to initialise the map.
    min_initial_points: int = 60
    # Keyframe when tracking falls below this fraction of the points tracked at the last
    # keyframe (at most every `keyframe_min_interval` frames), below `keyframe_min_tracked`
    # points, or when `keyframe_max_interval` frames have passed.
    keyframe_ratio: float = 0.7
    keyframe_min_tracked: int = 60
    keyframe_min_interval: int = 3
    keyframe_max_interval: int = 15
    # ORB-SLAM2's stereo rule: also a keyframe (at most every `keyframe_min_interval` frames) when
    # fewer than `keyframe_close_tracked` of the tracked points are closer than `close_depth_m`
    # while more than `keyframe_close_new` untracked features that close have depth. Far points
    # alone fix the rotation but hardly the translation, so without close points in the map a
    # keyframe's pose is free to slide in bundle adjustment (LRU after its U-turn: 75 cm).
    keyframe_close_tracked: int = 100
    keyframe_close_new: int = 70
    # New map points: every unmatched feature closer than `close_depth_m` [m] (stereo depth
    # farther away is biased by its small disparity: 3.7 px at 7 m with the paper's rig), plus
    # the closest farther ones until the keyframe sees `keyframe_target_points`.
    close_depth_m: float = 7.0
    keyframe_target_points: int = 250
    # While lost, the pose is extrapolated with the last velocity for at most this long [s], then held.
    lost_extrapolation_s: float = 0.5
    # Relocalisation, first near the last good pose: the map points within this distance of its
    # camera position [m] ...
    relocalise_radius_m: float = 6.0
    # ... then, when that fails, over the whole map (place recognition): the frame's descriptors are
    # matched to every map point's (Lowe's ratio test), the keyframes observing the matched points
    # vote, and the best `relocalise_candidates` keyframes are tried with PnP RANSAC on the matches
    # of their neighbourhood (the keyframes within `relocalise_neighbours` of them).
    relocalise_globally: bool = True
    relocalise_ratio: float = 0.8
    relocalise_candidates: int = 3
    relocalise_neighbours: int = 5
    # The ground robot's motion check (false: ORB-SLAM2's tracking). The first pose of a frame must give
    # a robot motion since the last frame without sideways or vertical translation (std
    # `ground_motion_sigma_m`) and without roll or pitch (std `ground_motion_sigma_deg`), to the 99 %
    # chi-square bound. If it does not, the pose is solved again from the matches that the prediction,
    # made planar, explains within `ground_motion_gate_px`. A close walker otherwise moves the pose with
    # it (ts_drake.slam.ground_motion, docs/disturbances.md). Needs the camera's mount on the robot.
    ground_motion_check: bool = True
    ground_motion_sigma_m: float = 0.003
    ground_motion_sigma_deg: float = 0.3
    ground_motion_gate_px: float = 5.0


@dataclass(frozen=True)
class SlamResult:
    """What the estimator reports for one frame (pixels in OpenCV convention)."""

    frame: int
    time: float
    status: str  # "initialised", "ok", "relocalised", "lost"
    T_MC: np.ndarray  # left camera in the map frame (the first camera pose)
    ids: np.ndarray  # tracked map point ids
    uv: np.ndarray  # their left-image pixels (N x 2)
    depth: np.ndarray  # their depth in this camera (N,)
    p_C: np.ndarray  # their positions in this camera (N x 3)
    p_M: np.ndarray  # their positions in the map frame (N x 3)
    timings: dict  # seconds per stage: detection, stereo (or depth lookup), tracking, backend, total

    @property
    def tracking(self):
        return self.status != "lost"

    def __deepcopy__(self, memo):
        return self  # immutable; Drake copies abstract state on every update


class StereoSlam:
    def __init__(self, rig: StereoRig, config: SlamConfig | None = None, seed: int = 0, camera_mount=None):
        """camera_mount: the left camera in the robot frame (4 x 4, x forward, z up), for the ground robot's
        motion check."""
        self.rig = rig
        self.config = config or SlamConfig()
        self.seed = seed
        if self.config.ground_motion_check and camera_mount is None:
            raise ValueError("slam.estimator.ground_motion_check needs the camera's mount on the robot")
        self.camera_mount = None if camera_mount is None else np.asarray(camera_mount, float)
        self.frontend = FrontEnd(rig, self.config.frontend)
        self.reset()

    def reset(self):
        self.map = SlamMap()
        self.T_last = None  # last estimated pose
        self.T_good = None  # last pose tracked for sure
        self.velocity = None  # se(3) twist per second of the camera, in its own frame
        self.last_time = self.last_good_time = None
        self.last_keyframe_frame = -1
        self.last_keyframe_tracked = 0
        self.last_tracked_ids = np.zeros(0, int)  # map points tracked in the last frame
        self.lost = False
        self.losses = 0  # transitions to lost
        self.outliers_rejected = 0  # observations refused: by tracking's chi-square test and by bundle adjustment
        self.off_ground_poses = 0  # first poses that failed the ground robot's motion check
        self.off_ground_shifts = []  # metres from each of those to the pose solved again, when one was
        self.prediction_errors = []  # metres between the predicted and the tracked pose, per frame tracked from one

    # -- per frame ------------------------------------------------------------------------
    def process(self, frame, time_s, left, right=None, depth=None, motion=None):
        """Tracks one image. `motion`: the camera's motion T_prev_curr (4 x 4) since the last frame, when known
        (from the commands); otherwise the constant-velocity model predicts it."""
        timings = {}
        t0 = time.perf_counter()
        left = gray_image(left, "left", self.rig)
        if right is not None:
            right = gray_image(right, "right", self.rig)
        elif depth is None:
            raise ValueError("either a right image (stereo) or a depth image (RGB-D) is needed")
        elif np.asarray(depth).shape != left.shape:
            raise ValueError(f"depth image has shape {np.asarray(depth).shape}, expected {left.shape}")
        features = self.frontend.process(left, right, depth)
        timings.update(self.frontend.timings)

        t1 = time.perf_counter()
        if self.T_last is None:
            result = self._initialise(frame, time_s, features, timings)
        else:
            result = self._track(frame, time_s, features, timings, motion)
        timings["tracking"] = time.perf_counter() - t1 - timings.get("backend", 0.0)
        timings["total"] = time.perf_counter() - t0
        return result

    def _result(self, frame, time_s, status, T, ids, uv, timings):
        p_M = self.map.points.position[ids].copy()
        p_C = transform(invert(T), p_M) if len(ids) else np.zeros((0, 3))
        return SlamResult(frame, time_s, status, T.copy(), ids.copy(), uv.copy(), p_C[:, 2].copy(), p_C, p_M,
                          timings)  # filled in by process()

    def _initialise(self, frame, time_s, features, timings):
        with_depth = np.nonzero(np.isfinite(features.depth))[0]
        empty = np.zeros(0, int)
        if len(with_depth) < self.config.min_initial_points:
            self._mark_lost()
            return self._result(frame, time_s, "lost", np.eye(4), empty, np.zeros((0, 2)), timings)
        T = np.eye(4)
        fi, ids = self._new_keyframe(frame, time_s, T, features, empty, empty)
        self.lost = False  # a start that failed on earlier frames (black, plain) is over: nothing to relocalise
        self.T_last = self.T_good = T
        self.last_time = self.last_good_time = time_s
        self.velocity = np.zeros(6)
        self.last_tracked_ids = ids
        return self._result(frame, time_s, "initialised", T, ids, features.uv[fi], timings)

    def _predict(self, time_s, motion=None):
        if motion is not None:
            return self.T_last @ motion
        dt = time_s - self.last_time
        if self.lost:  # extrapolate up to lost_extrapolation_s after the last good frame, then stand still
            dt = max(0.0, min(time_s, self.last_good_time + self.config.lost_extrapolation_s) - self.last_time)
        return self.T_last @ gtsam.Pose3.Expmap(self.velocity * dt).matrix()

    def _track(self, frame, time_s, features, timings, motion=None):
        cfg = self.config
        points = self.map.points
        T_guess = self._predict(time_s, motion)
        tree = feature_tree(features)
        relocalised = False
        # As ORB-SLAM2's TrackWithMotionModel: the first pose comes from the points of the last
        # frame only. They share its drift, so the pose cannot lock onto older points of the same
        # scene made at another drift (a far wall re-seen after a turn), which sit a few pixels
        # off: a consensus of those moved the estimate 13 cm for one frame on LZZ.
        last = self.last_tracked_ids[points.alive[self.last_tracked_ids]]
        T, fi, pids = self._track_from(T_guess, features, tree, cfg.search_radius_px, last)
        if T is None:
            T, fi, pids = self._track_from(T_guess, features, tree, cfg.search_radius_px)
        if T is None:
            T, fi, pids = self._track_from(T_guess, features, tree, 3 * cfg.search_radius_px)
        if T is None:
            T, fi, pids = self._relocalise(features, tree)
            relocalised = T is not None
        if T is None:
            self._mark_lost()
            if time_s - self.last_good_time > cfg.lost_extrapolation_s:
                self.velocity = np.zeros(6)
            self.T_last = T_guess  # keep predicting; reported as lost, never as tracked
            self.last_time = time_s
            self.last_tracked_ids = np.zeros(0, int)
            return self._result(frame, time_s, "lost", T_guess, np.zeros(0, int), np.zeros((0, 2)), timings)

        # Bookkeeping of what was predicted in view and what was found.
        u, v, z, visible = project_into(self.rig, T, points.position[points.alive_ids])
        points.visible[points.alive_ids[visible]] += 1
        points.found[pids] += 1
        points.tracked_frames[pids] += 1

        close = np.isfinite(features.depth) & (features.depth < cfg.close_depth_m)
        close_tracked = int(close[fi].sum())
        if self._needs_keyframe(frame, len(pids), close_tracked, int(close.sum()) - close_tracked):
            tb = time.perf_counter()
            self._new_keyframe(frame, time_s, T, features, fi, pids)
            timings["backend"] = time.perf_counter() - tb
            T = self.map.keyframes[-1].T_MC  # refined by bundle adjustment
        status = "relocalised" if (relocalised or self.lost) else "ok"
        if not self.lost:
            self.prediction_errors.append(float(np.linalg.norm(T[:3, 3] - T_guess[:3, 3])))
        dt = time_s - self.last_time
        # After a loss T_last is only the extrapolation: a velocity from it would be the error of
        # that guess, and throw the next prediction as far off. Keep the velocity from before.
        if dt > 0 and not self.lost:
            self.velocity = gtsam.Pose3.Logmap(gtsam.Pose3(invert(self.T_last) @ T)) / dt
        self.lost = False
        self.T_last = self.T_good = T
        self.last_time = self.last_good_time = time_s
        keep = points.alive[pids]
        self.last_tracked_ids = pids[keep]
        return self._result(frame, time_s, status, T, pids[keep], features.uv[fi[keep]], timings)

    def _mark_lost(self):
        if not self.lost:
            self.losses += 1
        self.lost = True

    def _track_from(self, T_guess, features, tree, radius, ids=None):
        """Projection search of map points `ids` (default: all) around T_guess, pose, then the local
        map with the refined pose."""
        cfg, points = self.config, self.map.points
        if tree is None:
            return None, None, None
        ids = points.alive_ids if ids is None else ids
        u, v, _, visible = project_into(self.rig, T_guess, points.position[ids])
        ids, uv = ids[visible], np.column_stack([u[visible], v[visible]])
        fi, pi = match_by_projection(tree, features, uv, points.descriptor[ids], radius, cfg.max_hamming)
        if len(fi) < cfg.min_tracked:
            return None, None, None
        T, inliers = estimate_pose(self.rig, points.position[ids[pi]], features.uv[fi], T_guess,
                                   cfg.inlier_threshold_px, seed=self.seed)
        if T is None or inliers.sum() < cfg.min_tracked:
            return None, None, None
        if cfg.ground_motion_check and not self.lost:
            T = self._on_the_ground(T, T_guess, features, points.position[ids[pi]], fi)
        return self._track_local_map(T, features, tree)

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

    def _track_local_map(self, T, features, tree):
        cfg, points = self.config, self.map.points
        ids = points.alive_ids
        u, v, _, visible = project_into(self.rig, T, points.position[ids])
        ids, uv = ids[visible], np.column_stack([u[visible], v[visible]])
        fi, pi = match_by_projection(tree, features, uv, points.descriptor[ids], cfg.refine_radius_px,
                                     cfg.max_hamming)
        if len(fi) < cfg.min_tracked:
            return None, None, None
        # Motion-only bundle adjustment with the stereo observations, twice to drop outliers.
        scale = self.config.frontend.scale_factor ** features.octave[fi]
        sigma, sigma_d = cfg.backend.pixel_sigma * scale, cfg.backend.disparity_sigma * scale
        inliers = np.ones(len(fi), bool)
        for _ in range(2):
            T2, error = refine_pose_stereo(self.rig, T, points.position[ids[pi[inliers]]], features.uv[fi[inliers]],
                                           features.u_right[fi[inliers]], sigma[inliers], sigma_d[inliers])
            keep = error < np.sqrt(CHI2_STEREO_95)
            inliers[np.nonzero(inliers)[0][~keep]] = False
            T = T2
        if inliers.sum() < cfg.min_tracked:
            return None, None, None
        self.outliers_rejected += int((~inliers).sum())
        np.add.at(points.rejected, ids[pi[~inliers]], 1)
        return T, fi[inliers], ids[pi[inliers]]

    def _relocalise(self, features, tree):
        """Near the last good pose first, then (if enabled) anywhere in the map."""
        found = self._relocalise_near(features, tree)
        if found[0] is None and self.config.relocalise_globally:
            found = self._relocalise_globally(features, tree)
        return found

    def _relocalise_near(self, features, tree):
        """Descriptor matching against the map points near the last good pose, PnP RANSAC without a guess."""
        cfg, points = self.config, self.map.points
        ids = points.alive_ids
        near = np.linalg.norm(points.position[ids] - self.T_good[:3, 3], axis=1) < cfg.relocalise_radius_m
        ids = ids[near]
        if len(ids) < cfg.min_tracked or len(features) < cfg.min_tracked:
            return None, None, None
        matcher = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True)
        matches = [m for m in matcher.match(features.descriptors, points.descriptor[ids])
                   if m.distance <= cfg.max_hamming]
        if len(matches) < cfg.min_tracked:
            return None, None, None
        fi = np.array([m.queryIdx for m in matches])
        return self._pose_without_guess(fi, ids[[m.trainIdx for m in matches]], features, tree)

    def _relocalise_globally(self, features, tree):
        """Place recognition over all keyframes: ratio-test matches to every map point, keyframe votes, then
        PnP RANSAC per candidate keyframe on the matches of its neighbourhood."""
        cfg, points, slam_map = self.config, self.map.points, self.map
        ids = points.alive_ids
        if len(ids) < cfg.min_tracked or len(features) < cfg.min_tracked:
            return None, None, None
        pairs = cv2.BFMatcher(cv2.NORM_HAMMING).knnMatch(features.descriptors, points.descriptor[ids], k=2)
        good = [p[0] for p in pairs if len(p) == 2 and p[0].distance <= cfg.max_hamming
                and p[0].distance < cfg.relocalise_ratio * p[1].distance]
        if len(good) < cfg.min_tracked:
            return None, None, None
        fi = np.array([m.queryIdx for m in good])
        pids = ids[[m.trainIdx for m in good]]
        observers = [slam_map.observers(p) for p in pids]
        votes = np.bincount(np.fromiter((k for ks in observers for k in ks), int), minlength=len(slam_map.keyframes))
        for candidate in np.argsort(-votes, kind="stable")[:cfg.relocalise_candidates]:
            if votes[candidate] < cfg.min_tracked // 2:
                break
            near = [any(abs(k - candidate) <= cfg.relocalise_neighbours for k in ks) for ks in observers]
            near = np.array(near, bool)
            if near.sum() < cfg.min_tracked:
                continue
            found = self._pose_without_guess(fi[near], pids[near], features, tree)
            if found[0] is not None:
                return found
        return None, None, None

    def _pose_without_guess(self, fi, pids, features, tree):
        """PnP RANSAC on matches (feature indices, map point ids), then the local map from that pose."""
        cfg, points = self.config, self.map.points
        cv2.setRNGSeed(self.seed)
        ok, rvec, tvec, inliers = cv2.solvePnPRansac(points.position[pids], features.uv[fi].astype(np.float64),
                                                     self.rig.K, None, iterationsCount=300,
                                                     reprojectionError=cfg.inlier_threshold_px + 1.0,
                                                     confidence=0.999)
        if not ok or inliers is None or len(inliers) < cfg.min_tracked:
            return None, None, None
        return self._track_local_map(from_rvec_tvec(rvec, tvec), features, tree)

    # -- mapping --------------------------------------------------------------------------
    def _needs_keyframe(self, frame, tracked, close_tracked, close_untracked):
        cfg = self.config
        since = frame - self.last_keyframe_frame
        needs_close = close_tracked < cfg.keyframe_close_tracked and close_untracked > cfg.keyframe_close_new
        return (since >= cfg.keyframe_max_interval or tracked < cfg.keyframe_min_tracked
                or (since >= cfg.keyframe_min_interval
                    and (tracked < cfg.keyframe_ratio * self.last_keyframe_tracked or needs_close)))

    def _new_keyframe(self, frame, time_s, T, features, tracked_fi, tracked_ids):
        """Keyframe with the tracked points and new points from unmatched features with depth.

        Returns the keyframe's feature indices and their map point ids, aligned."""
        slam_map, points = self.map, self.map.points
        index = len(slam_map.keyframes)
        candidates = np.setdiff1d(np.nonzero(np.isfinite(features.depth))[0], tracked_fi)
        candidates = candidates[np.argsort(features.depth[candidates], kind="stable")]
        n_close = int(np.sum(features.depth[candidates] < self.config.close_depth_m))
        n_new = max(n_close, self.config.keyframe_target_points - len(tracked_fi))
        new_fi = np.sort(candidates[:n_new])
        p_C = self.rig.backproject(features.uv[new_fi, 0], features.uv[new_fi, 1], features.depth[new_fi])
        new_ids = points.add(transform(T, p_C), features.descriptors[new_fi], index, time_s, p_C)
        fi = np.concatenate([tracked_fi, new_fi]).astype(int)
        ids = np.concatenate([tracked_ids, new_ids]).astype(int)
        slam_map.add_keyframe(Keyframe(index, frame, T.copy(), ids, features.uv[fi, 0].copy(),
                                       features.uv[fi, 1].copy(), features.u_right[fi].copy(),
                                       features.octave[fi].copy()))
        if self.config.backend.enabled:
            self.outliers_rejected += local_bundle_adjustment(slam_map, self.rig, self.config.backend,
                                                              self.config.frontend.scale_factor)
        slam_map.cull(index)
        self.last_keyframe_frame = frame
        self.last_keyframe_tracked = len(tracked_ids) if len(tracked_ids) else len(ids)
        return fi, ids
