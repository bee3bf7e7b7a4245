"""The stereo pair (or one RGB-D camera) on the robot, rendered by RenderEngineVtk or RenderEngineGl."""

from dataclasses import dataclass, field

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
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.sensors import CameraInfo, RgbdSensor

RENDERER = "cameras"  # the SceneGraph renderer's name
RENDER_ENGINES = ("vtk", "gl")

# Optical frame C (z forward, x right, y down) in the robot frame R (x forward, y left, z up).
R_RC_LEVEL = RotationMatrix(np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]))


@dataclass
class CameraConfig:
    # "stereo": left + right colour images; "rgbd": colour + depth from the left camera only.
    mode: str = "stereo"
    # Whether the cameras are rendered: "auto" (only for methods that use images), "on" or "off".
    enabled: str = "auto"
    # Frame rate [Hz] (paper: 30; at most 1000). Methods with a latency need it below 1 / rate.
    rate_hz: float = 30.0
    # Image size [px] (paper: 640 x 480; at least 64 x 48).
    width: int = 640
    height: int = 480
    # Horizontal field of view [deg]; sets fx = fy = (width / 2) / tan(hfov / 2) (80 deg: 381.362 px at 640).
    hfov_deg: float = 80.0
    # Principal point [px], inside the image; empty means the paper's convention ((width + 1) / 2,
    # (height + 1) / 2).
    principal_point: list[float] = field(default_factory=list)
    # Stereo baseline [m] (paper: 0.07); the right camera is this far along the left camera's +x.
    baseline: float = 0.07
    # Left optical centre in the robot frame [m] (paper: (0.1, 0, 0.3)).
    mount_xyz: list[float] = field(default_factory=lambda: [0.1, 0.0, 0.3])
    # Mount rotation from the level forward camera, roll-pitch-yaw about the robot axes [deg].
    mount_rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Clipping range of colour and depth [m] (paper: 0.1 - 20).
    near: float = 0.1
    far: float = 20.0
    # Standard deviation of additive Gaussian pixel noise [grey levels, 0-255]; 0 disables it.
    pixel_noise_std: float = 0.0
    # Render engine: "vtk" (RenderEngineVtk, headless through EGL; every result in the README) or
    # "gl" (RenderEngineGl, 1.9x faster on the CPU, but sharper textures that halve the SLAM's
    # feature lifetime: docs/performance.md; it needs an X display, so a private Xvfb is started
    # when DISPLAY is unset, and takes at most five lights, so it has no camera fill light).
    renderer: str = "vtk"


def focal_length_px(config: CameraConfig):
    return 0.5 * config.width / np.tan(np.radians(config.hfov_deg) / 2)


def camera_info(config: CameraConfig):
    """Pinhole intrinsics (square pixels)."""
    f = focal_length_px(config)
    cx, cy = config.principal_point or ((config.width + 1) / 2, (config.height + 1) / 2)
    return CameraInfo(config.width, config.height, f, f, cx, cy)


def intrinsic_matrix(config: CameraConfig):
    info = camera_info(config)
    return np.array([[info.focal_x(), 0, info.center_x()], [0, info.focal_y(), info.center_y()], [0, 0, 1]])


def left_camera_pose(config: CameraConfig):
    """X_RC: the left optical frame in the robot base frame."""
    tilt = RotationMatrix(RollPitchYaw(np.radians(config.mount_rpy_deg)))
    return RigidTransform(tilt @ R_RC_LEVEL, config.mount_xyz)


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
    """The cameras' render engine ("vtk" or "gl"), lit by `lights` (default: the room's lights)."""
    if engine not in RENDER_ENGINES:
        raise ValueError(f"camera.renderer must be one of {', '.join(RENDER_ENGINES)}, got '{engine}'")
    if engine == "gl":
        from ts_drake.sensors.x_display import ensure_x_display

        ensure_x_display()
        return MakeRenderEngineGl(RenderEngineGlParams(lights=room_lights(camera_fill=False) if lights is None
                                                       else lights,
                                                       default_clear_color=Rgba(0.6, 0.6, 0.6)))
    return MakeRenderEngineVtk(RenderEngineVtkParams(lights=room_lights() if lights is None else lights,
                                                     default_clear_color=[0.6, 0.6, 0.6]))


def add_cameras(builder, scene_graph, parent_frame_id, config: CameraConfig):
    """Adds the RgbdSensors; returns {"left": sensor[, "right": sensor]}.

    RgbdSensor renders only when one of its image ports is evaluated, so a
    consumer that evaluates each image once per frame renders each image once.
    """
    if not scene_graph.HasRenderer(RENDERER):
        scene_graph.AddRenderer(RENDERER, make_render_engine(config.renderer))
    core = RenderCameraCore(RENDERER, camera_info(config), ClippingRange(config.near, config.far), RigidTransform())
    color = ColorRenderCamera(core, False)
    depth = DepthRenderCamera(core, DepthRange(config.near, config.far))
    poses = {"left": left_camera_pose(config)}
    if config.mode == "stereo":
        poses["right"] = right_camera_pose(config)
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


def project_camera_points(config: CameraConfig, p_C, K=None):
    """Pinhole projection of points in the camera frame (N x 3): (u, v, depth), Drake's pixel convention.
    K: the intrinsics to project with (default: the camera's own)."""
    p_C = np.asarray(p_C, float)
    K = intrinsic_matrix(config) if K is None else K
    z = p_C[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        return K[0, 0] * p_C[:, 0] / z + K[0, 2], K[1, 1] * p_C[:, 1] / z + K[1, 2], z


def robot_pose_transform(pose):
    """X_WR of a planar robot pose (x, y, theta)."""
    return RigidTransform(RotationMatrix.MakeZRotation(pose[2]), [pose[0], pose[1], 0.0])
