"""Exact features: ground-truth projections of known points on the walls, with no rendering.

For experiments that separate the servo law from feature tracking (the
"perfect features" case): S(t) is what an ideal tracker would report.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ts_drake import noise
from ts_drake.feature_set import FeatureSet, empty_features
from ts_drake.sensors.camera import CameraConfig, left_camera_pose, project_points, robot_pose_transform
from ts_drake.world.layout import distance_to_walls, walls


def wall_points(count, seed, wall_list=None):
    """`count` random points on the exposed faces of the walls (both sides), uniform by area: N x 3, seeded."""
    wall_list = wall_list or walls()
    rng = noise.generator(seed, noise.WALL_POINTS)
    points = _face_points(2 * count, rng, wall_list)
    exposed = distance_to_walls(points[:, :2], wall_list) > 1e-3 - 1e-6  # not in or at a wall they meet
    return points[exposed][:count]


def _face_points(count, rng, wall_list):
    ends = np.array([[w.x0, w.y0, w.x1, w.y1] for w in wall_list])
    a, b = ends[:, :2], ends[:, 2:]
    lengths = np.linalg.norm(b - a, axis=1)
    which = rng.choice(len(wall_list), size=count, p=lengths / lengths.sum())
    along = rng.uniform(0.0, 1.0, count)
    side = rng.choice([-1.0, 1.0], size=count)
    direction = (b - a) / lengths[:, None]
    normal = np.column_stack([-direction[:, 1], direction[:, 0]])
    half = np.array([w.thickness / 2 for w in wall_list])
    height = np.array([w.height for w in wall_list])
    xy = a[which] + along[:, None] * (b - a)[which] + (side * (half[which] + 1e-3))[:, None] * normal[which]
    z = rng.uniform(0.05, 1.0, count) * (height[which] - 0.05)
    return np.column_stack([xy, z])


def _orientation(p, q, r):
    """Sign of the turn p -> q -> r for broadcast arrays of 2D points."""
    return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1])
                   - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))


def occluded(eye_xy, points_xy, wall_list=None):
    """Whether the sight line from `eye_xy` to each point crosses a wall's centre line (walls are full height)."""
    wall_list = wall_list or walls()
    ends = np.array([[w.x0, w.y0, w.x1, w.y1] for w in wall_list])
    a, b = ends[None, :, :2], ends[None, :, 2:]
    p = np.broadcast_to(np.asarray(eye_xy, float), (len(points_xy), 1, 2))
    q = np.asarray(points_xy, float)[:, None, :]
    crosses = (_orientation(a, b, p) * _orientation(a, b, q) < 0) & (_orientation(p, q, a) * _orientation(p, q, b) < 0)
    return crosses.any(axis=1)


def visible_features(points_W, pose, camera: CameraConfig, frame=0, time=0.0):
    """The FeatureSet of the points seen from robot pose `pose`: in front, in the image, not behind a wall."""
    X_WC = robot_pose_transform(pose) @ left_camera_pose(camera)
    u, v, z = project_points(camera, X_WC, points_W)
    seen = (z > camera.near) & (z < camera.far) & (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)
    candidates = np.nonzero(seen)[0]
    ids = candidates[~occluded(X_WC.translation()[:2], points_W[candidates, :2])]
    p_C = X_WC.inverse().multiply(points_W[ids].T).T
    return FeatureSet(frame, time, len(ids) > 0, ids, np.column_stack([u[ids], v[ids]]), z[ids], p_C,
                      points_W[ids].copy())


class GroundTruthFeatureSensor(LeafSystem):
    """The exact FeatureSet of the world points `points_W` seen from the true pose (no rendering).

    .. pydrake_system::

        name: GroundTruthFeatureSensor
        input_ports:
        - true_pose
        output_ports:
        - features
    """

    def __init__(self, camera: CameraConfig, points_W):
        super().__init__()
        self._camera = camera
        self.points_W = np.asarray(points_W, float)
        self.true_pose_input = self.DeclareVectorInputPort("true_pose", 3)
        self.features_output = self.DeclareAbstractOutputPort(
            "features", lambda: AbstractValue.Make(empty_features()), self._calc,
            prerequisites_of_calc={self.time_ticket(), self.true_pose_input.ticket()})

    def _calc(self, context, output):
        t = context.get_time()
        output.set_value(visible_features(self.points_W, self.true_pose_input.Eval(context), self._camera,
                                          int(round(t * self._camera.rate_hz)), t))
