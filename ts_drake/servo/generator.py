"""FeatureTrajectoryGenerator: the desired features S*(t) of a feature pool along g*(t).

A pool is the feature set of one image (ids and points in the left camera)
with the robot pose believed when the image was taken. At time t the desired
features are the pool seen from the desired camera pose g*(t) X_RC, by direct
projection (eq. 6); a point drops out while it is behind the camera or outside
the image. The pools come from the ReplenishmentSupervisor.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ts_drake.feature_set import FeatureSet
from ts_drake.sensors.camera import CameraConfig, left_camera_pose
from ts_drake.servo.feature_trajectory import desired_depth_sensitivity, desired_features


@dataclass(frozen=True)
class FeaturePool:
    index: int  # 0 for the first pool, then one more per replenishment; -1: none yet
    time: float  # when its image was taken [s]
    pose: np.ndarray  # robot pose (x, y, theta) believed at that image
    ids: np.ndarray
    p_C: np.ndarray  # points in the left camera at `pose` (N x 3)

    def __deepcopy__(self, memo):
        return self


@dataclass(frozen=True)
class DesiredFeatures:
    """S*(t): the visible pool features at the desired pose of time t. Pixels in Drake's convention."""

    time: float
    pool: int  # the pool's index
    ids: np.ndarray
    uv: np.ndarray  # N x 2
    depth: np.ndarray  # desired depths [m]
    # For the law's `depth` weighting: the pool depths [m] (N,) and ds*/dZ of each (N x 2) [px/m].
    pool_depth: np.ndarray = field(default_factory=lambda: np.zeros(0))
    depth_sensitivity: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def __deepcopy__(self, memo):
        return self


NO_POOL = FeaturePool(-1, -np.inf, np.zeros(3), np.zeros(0, int), np.zeros((0, 3)))
NO_DESIRED_FEATURES = DesiredFeatures(0.0, -1, np.zeros(0, int), np.zeros((0, 2)), np.zeros(0))


def pool_from(features: FeatureSet, pose, index=0):
    return FeaturePool(index, features.time, np.asarray(pose, float).copy(), features.ids.copy(), features.p_C.copy())


def desired_feature_set(pool: FeaturePool, trajectory, t, X_RC, camera: CameraConfig, K=None):
    """S*(t) of `pool` along `trajectory`, projected with K (default: the camera's intrinsics)."""
    if pool.index < 0:
        return DesiredFeatures(t, -1, np.zeros(0, int), np.zeros((0, 2)), np.zeros(0))
    desired_pose = trajectory.pose(t)
    u, v, z, visible = desired_features(pool.p_C, pool.pose, desired_pose, X_RC, camera, camera.near, K)
    p_C = pool.p_C[visible]
    return DesiredFeatures(t, pool.index, pool.ids[visible], np.column_stack([u[visible], v[visible]]), z[visible],
                           p_C[:, 2].copy(), desired_depth_sensitivity(p_C, pool.pose, desired_pose, X_RC, camera, K))


class FeatureTrajectoryGenerator(LeafSystem):
    """S*(t) of the current pool at the simulation time, along the desired trajectory (eq. 6).

    .. pydrake_system::

        name: FeatureTrajectoryGenerator
        input_ports:
        - pool
        output_ports:
        - desired_features

    `pool` is a FeaturePool, `desired_features` DesiredFeatures. Stateless:
    the pool comes from the supervisor. K: the intrinsics the robot believes in, those its feature
    source measured the pool with (default: the camera's own).
    """

    def __init__(self, trajectory, camera: CameraConfig, K=None):
        super().__init__()
        self._trajectory, self._camera, self._K = trajectory, camera, K
        self._X_RC = left_camera_pose(camera)
        self.pool_input = self.DeclareAbstractInputPort("pool", AbstractValue.Make(NO_POOL))
        self.desired_features_output = self.DeclareAbstractOutputPort(
            "desired_features", lambda: AbstractValue.Make(NO_DESIRED_FEATURES),
            self._calc, prerequisites_of_calc={self.time_ticket(), self.pool_input.ticket()})

    def _calc(self, context, output):
        output.set_value(desired_feature_set(self.pool_input.Eval(context), self._trajectory, context.get_time(),
                                             self._X_RC, self._camera, self._K))
