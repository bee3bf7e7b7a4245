"""The stereo pair (or one RGB-D camera) on the robot: RgbdSensors rendered by RenderEngineVtk or
RenderEngineGl, or ts_drake's OpenGL engine (ts_drake.sensors.opengl_cameras), all drawing SceneGraph's scene."""

import numpy as np
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    LightParameter,
    MakeRenderEngineGl,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineGlParams,
    RenderEngineVtkParams,
    Rgba,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from ts_drake.sensors import camera_config
from ts_drake.sensors.camera_config import (  # noqa: F401 (the camera's names, kept here for their users)
    DRAKE_RENDER_ENGINES,
    RENDER_ENGINES,
    CameraConfig,
    focal_length_px,
    intrinsic_matrix,
    left_camera_mount,
    principal_point,
    project_camera_points,
)

RENDERER = "cameras"  # the SceneGraph renderer's name

R_RC_LEVEL = RotationMatrix(camera_config.R_RC_LEVEL)


def camera_info(config: CameraConfig):
    """Pinhole intrinsics (square pixels)."""
    f = focal_length_px(config)
    cx, cy = principal_point(config)
    return CameraInfo(config.width, config.height, f, f, cx, cy)


def left_camera_pose(config: CameraConfig):
    """X_RC: the left optical frame in the robot base frame."""
    R, p = left_camera_mount(config)
    return RigidTransform(RotationMatrix(R), p)


def right_camera_pose(config: CameraConfig):
    return left_camera_pose(config) @ RigidTransform([config.baseline, 0.0, 0.0])


def room_lights(camera_fill=True):
    """Lights of a room with diffuse ceiling lighting.

    Four oblique world lights light every wall face whatever its orientation,
    one from below lights the ceiling, and a weak light at the camera fills in.
    The default headlight alone leaves walls and floors black at grazing angles.
    """
    oblique = [[sx, sy, -1.0] for sx in (-1.0, 1.0) for sy in (-1.0, 1.0)]
    lights = [LightParameter(type="directional", frame="world", direction=d, intensity=0.45) for d in oblique]
    lights.append(LightParameter(type="directional", frame="world", direction=[0.0, 0.0, 1.0], intensity=0.5))
    if camera_fill:
        lights.append(LightParameter(type="directional", frame="camera", direction=[0.0, 0.0, 1.0], intensity=0.3))
    return lights


def make_render_engine(engine="vtk", lights=None):
    """The cameras' Drake render engine ("vtk" or "gl"), lit by `lights` (default: the room's lights)."""
    if engine not in DRAKE_RENDER_ENGINES:
        raise ValueError(f"a Drake render engine is one of {', '.join(DRAKE_RENDER_ENGINES)}, got '{engine}'")
    if engine == "gl":
        from ts_drake.sensors.x_display import ensure_x_display

        ensure_x_display()
        return MakeRenderEngineGl(RenderEngineGlParams(lights=room_lights(camera_fill=False) if lights is None
                                                       else lights,
                                                       default_clear_color=Rgba(0.6, 0.6, 0.6)))
    return MakeRenderEngineVtk(RenderEngineVtkParams(lights=room_lights() if lights is None else lights,
                                                     default_clear_color=[0.6, 0.6, 0.6]))


def pinhole_camera(config: CameraConfig):
    """The ts_drake.render.opengl.PinholeCamera of `config`: Drake's intrinsics and clipping range."""
    from ts_drake.render.opengl import PinholeCamera

    f = focal_length_px(config)
    cx, cy = principal_point(config)
    return PinholeCamera(config.width, config.height, f, f, cx, cy, config.near, config.far)


def add_cameras(builder, scene_graph, parent_frame_id, config: CameraConfig, lights=None):
    """Adds the cameras; returns {"left": sensor[, "right": sensor]}, each with RgbdSensor's port accessors.

    A camera renders only when one of its image ports is evaluated, so a consumer that evaluates each image
    once per frame renders each image once (the OpenGL engine draws both of a pair at the first).
    """
    poses = {"left": left_camera_pose(config)}
    if config.mode == "stereo":
        poses["right"] = right_camera_pose(config)
    if config.renderer == "moderngl":
        from ts_drake.sensors.opengl_cameras import OpenGlCameras

        cameras = builder.AddSystem(OpenGlCameras(parent_frame_id, poses, pinhole_camera(config),
                                                  room_lights() if lights is None else lights,
                                                  anisotropy=config.texture_anisotropy))
        cameras.set_name("cameras")
        builder.Connect(scene_graph.get_query_output_port(), cameras.query_object_input_port())
        return cameras.camera_ports()
    if not scene_graph.HasRenderer(RENDERER):
        scene_graph.AddRenderer(RENDERER, make_render_engine(config.renderer))
    core = RenderCameraCore(RENDERER, camera_info(config), ClippingRange(config.near, config.far), RigidTransform())
    color = ColorRenderCamera(core, False)
    depth = DepthRenderCamera(core, DepthRange(config.near, config.far))
    sensors = {}
    for side, X_RC in poses.items():
        sensor = builder.AddSystem(RgbdSensor(parent_frame_id, X_RC, color, depth))
        sensor.set_name(f"{side}_camera")
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        sensors[side] = sensor
    return sensors


def project_points(config: CameraConfig, X_WC: RigidTransform, points_W):
    """Pinhole projection of world points (N x 3) into the camera: (u, v, depth) arrays.

    Pixel coordinates follow Drake's renderer: the centre of the pixel in
    column i, row j is at (i + 0.5, j + 0.5). (OpenCV puts it at (i, j).)
    """
    return project_camera_points(config, X_WC.inverse().multiply(np.asarray(points_W, float).T).T)


def robot_pose_transform(pose):
    """X_WR of a planar robot pose (x, y, theta)."""
    return RigidTransform(RotationMatrix.MakeZRotation(pose[2]), [pose[0], pose[1], 0.0])
