"""StereoSlam: the stereo (or RGB-D) SLAM, one call per frame, from images to the camera pose and the tracked
map points (ORB-SLAM2's System::TrackStereo).

Its parts are ORB-SLAM2's: the front end (frontend.py: ORB features spread over the image, stereo matching
or the depth image), tracking with its state machine (tracking.py), the motion model that predicts each
frame's pose (motion_model.py), relocalisation (relocalisation.py), local mapping (local_mapping.py: the
keyframe decision, new points, local bundle adjustment in bundle_adjustment.py, culling) and the map
(map.py). One stereo measurement model (measurement.py) weighs every observation. None of it needs Drake.
"""

import time
from dataclasses import dataclass, field

import numpy as np

from ts_drake.ranges import closed, positive
from ts_drake.slam.bundle_adjustment import BackEndConfig
from ts_drake.slam.camera_model import StereoRig, gray_image
from ts_drake.slam.frontend import FrontEnd, FrontEndConfig
from ts_drake.slam.geometry import invert, transform
from ts_drake.slam.local_mapping import LocalMapper
from ts_drake.slam.map import SlamMap
from ts_drake.slam.measurement import StereoMeasurementModel
from ts_drake.slam.motion_model import MotionModel
from ts_drake.slam.relocalisation import Relocaliser
from ts_drake.slam.tracking import Tracker


@dataclass
class SlamConfig:
    # ORB, its distribution and stereo matching (frontend.py).
    frontend: FrontEndConfig = field(default_factory=FrontEndConfig)
    # Local bundle adjustment, and the noise of the stereo measurement model that tracking shares (measurement.py).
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
    # The range of each number (ts_drake/ranges.py).
    RANGES = {
        "search_radius_px": closed(1, 1000, " px"), "refine_radius_px": closed(1, 1000, " px"),
        "max_hamming": closed(0, 256), "inlier_threshold_px": closed(0.1, 100, " px"), "min_tracked": closed(4, 20000),
        "min_initial_points": closed(4, 20000), "keyframe_ratio": positive(1), "keyframe_min_tracked": closed(1, 20000),
        "keyframe_min_interval": closed(0, 1000),
        "keyframe_max_interval": closed(1, 1000), "keyframe_close_tracked": closed(0, 20000),
        "keyframe_close_new": closed(0, 20000), "close_depth_m": closed(0.1, 1000, " m"),
        "keyframe_target_points": closed(1, 20000), "lost_extrapolation_s": closed(0, 60, " s"),
        "relocalise_radius_m": closed(0, 1000, " m"), "relocalise_ratio": positive(1),
        "relocalise_candidates": closed(1, 1000),
        "relocalise_neighbours": closed(0, 1000), "ground_motion_sigma_m": closed(0.0001, 1, " m"),
        "ground_motion_sigma_deg": closed(0.001, 90, " deg"), "ground_motion_gate_px": closed(0.1, 1000, " px"),
    }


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
    def __init__(self, rig: StereoRig, config: SlamConfig | None = None, seed: int = 0, camera_mount=None,
                 motion_prior="constant_velocity"):
        """camera_mount: the left camera in the robot frame (4 x 4, x forward, z up), for the ground robot's
        motion check and the commanded motion prior; motion_prior: "constant_velocity" or "commanded"
        (motion_model.py)."""
        self.rig = rig
        self.config = config or SlamConfig()
        self.seed = seed
        if self.config.ground_motion_check and camera_mount is None:
            raise ValueError("slam.estimator.ground_motion_check needs the camera's mount on the robot")
        self.camera_mount = None if camera_mount is None else np.asarray(camera_mount, float)
        cfg = self.config
        self.frontend = FrontEnd(rig, cfg.frontend)
        self.measurement_model = StereoMeasurementModel.of(rig, cfg.backend, cfg.frontend.scale_factor)
        self.motion_model = MotionModel(motion_prior, cfg.lost_extrapolation_s, self.camera_mount)
        self.tracker = Tracker(rig, cfg, self.measurement_model, self.motion_model, Relocaliser(rig, cfg, seed), seed,
                               self.camera_mount)
        self.mapper = LocalMapper(rig, cfg, self.measurement_model)
        self.reset()

    def reset(self):
        self.map = SlamMap()
        self.tracker.reset()
        self.mapper.reset()
        self.motion_model.reset()

    # What tracking knows (read by the Drake system, the metrics and the tests).
    @property
    def T_good(self):
        return self.tracker.T_good

    @property
    def lost(self):
        return self.tracker.lost

    @property
    def last_time(self):
        return self.tracker.last_time

    @property
    def last_good_time(self):
        return self.tracker.last_good_time

    @property
    def losses(self):
        return self.tracker.losses

    @property
    def outliers_rejected(self):
        """Observations refused: by tracking's chi-square test and by bundle adjustment."""
        return self.tracker.outliers_rejected + self.mapper.outliers_rejected

    @property
    def off_ground_poses(self):
        return self.tracker.off_ground_poses

    @property
    def off_ground_shifts(self):
        return self.tracker.off_ground_shifts

    @property
    def prediction_errors(self):
        return self.tracker.prediction_errors

    # -- per frame ------------------------------------------------------------------------
    def process(self, frame, time_s, left, right=None, depth=None):
        """Tracks one image: a stereo pair (left, right) or an RGB-D one (left, depth)."""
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
        if self.tracker.state == "not_initialised":
            result = self._initialise(frame, time_s, features, timings)
        else:
            result = self._track(frame, time_s, features, timings)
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
            self.tracker.mark_lost()
            return self._result(frame, time_s, "lost", np.eye(4), empty, np.zeros((0, 2)), timings)
        T = np.eye(4)
        fi, ids = self.mapper.insert_keyframe(self.map, frame, time_s, T, features, empty, empty)
        self.tracker.start(T, time_s, ids)
        return self._result(frame, time_s, "initialised", T, ids, features.uv[fi], timings)

    def _track(self, frame, time_s, features, timings):
        cfg = self.config
        tracked = self.tracker.track(self.map, features, time_s)
        if tracked is None:
            T_guess = self.tracker.T_last
            return self._result(frame, time_s, "lost", T_guess, np.zeros(0, int), np.zeros((0, 2)), timings)
        T, fi, pids = tracked.T, tracked.fi, tracked.pids
        close = np.isfinite(features.depth) & (features.depth < cfg.close_depth_m)
        close_tracked = int(close[fi].sum())
        if self.mapper.needs_keyframe(frame, len(pids), close_tracked, int(close.sum()) - close_tracked):
            tb = time.perf_counter()
            self.mapper.insert_keyframe(self.map, frame, time_s, T, features, fi, pids)
            timings["backend"] = time.perf_counter() - tb
            T = self.map.keyframes[-1].T_MC  # refined by bundle adjustment
        status = "relocalised" if (tracked.relocalised or self.tracker.lost) else "ok"
        keep = self.tracker.accept(self.map, tracked, T, time_s)
        return self._result(frame, time_s, status, T, pids[keep], features.uv[fi[keep]], timings)
