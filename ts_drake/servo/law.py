"""The trajectory-servoing law (the paper's eq. 13) as a plain function, with TS+'s options.

With e = s - s*, v = v*(t) and per-feature columns L1 = ds/dv, L2 = ds/dw,

    w = pinv(L2(q, s)) (L1(q*, s*) v* - L1(q, s) v + L2(q*, s*) w* - lambda e)

(feedforward from the desired features and depths, feedback from the tracked
ones), or the authors' no-feedforward variant w = -pinv(L2) (lambda e + v L1).
Only features whose ids are in both S and S* contribute (`matching.match`).
As in ViSP, the feature (jacobian.py), the task (matching.py) and the law
(here, configured by one `ServoLaw`) are separate.

Both are the least squares L2 w ~ b with b = target - L1 v*, target = the
desired feature velocity minus lambda e. TS+'s options (docs/ts_plus.md) change
that least squares, and each is off by default:
- `linear_velocity`: solve [L1 L2] (v, w) ~ target for v too, v within
  [0, max_linear_velocity] (v* stays in the feedforward), then w for that v;
- `weighting`: rows weighted by the desired feature's depth uncertainty, or by
  Huber's / Tukey's M-estimator (weights.py);
- `smoothing_s`: a penalty mu (w - w_prev)^2 on w's least squares, with
  mu = (tau / dt) sum(W L2^2), which makes w exactly a first-order low-pass of
  the unpenalised w, with time constant tau at the control period dt (also at
  a step that falls back on the feedforward: the low-pass of w*);
- latency compensation: S predicted forward, as static points, by the motion
  the applied commands made since its image (the controller integrates it).
"""

import functools
import math
from dataclasses import dataclass

import numpy as np

from ts_drake.sensors.camera_config import CameraConfig, intrinsic_matrix, left_camera_mount
from ts_drake.servo.jacobian import feature_columns, robot_to_camera_twist
from ts_drake.servo.matching import Matched, match
from ts_drake.servo.weights import (
    IRLS_ITERATIONS,
    depth_row_weights,
    feature_weights,
    robust_scale,
)


@dataclass(frozen=True)
class ServoLaw:
    """What the law needs to know: the camera, where it is mounted, the gain, the variant and the options."""

    K: np.ndarray  # 3 x 3 intrinsics, Drake's pixel convention
    R_RC: np.ndarray  # the camera's optical frame in the robot frame: its rotation (3 x 3) ...
    p_RC: np.ndarray  # ... and its origin [m]
    gain: float  # lambda [1/s]
    feedforward: bool = True  # eq. (13); False: the authors' no-feedforward variant
    min_features: int = 2  # with fewer matched ids the command is the feedforward (v*, w*)
    linear_velocity: bool = False  # regulate v from the image too
    max_linear_velocity: float = 0.7  # [m/s], the bound of a regulated v (Kobuki: 0.7)
    weighting: str = "none"  # "none", "depth", "huber" or "tukey"
    smoothing_s: float = 0.0  # tau of the penalty on the change of w [s]; 0: none
    period_s: float = 1.0 / 30.0  # the control period dt [s]
    baseline: float = 0.07  # stereo baseline B [m], for the depth weights
    pixel_sigma: float = 1.0  # std of a tracked pixel [px]
    disparity_sigma: float = 0.15  # std of a stereo disparity [px]

    @functools.cached_property
    def twist_map(self):
        """robot_to_camera_twist(R_RC, p_RC), computed once: the mount does not move."""
        return robot_to_camera_twist(self.R_RC, self.p_RC)

    @staticmethod
    def for_camera(camera: CameraConfig, gain, feedforward=True, min_features=2, **options):
        return ServoLaw(intrinsic_matrix(camera), *left_camera_mount(camera), gain, feedforward, min_features,
                        baseline=camera.baseline, period_s=1.0 / camera.rate_hz, **options)


@dataclass(frozen=True)
class ServoCommand:
    v: float
    w: float
    fallback: bool  # True when too few features: the command is the feedforward (v*, w*), low-passed with smoothing
    match: Matched  # the features in both S and S*
    downweighted: int = 0  # matched features an M-estimator gave a weight below 0.5

    @property
    def matched(self):
        return len(self.match)


