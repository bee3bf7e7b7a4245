"""Foxglove's well-known messages of a run, as plain functions of its data.

Frames (REP-103): `world`; `robot` (the true base, planar); `robot_estimate` (the
base where the method believes it is); `camera_left` (the left camera's body, x
forward, y left, z up, under `robot`); `camera_left_optical` (its optical frame,
x right, y down, z forward: the frame of the images). Image annotations use
Foxglove's pixel convention, which is Drake's: the top-left corner of the
top-left pixel is (0, 0), so pixel centres lie at i + 0.5. Camera calibrations
use the ROS (OpenCV) convention, centres at integers.

Every time is integer nanoseconds on the log's clock (the simulation time plus
the log's epoch, ts_drake.report.mcap_log).
"""

import math

import foxglove.messages as fm
import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ts_drake.sensors.camera_config import R_RC_LEVEL

WORLD, ROBOT, ROBOT_ESTIMATE = "world", "robot", "robot_estimate"
CAMERA_BODY, CAMERA = "camera_left", "camera_left_optical"
# The optical frame in the camera's body frame (x forward, y left, z up): a level camera's optical frame in the
# robot's, whose axes are the body's.
X_BC = RigidTransform(RotationMatrix(R_RC_LEVEL), np.zeros(3))
ERROR_LINE_SCALE = 10.0  # the S -> S* lines are drawn this many times their length: the error is 1-3 px

MATCHED = fm.Color(r=0.1, g=0.9, b=0.2, a=1.0)  # S matched to S* (servoed on)
UNMATCHED = fm.Color(r=1.0, g=0.55, b=0.0, a=1.0)  # S the pool does not predict
DESIRED = fm.Color(r=0.0, g=0.8, b=1.0, a=1.0)  # S*, hollow
ERROR_LINE = fm.Color(r=1.0, g=0.0, b=1.0, a=1.0)  # from S towards its S*, ERROR_LINE_SCALE times as long
TEXT = fm.Color(r=1.0, g=1.0, b=1.0, a=1.0)
TEXT_BACKGROUND = fm.Color(r=0.0, g=0.0, b=0.0, a=0.6)
WALL = fm.Color(r=0.75, g=0.75, b=0.8, a=0.6)


def nanoseconds(t):
    """Seconds as integer nanoseconds."""
    return int(round(t * 1e9))


def stamp(ns):
    """A Timestamp of integer nanoseconds."""
    return fm.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _yaw_quaternion(yaw):
    return fm.Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def planar_pose(pose, z=0.0):
    """A Pose of the planar (x, y, theta)."""
    x, y, yaw = (float(v) for v in pose)
    return fm.Pose(position=fm.Vector3(x=x, y=y, z=z), orientation=_yaw_quaternion(yaw))


def _quaternion(X):
    q = X.rotation().ToQuaternion()
    return fm.Quaternion(x=q.x(), y=q.y(), z=q.z(), w=q.w())


def pose_in_frame(ns, pose):
    return fm.PoseInFrame(timestamp=stamp(ns), frame_id=WORLD, pose=planar_pose(pose))


def _planar_transform(ns, child, pose):
    x, y, yaw = (float(v) for v in pose)
    return fm.FrameTransform(timestamp=stamp(ns), parent_frame_id=WORLD, child_frame_id=child,
                             translation=fm.Vector3(x=x, y=y, z=0.0), rotation=_yaw_quaternion(yaw))


def _transform(ns, parent, child, X):
    p = X.translation()
    return fm.FrameTransform(timestamp=stamp(ns), parent_frame_id=parent, child_frame_id=child,
                             translation=fm.Vector3(x=p[0], y=p[1], z=p[2]), rotation=_quaternion(X))


def frame_transforms(ns, true_pose, estimate_pose, X_RC):
    """world -> robot (true), world -> robot_estimate (when there is an estimate), robot -> camera_left (the
    camera's body) -> camera_left_optical, where X_RC is the optical frame's pose on the robot."""
    transforms = [_planar_transform(ns, ROBOT, true_pose)]
    if estimate_pose is not None:
        transforms.append(_planar_transform(ns, ROBOT_ESTIMATE, estimate_pose))
    transforms.append(_transform(ns, ROBOT, CAMERA_BODY, X_RC @ X_BC.inverse()))
    transforms.append(_transform(ns, CAMERA_BODY, CAMERA, X_BC))
    return fm.FrameTransforms(transforms=transforms)


def compressed_image(ns, jpeg_bytes):
    return fm.CompressedImage(timestamp=stamp(ns), frame_id=CAMERA, data=jpeg_bytes, format="jpeg")


