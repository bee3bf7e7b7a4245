"""The render engines: the default (ts_drake's OpenGL engine, moderngl) and the two Drake ones (RenderEngineVtk,
RenderEngineGl) share the camera model and the world.

GLX (RenderEngineGl) and EGL contexts do not mix in one process (an X BadAccess error), so every render by
another engine here runs in a fresh spawned process, which starts its own Xvfb for GL; this process renders
with the default one (the `camera_views` fixture). test_camera.py checks VTK's projections beside the
default's, in one process (both EGL).
"""

import cv2
import numpy as np
import pytest
from test_camera import ENGINE_TYPES, MOUNTS, assert_points_render_at_their_projections
from test_world import assert_lit_with_orb_features, grey_views

from ts_drake.child_process import in_fresh_process
from ts_drake.scenario import Scenario, world_sdf
from ts_drake.sensors.camera import RENDER_ENGINES, CameraConfig
from ts_drake.sensors.x_display import x_display_available
from ts_drake.world.views import CameraViews

DEFAULT = CameraConfig().renderer
OTHERS = [engine for engine in RENDER_ENGINES if engine != DEFAULT]


def _needs_x(engine):
    return pytest.param(engine, marks=pytest.mark.skipif(
        engine == "gl" and not x_display_available(), reason="no X display and no Xvfb (apt-get install xvfb)"))


def test_the_default_engine_is_ts_drakes_opengl_engine():
    # It passed the fidelity checks against VTK (docs/performance.md); the other two stay selectable.
    assert DEFAULT == "moderngl" and OTHERS == ["vtk", "gl"]


def _markers(side, engine):
    for mount in MOUNTS:
        assert_points_render_at_their_projections(side, mount, engine)


def _views(engine, names, spacing):
    """Checks every view along `names` every 0.5 m; returns the grey images every `spacing` m along the first."""
    views = CameraViews(world_sdf(Scenario()), CameraConfig(renderer=engine))
    assert ENGINE_TYPES[engine] in views.render_engine_type
    for name in names:
        assert_lit_with_orb_features(views, name)
    return _grey_views(views, names[0], spacing)


def _grey_views(views, name, spacing):
    return [grey.astype(np.float32) for _, grey in grey_views(views, name, spacing)]


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("engine", [_needs_x("gl")])
def test_gl_renders_a_world_point_at_its_projection(side, engine):
    in_fresh_process(_markers, side, engine)


@pytest.mark.slow
@pytest.mark.parametrize("engine", [_needs_x(engine) for engine in OTHERS])
def test_the_other_engines_views_are_lit_have_orb_features_and_match_the_defaults(camera_views, engine):
    other = in_fresh_process(_views, engine, ["LRU", "STT"], 5.0)
    assert ENGINE_TYPES[DEFAULT] in camera_views.render_engine_type
    default = _grey_views(camera_views, "LRU", 5.0)
    assert len(other) == len(default) >= 4
    # Same geometry, textures and intrinsics: the renders align to a small fraction of a pixel
    # (a 0.02 rad turn moves them 8 px), with a clear correlation peak; only the lighting and the texture
    # filtering differ.
    window = cv2.createHanningWindow(default[0].shape[::-1], cv2.CV_32F)
    for a, b in zip(default, other):
        (du, dv), peak = cv2.phaseCorrelate(a, b, window)
        assert np.hypot(du, dv) < 0.2 and peak > 0.2, f"{engine} shifted by ({du:.2f}, {dv:.2f}) px, peak {peak:.2f}"
        assert np.abs(a - b).mean() > 1.0  # two engines, not one twice
