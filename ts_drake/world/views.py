"""Views of the world from the robot's cameras at given poses, without the closed loop.

For tests, benchmarks and offline SLAM experiments: the same world, robot and
camera systems as the simulation, posed directly.
"""

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from ts_drake.plant.geometry import add_scene_geometry
from ts_drake.sensors.camera import RENDERER, CameraConfig, add_cameras
from ts_drake.sensors.frame_grabber import rgb
from ts_drake.world.walkers import WALKER_SDF


class CameraViews:
    def __init__(self, world_sdf, config: CameraConfig | None = None, render_engine=None, walkers=(), lights=None):
        """`render_engine`, if given, replaces the Drake engine the camera config makes, and `lights` the
        OpenGL engine's (benchmarks of their cost); `walkers` (WalkerPath list) are posed at the time of
        `set_time`."""
        self.config = config or CameraConfig()
        builder = DiagramBuilder()
        geometry = add_scene_geometry(builder, world_sdf, walkers, WALKER_SDF)
        if render_engine is not None:
            geometry.scene_graph.AddRenderer(RENDERER, render_engine)
        self.sensors = add_cameras(builder, geometry.scene_graph, geometry.base_frame_id, self.config, lights)
        self.render_engine_type = (geometry.scene_graph.GetRendererTypeName(RENDERER)
                                   if geometry.scene_graph.HasRenderer(RENDERER) else self.config.renderer)
        self._pose = builder.AddSystem(ConstantVectorSource(np.zeros(3)))
        builder.Connect(self._pose.get_output_port(), geometry.robot_pose_input)
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()

    @property
    def render_device(self):
        """What draws the images: the Drake engine's type, or the OpenGL engine's device (after a render)."""
        system = getattr(self.sensors["left"], "system", None)
        return self.render_engine_type if system is None else system.device

    def set_pose(self, pose):
        """Moves the robot to the planar pose (x, y, theta)."""
        self._pose.GetMyContextFromRoot(self.context).get_mutable_numeric_parameter(0).SetFromVector(pose)

    def set_time(self, t):
        """The time the walkers are posed at."""
        self.context.SetTime(t)

    def _sensor_context(self, side):
        sensor = self.sensors[side]
        return sensor, sensor.GetMyContextFromRoot(self.context)

    def color(self, side="left"):
        """H x W x 3 RGB uint8 image of `side` at the current pose."""
        sensor, context = self._sensor_context(side)
        return rgb(sensor.color_image_output_port().Eval(context))

    def depth(self, side="left"):
        """H x W float32 depth [m] (inf beyond the far clip) of `side` at the current pose."""
        sensor, context = self._sensor_context(side)
        return np.array(sensor.depth_image_32F_output_port().Eval(context).data)[..., 0]
