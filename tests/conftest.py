import pytest

from ts_drake.scenario import Scenario, world_sdf
from ts_drake.sensors.camera import CameraConfig
from ts_drake.world.views import CameraViews


@pytest.fixture(scope="session")
def camera_views():
    """The default world seen from the default stereo pair."""
    return CameraViews(world_sdf(Scenario()))


@pytest.fixture(scope="session")
def vtk_camera_views():
    """The same, rendered by Drake's VTK engine: for the SLAM tests whose scenes and bounds were measured on
    VTK's images (the default engine's are others: a walker pulls the SLAM less on them, for one)."""
    return CameraViews(world_sdf(Scenario()), CameraConfig(renderer="vtk"))