def trajectory_servoing_law(tracked, desired, desired_twist, law: ServoLaw, previous_w=None, applied_motion=None):
    """(v, w) from tracked features S and desired ones S* (each with `ids`, `uv` N x 2 and `depth`) and
    the desired twist (v*, w*); never divides by a singular least squares.

    previous_w: the last command's w, for `smoothing_s`; applied_motion: the robot's planar motion
    (x, y, theta) since S's image under the commands applied since, in the robot frame of the image,
    for latency compensation."""
    v_d, w_d = desired_twist
    matched = match(tracked, desired)
    if len(matched) < law.min_features:
        return _feedforward(v_d, w_d, law, previous_w, matched)
    uv, depth = np.asarray(tracked.uv)[matched.tracked], np.asarray(tracked.depth)[matched.tracked]
    uv_d, depth_d = np.asarray(desired.uv)[matched.desired], np.asarray(desired.depth)[matched.desired]
    if applied_motion is not None:
        uv, depth = predict_features(uv, depth, applied_motion, law.K, law.R_RC, law.p_RC)
    error = (uv - uv_d).reshape(-1)
    if law.feedforward:  # the columns at S and at S*, in one call
        both, depths = np.concatenate((uv, uv_d)), np.concatenate((depth, depth_d))
        L1, L2 = feature_columns(both[:, 0], both[:, 1], depths, law.K, law.twist_map)
        rows = 2 * len(matched)
        L1, L1_d, L2, L2_d = L1[:rows], L1[rows:], L2[:rows], L2[rows:]

        def rhs(v):  # b for a given v
            return L1_d * v_d - L1 * v + L2_d * w_d - law.gain * error
    else:
        L1, L2 = feature_columns(uv[:, 0], uv[:, 1], depth, law.K, law.twist_map)

        def rhs(v):
            return -(law.gain * error + v * L1)
    if not (law.linear_velocity or law.weighting != "none" or law.smoothing_s > 0):
        # The paper's law: w = pinv(L2) b at v = v*.
        b = rhs(v_d)
        norm = L2 @ L2
        if not np.isfinite(norm) or norm < 1e-12:
            return _feedforward(v_d, w_d, law, previous_w, matched)
        return ServoCommand(float(v_d), float(L2 @ b / norm), False, matched)
    target = rhs(0.0)
    # Every least squares below is a weighted sum of the same per-row products (the normal equations'
    # terms), so each is one matrix-vector product: IRLS re-solves the problem several times per step.
    products = np.stack([L1 * L1, L1 * L2, L2 * L2, L1 * target, L2 * target])
    robust = law.weighting in ("huber", "tukey")
    if law.weighting == "depth":
        weights = depth_row_weights(np.asarray(desired.depth_sensitivity)[matched.desired],
                                    np.asarray(desired.pool_depth)[matched.desired], law.K[0, 0], law.baseline,
                                    law.disparity_sigma, law.pixel_sigma)
    elif robust:
        # An M-estimator weighs features, not rows: sum each feature's two rows once.
        products = products[:, 0::2] + products[:, 1::2]
        weights = np.ones(len(matched))
    else:
        weights = np.ones_like(error)
    smoothing = law.smoothing_s > 0 and previous_w is not None
    prior = (law.smoothing_s / law.period_s, previous_w) if smoothing else None

    def solve(prior=None):
        return _solve_normal_equations((products @ weights).tolist(), v_d, law, prior)

    downweighted = 0
    if robust:
        # IRLS on the unpenalised fit; the smoothing enters the last solve only.
        x = solve()
        if x is None:
            return _feedforward(v_d, w_d, law, previous_w, matched)
        floor = law.gain * law.pixel_sigma  # the residual of a 1 px error
        for _ in range(IRLS_ITERATIONS):
            residual = L1 * x[0] + L2 * x[1] - target
            new = feature_weights(residual, robust_scale(residual, floor), law.weighting)
            settled = np.abs(new - weights).max() < 1e-3
            weights = new
            if settled:
                break
            x = solve()
            if x is None:
                break
        downweighted = int(np.sum(weights < 0.5))
    x = solve(prior)
    if x is None:
        return _feedforward(v_d, w_d, law, previous_w, matched)
    return ServoCommand(float(x[0]), float(x[1]), False, matched, downweighted)


def _feedforward(v_d, w_d, law, previous_w, matched):
    """The fallback command (v*, w*); with `smoothing_s`, w is the same first-order low-pass of w* that a
    solved step makes of its unpenalised w, so a dropped frame does not jump w to w* and back."""
    if law.smoothing_s > 0 and previous_w is not None:
        k = law.smoothing_s / law.period_s
        w_d = (w_d + k * previous_w) / (1.0 + k)
    return ServoCommand(float(v_d), float(w_d), True, matched)


def _solve_normal_equations(moments, v_d, law, prior=None):
    """(v, w) from the weighted sums (h00, h01, h11, g0, g1) of (L1 L1, L1 L2, L2 L2, L1 t, L2 t) over the
    rows, t the target; None when singular.

    v: the joint least squares [L1 L2] (v, w) ~ t, bounded to [0, max_linear_velocity], with
    `linear_velocity`; v* otherwise. w: the least squares L2 w ~ t - L1 v for that v, plus
    mu (w - w_prev)^2 for prior = (tau / dt, w_prev), with mu = tau / dt times its curvature h11.
    The smoothing acts on w alone: a penalty inside the joint problem would shift the heading
    correction onto v."""
    h00, h01, h11, g0, g1 = moments
    v = v_d
    if law.linear_velocity:
        det = h00 * h11 - h01 * h01
        if np.isfinite(det) and abs(det) >= 1e-12 * max(h00 * h11, 1e-300):
            v_joint = (h11 * g0 - h01 * g1) / det
            v = min(max(v_joint, 0.0), law.max_linear_velocity)
            if prior is None and v == v_joint:
                return v, (h00 * g1 - h01 * g0) / det
    h, g = h11, g1 - h01 * v
    if prior is not None:
        mu = prior[0] * h
        h, g = h + mu, g + mu * prior[1]
    return None if not np.isfinite(h) or h < 1e-12 else (v, g / h)


def predict_features(uv, depth, applied_motion, K, R_RC, p_RC):
    """Pixels and depths of static points seen at (uv, depth), after the robot moved by `applied_motion`
    (x, y, theta in the robot frame of the image), for a camera mounted at (R_RC, p_RC)."""
    focal, centre = K.diagonal()[:2], K[:2, 2]
    p_then = np.empty((len(depth), 3))
    p_then[:, :2] = (uv - centre) / focal * depth[:, None]
    p_then[:, 2] = depth
    # p_now = R_CR (R_z(theta)^T (R_RC p_then + p_RC - t) - p_RC), as one affine map of the points.
    x, y, theta = applied_motion
    c, s = math.cos(theta), math.sin(theta)
    R_now_then = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    A = R_RC.T @ R_now_then @ R_RC
    b = R_RC.T @ (R_now_then @ (p_RC - [x, y, 0.0]) - p_RC)
    p_now = p_then @ A.T + b
    z = p_now[:, 2]
    return p_now[:, :2] / z[:, None] * focal + centre, z
