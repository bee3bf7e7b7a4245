"""Local mapping: when a frame becomes a keyframe (ORB-SLAM2's Tracking::NeedNewKeyFrame), its new map points
(CreateNewMapPoints, from stereo depth as ORB-SLAM2's stereo keyframes make them), local bundle adjustment
(bundle_adjustment.py) and culling (MapPointCulling). Runs in line with tracking, not in a thread of its own.
"""

import numpy as np

from ts_drake.slam.bundle_adjustment import local_bundle_adjustment
from ts_drake.slam.geometry import transform
from ts_drake.slam.map import Keyframe


class LocalMapper:
    def __init__(self, rig, config, measurement_model):
        """config: the estimator's SlamConfig."""
        self.rig, self.config, self.measurement_model = rig, config, measurement_model
        self.reset()

    def reset(self):
        self.last_keyframe_frame = -1
        self.last_keyframe_tracked = 0
        self.outliers_rejected = 0  # observations bundle adjustment dropped

    def needs_keyframe(self, frame, tracked, close_tracked, close_untracked):
        """Whether frame `frame`, tracking `tracked` map points (`close_tracked` of them closer than close_depth_m,
        with `close_untracked` features that close and not tracked), becomes a keyframe."""
        cfg = self.config
        since = frame - self.last_keyframe_frame
        needs_close = close_tracked < cfg.keyframe_close_tracked and close_untracked > cfg.keyframe_close_new
        return (since >= cfg.keyframe_max_interval or tracked < cfg.keyframe_min_tracked
                or (since >= cfg.keyframe_min_interval
                    and (tracked < cfg.keyframe_ratio * self.last_keyframe_tracked or needs_close)))

    def insert_keyframe(self, slam_map, frame, time_s, T, features, tracked_fi, tracked_ids):
        """Keyframe with the tracked points and new points from unmatched features with depth, then local bundle
        adjustment and culling. Returns the keyframe's feature indices and their map point ids, aligned."""
        points = slam_map.points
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
            self.outliers_rejected += local_bundle_adjustment(slam_map, self.measurement_model, self.config.backend)
        slam_map.cull(index)
        self.last_keyframe_frame = frame
        self.last_keyframe_tracked = len(tracked_ids) if len(tracked_ids) else len(ids)
        return fi, ids
