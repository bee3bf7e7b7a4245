import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from ts_drake.plant.geometry import add_scene_geometry
from ts_drake.scenario import Scenario, world_sdf
from ts_drake.sensors.camera import CameraConfig, add_cameras


class WorldCameras:
    """The world and the robot's cameras at a settable robot pose, without the closed loop."""

    def __init__(self, config=None):
        self.config = config or CameraConfig()
        builder = DiagramBuilder()
        geometry = add_scene_geometry(builder, world_sdf(Scenario()))
        self.sensors = add_cameras(builder, geometry.scene_graph, geometry.base_frame_id, self.config)
        self._pose = builder.AddSystem(ConstantVectorSource(np.zeros(3)))
        builder.Connect(self._pose.get_output_port(), geometry.to_pose.get_input_port())
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()

    def color(self, pose, side="left"):
        self._pose.GetMyContextFromRoot(self.context).get_mutable_numeric_parameter(0).SetFromVector(pose)
        sensor = self.sensors[side]
        return np.array(sensor.color_image_output_port().Eval(sensor.GetMyContextFromRoot(self.context)).data)[..., :3]


@pytest.fixture(scope="session")
def world_cameras():
    return WorldCameras()
