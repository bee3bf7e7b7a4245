"""The trajectory-servoing law (the paper's eq. 13) as a plain function.

With e = s - s*, v = v*(t) and per-feature columns L1 = ds/dv, L2 = ds/dw,

    w = pinv(L2(q, s)) (L1(q*, s*) v* - L1(q, s) v + L2(q*, s*) w* - lambda e)

(feedforward from the desired features and depths, feedback from the tracked
ones), or the authors' no-feedforward variant w = -pinv(L2) (lambda e + v L1).
Only features whose ids are in both S and S* contribute.
"""

from dataclasses import dataclass, field

import numpy as np

from ts_drake.servo.jacobian import feature_columns


@dataclass(frozen=True)
class ServoCommand:
    v: float
    w: float
    matched: int  # features in both S and S*
    fallback: bool  # True when too few features: the command is the feedforward (v*, w*)
    tracked_index: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # the matched features' rows in S ...
    desired_index: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # ... and in S*


def trajectory_servoing_law(ids, uv, depth, ids_d, uv_d, depth_d, v_d, w_d, K, X_RC, gain, feedforward=True,
                            min_features=2):
    """(v, w) from tracked features (ids, uv N x 2, depth) and desired ones; never divides by a singular L2."""
    common, i, j = np.intersect1d(np.asarray(ids), np.asarray(ids_d), assume_unique=True, return_indices=True)
    if len(common) < min_features:
        return ServoCommand(v_d, w_d, len(common), True, i, j)
    uv, depth, uv_d, depth_d = np.asarray(uv)[i], np.asarray(depth)[i], np.asarray(uv_d)[j], np.asarray(depth_d)[j]
    L1, L2 = feature_columns(uv[:, 0], uv[:, 1], depth, K, X_RC)
    error = (uv - uv_d).reshape(-1)
    norm = L2 @ L2
    if not np.isfinite(norm) or norm < 1e-12:
        return ServoCommand(v_d, w_d, len(common), True, i, j)
    v = v_d
    if feedforward:
        L1_d, L2_d = feature_columns(uv_d[:, 0], uv_d[:, 1], depth_d, K, X_RC)
        rhs = L1_d * v_d - L1 * v + L2_d * w_d - gain * error
    else:
        rhs = -(gain * error + v * L1)
    return ServoCommand(v, float(L2 @ rhs / norm), len(common), False, i, j)
