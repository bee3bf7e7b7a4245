"""Relocalisation (ORB-SLAM2's Tracking::Relocalization with its KeyFrameDatabase): a pose for a frame that
tracking could not place, with no motion prior.

First near the last good pose: the frame's descriptors against the map points within `relocalise_radius_m`
of its camera position (mutual nearest neighbours), PnP RANSAC without a guess. Then, when that fails, place
recognition over the whole map: the frame's descriptors against every map point's (Lowe's ratio test), the
keyframes observing the matched points vote, and the best `relocalise_candidates` keyframes are tried with
PnP RANSAC on the matches of their neighbourhood (the keyframes within `relocalise_neighbours` of them).
ORB-SLAM2 finds its candidates with a bag of words; here the search is exhaustive, which a map of a few
tens of thousands of points affords. A candidate pose is kept when tracking the local map from it succeeds.
"""

import numpy as np

from ts_drake.slam.pose_optimization import pose_without_guess
from ts_drake.slam.search import match_by_ratio, match_cross_checked

NOT_FOUND = (None, None, None)


class Relocaliser:
    def __init__(self, rig, config, seed=0):
        """config: the estimator's SlamConfig."""
        self.rig, self.config, self.seed = rig, config, seed

    def relocalise(self, slam_map, features, T_good, track_local_map):
        """(T, feature indices, map point ids) from the first candidate pose that `track_local_map(T0)` confirms, or
        Nones. T_good: the last pose tracked for sure."""
        found = self._near(slam_map, features, T_good, track_local_map)
        if found[0] is None and self.config.relocalise_globally:
            found = self._globally(slam_map, features, track_local_map)
        return found

    def _near(self, slam_map, features, T_good, track_local_map):
        """Descriptor matching against the map points near the last good pose, PnP RANSAC without a guess."""
        cfg, points = self.config, slam_map.points
        ids = points.alive_ids
        near = np.linalg.norm(points.position[ids] - T_good[:3, 3], axis=1) < cfg.relocalise_radius_m
        ids = ids[near]
        if len(ids) < cfg.min_tracked or len(features) < cfg.min_tracked:
            return NOT_FOUND
        fi, pi = match_cross_checked(features.descriptors, points.descriptor[ids], cfg.max_hamming)
        if len(fi) < cfg.min_tracked:
            return NOT_FOUND
        return self._confirmed(slam_map, fi, ids[pi], features, track_local_map)

    def _globally(self, slam_map, features, track_local_map):
        """Place recognition over all keyframes: ratio-test matches to every map point, keyframe votes, then
        PnP RANSAC per candidate keyframe on the matches of its neighbourhood."""
        cfg, points = self.config, slam_map.points
        ids = points.alive_ids
        if len(ids) < cfg.min_tracked or len(features) < cfg.min_tracked:
            return NOT_FOUND
        fi, pi = match_by_ratio(features.descriptors, points.descriptor[ids], cfg.max_hamming, cfg.relocalise_ratio)
        if len(fi) < cfg.min_tracked:
            return NOT_FOUND
        pids = ids[pi]
        observers = [slam_map.observers(p) for p in pids]
        votes = np.bincount(np.fromiter((k for ks in observers for k in ks), int), minlength=len(slam_map.keyframes))
        for candidate in np.argsort(-votes, kind="stable")[:cfg.relocalise_candidates]:
            if votes[candidate] < cfg.min_tracked // 2:
                break
            near = [any(abs(k - candidate) <= cfg.relocalise_neighbours for k in ks) for ks in observers]
            near = np.array(near, bool)
            if near.sum() < cfg.min_tracked:
                continue
            found = self._confirmed(slam_map, fi[near], pids[near], features, track_local_map)
            if found[0] is not None:
                return found
        return NOT_FOUND

    def _confirmed(self, slam_map, fi, pids, features, track_local_map):
        """PnP RANSAC on matches (feature indices, map point ids), then the local map from that pose."""
        cfg = self.config
        T0 = pose_without_guess(self.rig, slam_map.points.position[pids], features.uv[fi],
                                cfg.inlier_threshold_px + 1.0, cfg.min_tracked, self.seed)
        return NOT_FOUND if T0 is None else track_local_map(T0)
