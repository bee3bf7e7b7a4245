import pytest

from ts_drake.scenario import Scenario, world_sdf
from ts_drake.world.views import CameraViews


@pytest.fixture(scope="session")
def camera_views():
    """The default world seen from the default stereo pair."""
    return CameraViews(world_sdf(Scenario()))
