"""The back end: GTSAM local bundle adjustment over a sliding window of keyframes (ORB-SLAM2's
Optimizer::LocalBundleAdjustment).

The graph holds the window's keyframe poses X(k) and the map points L(j) they
observe, joined by stereo reprojection factors with a Huber loss; the oldest
keyframe of the window, and the older keyframes that also observe its points,
are held by tight priors (stereo fixes the scale, so one pose fixes the gauge;
the older ones keep the window consistent with the rest of the map).
Levenberg-Marquardt solves it; afterwards, observations whose stereo
reprojection error exceeds the 95 % chi-square bound are dropped. The noise,
the Huber loss and the bound are the stereo measurement model's (measurement.py).
"""

from dataclasses import dataclass

import gtsam
import numpy as np
from gtsam.symbol_shorthand import L, X

from ts_drake.ranges import closed
from ts_drake.slam.geometry import invert, transform
from ts_drake.slam.map import SlamMap
from ts_drake.slam.measurement import StereoMeasurementModel


@dataclass
class BackEndConfig:
    # Run local bundle adjustment at each new keyframe.
    enabled: bool = True
    # Keyframes in the sliding window.
    window: int = 6
    # Levenberg-Marquardt iterations.
    iterations: int = 8
    # Measurement noise of a level-0 keypoint [px]; scaled by the pyramid scale per octave.
    pixel_sigma: float = 1.0
    # Noise of the disparity of a level-0 stereo match [px] (Lucas-Kanade refined).
    disparity_sigma: float = 0.15
    # Huber threshold on the whitened error, of tracking's motion-only bundle adjustment too.
    huber_k: float = 2.447
    # The range of each number (ts_drake/ranges.py).
    RANGES = {"window": closed(2, 100), "iterations": closed(1, 1000), "pixel_sigma": closed(0.01, 100, " px"),
              "disparity_sigma": closed(0.01, 100, " px"), "huber_k": closed(0.1, 100)}


def _pose3(T):
    return gtsam.Pose3(gtsam.Rot3.ClosestTo(T[:3, :3]), T[:3, 3])


def local_bundle_adjustment(slam_map: SlamMap, model: StereoMeasurementModel, config: BackEndConfig):
    """Refines the window's keyframe poses and points in place; returns the number of dropped observations."""
    keyframes = slam_map.keyframes[-config.window:]
    if len(keyframes) < 2:
        return 0
    points, rig = slam_map.points, model.rig
    K = gtsam.Cal3_S2Stereo(rig.fx, rig.fy, 0.0, rig.cx, rig.cy, rig.baseline)
    huber = gtsam.noiseModel.mEstimator.Huber.Create(model.huber_k)
    noise_by_octave = {}
    graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()

    def noise(octave):
        found = noise_by_octave.get(octave)
        if found is None:
            found = noise_by_octave[octave] = gtsam.noiseModel.Robust.Create(
                huber, gtsam.noiseModel.Gaussian.Covariance(model.covariance(octave)))
        return found

    def add_observations(kf, only=None):
        stereo = np.isfinite(kf.u_right) & points.alive[kf.point_ids]
        if only is not None:
            stereo &= np.isin(kf.point_ids, only)
        for pid, u, ur, v, octave in zip(kf.point_ids[stereo], kf.u_left[stereo], kf.u_right[stereo], kf.v[stereo],
                                         kf.octave[stereo]):
            graph.add(gtsam.GenericStereoFactor3D(gtsam.StereoPoint2(u, ur, v), noise(octave), X(kf.index), L(pid), K))

    window = {kf.index for kf in keyframes}
    local_points = np.unique(np.concatenate([kf.point_ids[np.isfinite(kf.u_right)] for kf in keyframes]))
    local_points = local_points[points.alive[local_points]]
    for kf in keyframes:
        values.insert(X(kf.index), _pose3(kf.T_MC))
        add_observations(kf)
    # As in ORB-SLAM2, older keyframes that see the local points hold them in place (fixed poses).
    fixed = [keyframes[0]]
    for index in sorted({o for pid in local_points for o in slam_map.observers(pid)} - window)[-config.window:]:
        kf = slam_map.keyframes[index]
        values.insert(X(kf.index), _pose3(kf.T_MC))
        add_observations(kf, only=local_points)
        fixed.append(kf)
    for kf in fixed:
        graph.add(gtsam.PriorFactorPose3(X(kf.index), _pose3(kf.T_MC), gtsam.noiseModel.Isotropic.Sigma(6, 1e-6)))
    landmarks = set(int(p) for p in local_points)
    for pid in landmarks:
        values.insert(L(pid), points.position[pid])
    params = gtsam.LevenbergMarquardtParams()
    params.setMaxIterations(config.iterations)
    result = gtsam.LevenbergMarquardtOptimizer(graph, values, params).optimize()

    for kf in keyframes[1:]:
        kf.T_MC = result.atPose3(X(kf.index)).matrix()
    for pid in landmarks:
        points.position[pid] = result.atPoint3(L(pid))
    return _drop_outliers(slam_map, keyframes, model)


def _drop_outliers(slam_map, keyframes, model):
    points, dropped = slam_map.points, 0
    for kf in keyframes:
        stereo = np.isfinite(kf.u_right) & points.alive[kf.point_ids]
        ids = kf.point_ids[stereo]
        if len(ids) == 0:
            continue
        p_C = transform(invert(kf.T_MC), points.position[ids])
        uv = np.column_stack([kf.u_left[stereo], kf.v[stereo]])
        bad = ids[model.outliers(p_C, uv, kf.u_right[stereo], kf.octave[stereo])]
        for pid in bad:
            slam_map.remove_observation(kf.index, pid)
        points.rejected[bad] += 1
        dropped += len(bad)
    return dropped
