"""The Meshcat replay: the recorded robot in the textured world, the desired and driven paths, the SLAM
map and the feature pools used by trajectory servoing."""

import numpy as np
from pydrake.geometry import Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.perception import PointCloud

from ts_drake.sensors.camera import left_camera_pose, robot_pose_transform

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


def shows_estimate(method):
    """Whether the method's pose estimate is drawn (not ground truth's, which lies on the driven path)."""
    return method.pose_source != "ground_truth"


def pools_in_world(log):
    """[(start s, end s, pool points in the world N x 3)] of the feature pools used, for the replay."""
    supervisor = log.loop.supervisor
    if supervisor is None:
        return []
    X_RC = left_camera_pose(log.scenario.camera)
    pools = supervisor.pools
    starts = [p.time for p in pools]
    ends = starts[1:] + [log.sim_time_s]
    return [(t0, t1, (robot_pose_transform(p.pose) @ X_RC).multiply(p.p_C.T).T)
            for t0, t1, p in zip(starts, ends, pools)]


def replenishment_positions(log):
    """Where the robot was at each replenishment (N x 2)."""
    supervisor = log.loop.supervisor
    return log.positions_at([r.time for r in supervisor.replenishments] if supervisor is not None else [])


def make_replay(meshcat, log):
    """The replay of a simulation recorded into `meshcat`, as self-contained HTML."""
    loop = log.loop
    cloud = loop.slam.map_points_in_world() if loop.slam is not None else None
    estimate = log.estimate if shows_estimate(loop.method) else None
    return finish_replay(meshcat, loop.meshcat_visualizer, log.trajectory, log.actual, estimate, cloud,
                         pools_in_world(log), replenishment_positions(log))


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
