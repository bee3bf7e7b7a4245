"""The two render engines: the default (RenderEngineVtk) and the alternative (RenderEngineGl) share
the camera model and the world.

GLX (RenderEngineGl) and EGL (RenderEngineVtk) contexts do not mix in one process (an X
BadAccess error), so every render by the alternative engine here runs in a fresh spawned
process, which starts its own Xvfb for GL; this process renders with the default one (the
`camera_views` fixture).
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
OTHER = next(engine for engine in RENDER_ENGINES if engine != DEFAULT)


pytestmark = pytest.mark.skipif(not x_display_available(), reason="no X display and no Xvfb (apt-get install xvfb)")


def test_the_default_engine_is_vtk():
    # The engine of every result in the docs; GL's sharper textures change the SLAM (performance.md).
    assert DEFAULT == "vtk" and OTHER == "gl"


def _markers(side):
    for mount in MOUNTS:
        assert_points_render_at_their_projections(side, mount, OTHER)


def _views(names, spacing):
    """Checks every view along `names` every 0.5 m; returns the grey images every `spacing` m along the first."""
    views = CameraViews(world_sdf(Scenario()), CameraConfig(renderer=OTHER))
    assert ENGINE_TYPES[OTHER] in views.render_engine_type
    for name in names:
        assert_lit_with_orb_features(views, name)
    return _grey_views(views, names[0], spacing)


def _grey_views(views, name, spacing):
    return [grey.astype(np.float32) for _, grey in grey_views(views, name, spacing)]


@pytest.mark.parametrize("side", ["left", "right"])
def test_the_other_engine_renders_a_world_point_at_its_projection(side):
    in_fresh_process(_markers, side)


def test_the_other_engines_views_are_lit_have_orb_features_and_match_the_defaults(camera_views):
    other = in_fresh_process(_views, ["LRU", "STT"], 5.0)
    assert ENGINE_TYPES[DEFAULT] in camera_views.render_engine_type
    default = _grey_views(camera_views, "LRU", 5.0)
    assert len(other) == len(default) >= 4
    # Same geometry, textures and intrinsics: the renders align to a small fraction of a pixel
    # (a 0.02 rad turn moves them 8 px), with a clear correlation peak; only the lighting differs.
    window = cv2.createHanningWindow(default[0].shape[::-1], cv2.CV_32F)
    for a, b in zip(default, other):
        (du, dv), peak = cv2.phaseCorrelate(a, b, window)
        assert np.hypot(du, dv) < 0.2 and peak > 0.2, f"{OTHER} shifted by ({du:.2f}, {dv:.2f}) px, peak {peak:.2f}"
        assert np.abs(a - b).mean() > 1.0  # two engines, not one twice
