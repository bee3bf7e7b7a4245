"""The Meshcat replay: the recorded robot in the textured world, the desired and driven paths, the SLAM
map and the feature pools used by trajectory servoing."""

import numpy as np
from pydrake.geometry import Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.perception import PointCloud

DESIRED_COLOUR = Rgba(0.1, 0.8, 0.1, 1.0)
ACTUAL_COLOUR = Rgba(0.9, 0.1, 0.1, 1.0)
ESTIMATE_COLOUR = Rgba(0.1, 0.3, 1.0, 1.0)
MAP_POINT_COLOUR = Rgba(1.0, 0.85, 0.1, 1.0)
POOL_POINT_COLOUR = Rgba(1.0, 0.2, 0.9, 1.0)
REPLENISHMENT_COLOUR = Rgba(0.0, 0.9, 0.9, 1.0)
LINE_HEIGHT = 0.03  # lines float just above the floor


def _polyline(poses_xy):
    xyz = np.zeros((3, len(poses_xy)))
    xyz[:2] = np.asarray(poses_xy)[:, :2].T
    xyz[2] = LINE_HEIGHT
    return xyz


def _point_cloud(points_W):
    cloud = PointCloud(len(points_W))
    cloud.mutable_xyzs()[:] = np.asarray(points_W, np.float32).T
    return cloud


def finish_replay(meshcat, visualizer, trajectory, actual_poses, estimate_poses=None, map_points_W=None,
                  feature_pools=(), replenishment_xy=()):
    """Publishes the recording with the paths (and the SLAM estimate and map) and returns the HTML.

    `feature_pools` [(start s, end s, points N x 3)]: the trajectory-servoing feature pools, each
    shown while it is in use; `replenishment_xy`: where the robot was at each replenishment.
    """
    visualizer.StopRecording()
    recording = visualizer.get_mutable_recording()
    for k, (start, end, points) in enumerate(feature_pools):
        path = f"servo/feature_pool_{k}"
        meshcat.SetObject(path, _point_cloud(points), 0.05, POOL_POINT_COLOUR)
        recording.SetProperty(0, path, "visible", False)
        recording.SetProperty(recording.frame(start), path, "visible", True)
        recording.SetProperty(recording.frame(end), path, "visible", k == len(feature_pools) - 1)
    visualizer.PublishRecording()
    meshcat.SetLine("paths/desired", _polyline(trajectory.poses), 4.0, DESIRED_COLOUR)
    meshcat.SetLine("paths/driven", _polyline(actual_poses[::5]), 4.0, ACTUAL_COLOUR)
    if estimate_poses is not None:
        meshcat.SetLine("paths/estimate", _polyline(estimate_poses[::5]), 4.0, ESTIMATE_COLOUR)
    for k, (x, y) in enumerate(replenishment_xy):
        path = f"servo/replenishments/{k}"
        meshcat.SetObject(path, Sphere(0.06), REPLENISHMENT_COLOUR)
        meshcat.SetTransform(path, RigidTransform([x, y, LINE_HEIGHT + 0.06]))
    if map_points_W is not None and len(map_points_W):
        meshcat.SetObject("slam/map_points", _point_cloud(map_points_W), 0.04, MAP_POINT_COLOUR)
    # Look down at the path from above and behind its start.
    centre = trajectory.poses[:, :2].mean(axis=0)
    span = max(np.ptp(trajectory.poses[:, 0]), np.ptp(trajectory.poses[:, 1]), 4.0)
    eye = np.array([centre[0], centre[1] - 0.6 * span, 1.4 * span])
    meshcat.SetProperty("/Grid", "visible", False)  # it would show through the textured floor
    meshcat.SetCameraPose(eye, np.array([centre[0], centre[1], 0.0]))
    return meshcat.StaticHtml()
