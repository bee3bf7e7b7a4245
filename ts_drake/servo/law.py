"""The trajectory-servoing law (the paper's eq. 13) as a plain function.

With e = s - s*, v = v*(t) and per-feature columns L1 = ds/dv, L2 = ds/dw,

    w = pinv(L2(q, s)) (L1(q*, s*) v* - L1(q, s) v + L2(q*, s*) w* - lambda e)

(feedforward from the desired features and depths, feedback from the tracked
ones), or the authors' no-feedforward variant w = -pinv(L2) (lambda e + v L1).
Only features whose ids are in both S and S* contribute (`matching.match`).
As in ViSP, the feature (jacobian.py), the task (matching.py) and the law
(here, configured by one `ServoLaw`) are separate.
"""

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

from ts_drake.sensors.camera import CameraConfig, intrinsic_matrix, left_camera_pose
from ts_drake.servo.jacobian import feature_columns
from ts_drake.servo.matching import Matched, match


@dataclass(frozen=True)
class ServoLaw:
    """What the law needs to know: the camera, where it is mounted, the gain and the variant."""

    K: np.ndarray  # 3 x 3 intrinsics, Drake's pixel convention
    X_RC: RigidTransform  # the camera's optical frame in the robot frame
    gain: float  # lambda [1/s]
    feedforward: bool = True  # eq. (13); False: the authors' no-feedforward variant
    min_features: int = 2  # with fewer matched ids the command is the feedforward (v*, w*)

    @staticmethod
    def for_camera(camera: CameraConfig, gain, feedforward=True, min_features=2):
        return ServoLaw(intrinsic_matrix(camera), left_camera_pose(camera), gain, feedforward, min_features)


@dataclass(frozen=True)
class ServoCommand:
    v: float
    w: float
    fallback: bool  # True when too few features: the command is the feedforward (v*, w*)
    match: Matched  # the features in both S and S*

    @property
    def matched(self):
        return len(self.match)


def trajectory_servoing_law(tracked, desired, desired_twist, law: ServoLaw):
    """(v, w) from tracked features S and desired ones S* (each with `ids`, `uv` N x 2 and `depth`) and
    the desired twist (v*, w*); never divides by a singular L2."""
    v_d, w_d = desired_twist
    matched = match(tracked, desired)
    if len(matched) < law.min_features:
        return ServoCommand(v_d, w_d, True, matched)
    uv, depth = np.asarray(tracked.uv)[matched.tracked], np.asarray(tracked.depth)[matched.tracked]
    uv_d, depth_d = np.asarray(desired.uv)[matched.desired], np.asarray(desired.depth)[matched.desired]
    L1, L2 = feature_columns(uv[:, 0], uv[:, 1], depth, law.K, law.X_RC)
    error = (uv - uv_d).reshape(-1)
    norm = L2 @ L2
    if not np.isfinite(norm) or norm < 1e-12:
        return ServoCommand(v_d, w_d, True, matched)
    v = v_d
    if law.feedforward:
        L1_d, L2_d = feature_columns(uv_d[:, 0], uv_d[:, 1], depth_d, law.K, law.X_RC)
        rhs = L1_d * v_d - L1 * v + L2_d * w_d - law.gain * error
    else:
        rhs = -(law.gain * error + v * L1)
    return ServoCommand(v, float(L2 @ rhs / norm), False, matched)
