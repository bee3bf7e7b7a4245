import pytest

from ts_drake.scenario import Scenario, world_sdf
from ts_drake.sensors.camera import CameraConfig
from ts_drake.world.views import CameraViews


@pytest.fixture(scope="session", autouse=True)
def vtk_render_window_held():
    """One small VTK view for the whole session. VTK terminates the process's EGL display when its last
    render window is freed, which destroys the OpenGL engine's context too; the engine then rebuilds it
    (test_opengl_engine checks that in a fresh process), but a test process that makes and frees VTK views
    all along would go through that many times. Held, the workers are as a process with one VTK view
    open."""
    views = CameraViews(world_sdf(Scenario()), CameraConfig(renderer="vtk", width=64, height=48))
    views.color()
    return views


@pytest.fixture(scope="session")
def camera_views():
    """The default world seen from the default stereo pair."""
    return CameraViews(world_sdf(Scenario()))


@pytest.fixture(scope="session")
def vtk_camera_views():
    """The same, rendered by Drake's VTK engine: for the SLAM tests whose scenes and bounds were measured on
    VTK's images (the default engine's are others: a walker pulls the SLAM less on them, for one)."""
    return CameraViews(world_sdf(Scenario()), CameraConfig(renderer="vtk"))