def camera_calibration(ns, info):
    """The pinhole model of a Drake CameraInfo, in the ROS convention (principal point 0.5 px lower)."""
    fx, fy, cx, cy = info.focal_x(), info.focal_y(), info.center_x() - 0.5, info.center_y() - 0.5
    return fm.CameraCalibration(timestamp=stamp(ns), frame_id=CAMERA, width=info.width(), height=info.height(),
                                distortion_model="plumb_bob", D=[0.0] * 5, K=[fx, 0, cx, 0, fy, cy, 0, 0, 1],
                                R=[1, 0, 0, 0, 1, 0, 0, 0, 1], P=[fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0])


def _points(uv):
    return [fm.Point2(x=float(u), y=float(v)) for u, v in uv]


def feature_annotations(ns, uv, matched, desired_uv, pairs, text=""):
    """S as filled points (MATCHED or UNMATCHED), S* as hollow circles, a line from each matched S towards its
    S* (ERROR_LINE_SCALE times the error), and `text` (the replenishment, the tracking status) in the top-left
    corner. The line list is always there, empty when nothing is matched: the Image panel synchronises an image
    only with annotations that hold a circle or a points annotation, so an image without features still gets
    a set it can draw (nothing), not one it drops and then waits for.

    uv: S (N x 2); matched: (N,) bool, or None when nothing is matched (no pool, or no servo law);
    desired_uv: S* (M x 2); pairs: (matched S, its S*), each K x 2.
    """
    matched = np.zeros(len(uv), bool) if matched is None else np.asarray(matched, bool)
    if len(matched) != len(uv):
        raise ValueError(f"feature_annotations: {len(matched)} matched flags for {len(uv)} features")
    s = stamp(ns)
    points = []
    if len(uv):
        points.append(fm.PointsAnnotation(timestamp=s, type=fm.PointsAnnotationType.Points, points=_points(uv),
                                          outline_colors=[MATCHED if m else UNMATCHED for m in matched],
                                          thickness=5.0))
    tracked, desired = (np.asarray(p, float).reshape(-1, 2) for p in pairs)
    ends = np.empty((2 * len(tracked), 2))
    ends[0::2], ends[1::2] = tracked, tracked + ERROR_LINE_SCALE * (desired - tracked)
    points.append(fm.PointsAnnotation(timestamp=s, type=fm.PointsAnnotationType.LineList, points=_points(ends),
                                      outline_color=ERROR_LINE, thickness=2.0))
    circles = [fm.CircleAnnotation(timestamp=s, position=fm.Point2(x=float(u), y=float(v)), diameter=9.0,
                                   thickness=1.5, outline_color=DESIRED, fill_color=fm.Color(a=0.0))
               for u, v in desired_uv]
    texts = [fm.TextAnnotation(timestamp=s, position=fm.Point2(x=8.0, y=20.0), text=text, font_size=16.0,
                               text_color=TEXT, background_color=TEXT_BACKGROUND)] if text else []
    return fm.ImageAnnotations(circles=circles, points=points, texts=texts)


def point_cloud(ns, points_W):
    """The map points (N x 3, world frame) as an x, y, z float32 PointCloud."""
    points_W = np.ascontiguousarray(points_W, np.float32)
    fields = [fm.PackedElementField(name=name, offset=4 * i, type=fm.PackedElementFieldNumericType.Float32)
              for i, name in enumerate("xyz")]
    return fm.PointCloud(timestamp=stamp(ns), frame_id=WORLD, pose=planar_pose((0.0, 0.0, 0.0)), point_stride=12,
                         fields=fields, data=points_W.tobytes())


def wall_scene(ns, segments, height):
    """The world's wall surfaces at the robot's height (FloorPlan.segments, N x 2 x 2), drawn as vertical
    quads `height` tall."""
    corners = []
    for (x0, y0), (x1, y1) in np.asarray(segments, float):
        a, b = (x0, y0, 0.0), (x1, y1, 0.0)
        c, d = (x1, y1, height), (x0, y0, height)
        corners += [a, b, c, a, c, d]
    triangles = fm.TriangleListPrimitive(pose=planar_pose((0.0, 0.0, 0.0)), color=WALL,
                                         points=[fm.Point3(x=x, y=y, z=z) for x, y, z in corners])
    entity = fm.SceneEntity(timestamp=stamp(ns), frame_id=WORLD, id="walls", frame_locked=True,
                            triangles=[triangles])
    return fm.SceneUpdate(entities=[entity])
