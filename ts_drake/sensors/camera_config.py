"""The camera's configuration, intrinsics and mount on the robot, in numpy: what the estimator, the servo
law and the Drake cameras share, free of Drake (ts_drake.sensors.camera builds the Drake objects from it)."""

import math
from dataclasses import dataclass, field

import numpy as np

from ts_drake.checks import non_negative, rate, require
from ts_drake.checks import positive as positive_number
from ts_drake.ranges import closed, positive
from ts_drake.yaml_schema import show

# Optical frame C (z forward, x right, y down) in the robot frame R (x forward, y left, z up).
R_RC_LEVEL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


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
    # Render engine: "moderngl" (ts_drake's OpenGL 3.3 engine on EGL: mipmapped textures, the pair in one
    # pass, the same images on every processor met; 4x VTK's speed on the CPU, and the SLAM drifts less on
    # its images: docs/performance.md), "vtk" (RenderEngineVtk, headless through EGL; the engine of every
    # result in the docs made before 2026-12-24), or "gl" (RenderEngineGl: nearest-texel textures that
    # halve the SLAM's feature lifetime; it needs an X display, so a private Xvfb is started when DISPLAY
    # is unset, and takes at most five lights, so it has no camera fill light).
    renderer: str = "moderngl"
    # "moderngl" only: how elongated a texture footprint (a floor or wall seen at a grazing angle) may be,
    # in texels of the mip level sampled, before it is blurred to fit; 1 is OpenGL's isotropic rule.
    texture_anisotropy: float = 4.0
    # The range of each number (ts_drake/ranges.py).
    RANGES = {
        "rate_hz": closed(1, 1000, " Hz"),
        "width": closed(64, 4096, " px"), "height": closed(48, 4096, " px"),  # images a renderer can allocate
        "hfov_deg": closed(10, 170, " deg"), "baseline": closed(0.01, 2, " m"),
        "near": closed(0.01, 10, " m"), "far": positive(1000, " m"), "pixel_noise_std": closed(0, 255),
        "texture_anisotropy": closed(1, 16),
    }


DRAKE_RENDER_ENGINES = ("vtk", "gl")  # RgbdSensor engines; "moderngl" is ts_drake's own
RENDER_ENGINES = (*DRAKE_RENDER_ENGINES, "moderngl")
MIN_IMAGE = (64, 48)  # smaller images hold too few pixels for the ORB front end


def check_camera(c: CameraConfig):
    """ConfigError naming the field (`camera.`) for a bad value."""
    require(c.mode in ("stereo", "rgbd"), f"camera.mode must be one of stereo, rgbd, got {show(c.mode)}")
    require(c.enabled in ("auto", "on", "off"), f"camera.enabled must be one of auto, on, off, got {show(c.enabled)}")
    require(c.renderer in RENDER_ENGINES,
            f"camera.renderer must be one of {', '.join(RENDER_ENGINES)}, got {show(c.renderer)}")
    require(isinstance(c.texture_anisotropy, (int, float)) and math.isfinite(c.texture_anisotropy)
            and c.texture_anisotropy >= 1,
            f"camera.texture_anisotropy must be a number of at least 1, got {show(c.texture_anisotropy)}")
    rate(c.rate_hz, "camera.rate_hz")
    for name, least in zip(("width", "height"), MIN_IMAGE):
        value = getattr(c, name)
        require(isinstance(value, int) and value >= least,
                f"camera.{name} must be an integer of at least {least} px, got {show(value)}")
    require(0 < c.hfov_deg < 180, f"camera.hfov_deg must be in (0, 180), got {show(c.hfov_deg)}")
    require(len(c.principal_point) in (0, 2), "camera.principal_point must be [] or [cx, cy]")
    if c.principal_point:
        cx, cy = c.principal_point
        require(0 < cx < c.width and 0 < cy < c.height, f"camera.principal_point must lie inside the "
                f"{c.width} x {c.height} image (0 < cx < {c.width}, 0 < cy < {c.height}), "
                f"got {show(c.principal_point)}")
    positive_number(c.baseline, "camera.baseline", " [m]")
    require(len(c.mount_xyz) == 3, "camera.mount_xyz must be [x, y, z]")
    require(len(c.mount_rpy_deg) == 3, "camera.mount_rpy_deg must be [roll, pitch, yaw]")
    positive_number(c.near, "camera.near", " [m]")
    require(c.far > c.near, f"camera.far must exceed camera.near ({c.near}), got {show(c.far)}")
    non_negative(c.pixel_noise_std, "camera.pixel_noise_std")


def focal_length_px(config: CameraConfig):
    return 0.5 * config.width / np.tan(np.radians(config.hfov_deg) / 2)


def principal_point(config: CameraConfig):
    """(cx, cy) [px], Drake's pixel convention."""
    return tuple(config.principal_point) or ((config.width + 1) / 2, (config.height + 1) / 2)


def intrinsic_matrix(config: CameraConfig):
    """K (3 x 3, square pixels), Drake's pixel convention (pixel centres at i + 0.5)."""
    f = focal_length_px(config)
    cx, cy = principal_point(config)
    return np.array([[f, 0, cx], [0, f, cy], [0, 0, 1]])


def rotation_from_rpy(rpy):
    """R = Rz(yaw) Ry(pitch) Rx(roll) [rad], as Drake's RollPitchYaw computes it (the same bits)."""
    c0, c1, c2 = (math.cos(a) for a in rpy)  # the C library's, as Drake's
    s0, s1, s2 = (math.sin(a) for a in rpy)
    c2_s1, s2_s1 = c2 * s1, s2 * s1
    return np.array([[c2 * c1, c2_s1 * s0 - s2 * c0, c2_s1 * c0 + s2 * s0],
                     [s2 * c1, s2_s1 * s0 + c2 * c0, s2_s1 * c0 - c2 * s0],
                     [-s1, c1 * s0, c1 * c0]])


def left_camera_mount(config: CameraConfig):
    """(R_RC, p_RC): the left optical frame's rotation and origin in the robot base frame."""
    return rotation_from_rpy(np.radians(config.mount_rpy_deg)) @ R_RC_LEVEL, np.array(config.mount_xyz, float)


def left_camera_mount_matrix(config: CameraConfig):
    """X_RC as a 4 x 4 homogeneous matrix."""
    R, p = left_camera_mount(config)
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, p
    return X


def project_camera_points(config: CameraConfig, p_C, K=None):
    """Pinhole projection of points in the camera frame (N x 3): (u, v, depth), Drake's pixel convention.
    K: the intrinsics to project with (default: the camera's own)."""
    p_C = np.asarray(p_C, float)
    K = intrinsic_matrix(config) if K is None else K
    z = p_C[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        return K[0, 0] * p_C[:, 0] / z + K[0, 2], K[1, 1] * p_C[:, 1] / z + K[1, 2], z
