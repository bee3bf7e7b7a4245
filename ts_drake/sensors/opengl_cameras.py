"""OpenGlCameras: the robot's cameras drawn by ts_drake's OpenGL engine from SceneGraph's own scene.

It reads SceneGraph's query port as RgbdSensor does: the perception geometries (shapes, perception
properties, labels) from the inspector, their poses and the camera's parent frame from the QueryObject. So
the world it draws is the one every other engine and the Meshcat replay see, walkers included; its ports
and image types are RgbdSensor's, one set a camera.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import QueryObject, Role
from pydrake.systems.framework import LeafSystem, ValueProducer
from pydrake.systems.sensors import ImageDepth32F, ImageLabel16I, ImageRgba8U

from ts_drake.render.opengl import Light, OpenGlRenderer, PinholeCamera
from ts_drake.render.scene import perception_scene


def lights_from_parameters(lights):
    """ts_drake.render.opengl.Light list of Drake LightParameter directional lights."""
    chosen = []
    for light in lights:
        if light.type != "directional":
            raise ValueError(f"camera.renderer 'moderngl' takes directional lights only, got '{light.type}'")
        chosen.append(Light(tuple(light.direction), float(light.intensity), light.frame == "camera"))
    return chosen


class CameraPorts:
    """One camera's ports on an OpenGlCameras, named as RgbdSensor's accessors."""

    def __init__(self, system, side):
        self.system, self.side = system, side

    def color_image_output_port(self):
        return self.system.GetOutputPort(f"{self.side}_color_image")

    def depth_image_32F_output_port(self):
        return self.system.GetOutputPort(f"{self.side}_depth_image_32f")

    def label_image_output_port(self):
        return self.system.GetOutputPort(f"{self.side}_label_image")

    def query_object_input_port(self):
        return self.system.query_object_input_port()

    def GetMyContextFromRoot(self, root_context):
        return self.system.GetMyContextFromRoot(root_context)


class OpenGlCameras(LeafSystem):
    """Colour, depth and label images of cameras rigidly mounted on one SceneGraph frame.

    .. pydrake_system::

        name: OpenGlCameras
        input_ports:
        - query_object
        output_ports:
        - <side>_color_image
        - <side>_depth_image_32f
        - <side>_label_image

    One output set a camera (`sides`: e.g. left, right). The colour images of all cameras are drawn
    together, in one cache entry, the first time one is asked for at a context; the depth and label images
    likewise, in a second pass only if asked for. The OpenGL context is made at that first evaluation, in
    the process that simulates (so a diagram built in one process can run in a worker).
    """

    def __init__(self, parent_frame_id, X_PCs, camera: PinholeCamera, lights, threads=2,
                 background=(0.6, 0.6, 0.6), anisotropy=4.0):
        """`X_PCs`: {side: RigidTransform of the optical frame in the parent frame}; `lights`: Drake
        LightParameter list (directional)."""
        super().__init__()
        self._parent, self._sides = parent_frame_id, list(X_PCs)
        self._X_PCs = [X.GetAsMatrix4() for X in X_PCs.values()]
        self._camera, self._lights = camera, lights_from_parameters(lights)
        self._threads, self._background, self._anisotropy = threads, background, anisotropy
        self._renderer, self._scene_version, self._scene = None, None, []
        self._query = self.DeclareAbstractInputPort("query_object", AbstractValue.Make(QueryObject()))
        views = len(self._sides)
        shape = (views, camera.height, camera.width)
        self._colors = self.DeclareCacheEntry(
            "colour images", ValueProducer(allocate=AbstractValue.Make(np.zeros((*shape, 4), np.uint8)).Clone,
                                           calc=self._calc_colors),
            {self._query.ticket()})
        self._depths = self.DeclareCacheEntry(
            "depth and label images",
            ValueProducer(allocate=AbstractValue.Make((np.zeros(shape, np.float32), np.zeros(shape, np.int16))).Clone,
                          calc=self._calc_depths),
            {self._query.ticket()})
        w, h = camera.width, camera.height
        for view, side in enumerate(self._sides):
            self.DeclareAbstractOutputPort(f"{side}_color_image", lambda: AbstractValue.Make(ImageRgba8U(w, h)),
                                           self._color_output(view), {self._colors.ticket()})
            self.DeclareAbstractOutputPort(f"{side}_depth_image_32f",
                                           lambda: AbstractValue.Make(ImageDepth32F(w, h)),
                                           self._depth_output(view, 0), {self._depths.ticket()})
            self.DeclareAbstractOutputPort(f"{side}_label_image", lambda: AbstractValue.Make(ImageLabel16I(w, h)),
                                           self._depth_output(view, 1), {self._depths.ticket()})

    def query_object_input_port(self):
        return self._query

    def camera_ports(self):
        """{side: CameraPorts}, as add_cameras returns RgbdSensors."""
        return {side: CameraPorts(self, side) for side in self._sides}

    @property
    def device(self):
        """What draws (None before the first image)."""
        return None if self._renderer is None else self._renderer.device

    def _poses(self, context):
        """(camera poses X_WC, {geometry id: X_WG}) at `context`, after (re)loading the scene if SceneGraph's
        geometry changed."""
        query = self._query.Eval(context)
        inspector = query.inspector()
        if self._renderer is None:
            self._renderer = OpenGlRenderer(self._camera, len(self._sides), self._background, self._lights,
                                            self._threads, self._anisotropy)
        version = inspector.geometry_version()
        if self._scene_version is None or not version.IsSameAs(self._scene_version, Role.kPerception):
            self._renderer.clear()
            self._scene = perception_scene(inspector)
            for geometry in self._scene:
                self._renderer.add_geometry(geometry.geometry_id, geometry.mesh, geometry.label)
            self._scene_version = version
        X_WP = query.GetPoseInWorld(self._parent).GetAsMatrix4()
        poses = {g.geometry_id: query.GetPoseInWorld(g.geometry_id).GetAsMatrix4() for g in self._scene}
        return [X_WP @ X_PC for X_PC in self._X_PCs], poses

    def _calc_colors(self, context, value):
        X_WCs, poses = self._poses(context)
        value.set_value(self._renderer.render_color(X_WCs, poses))

    def _calc_depths(self, context, value):
        X_WCs, poses = self._poses(context)
        value.set_value(self._renderer.render_depth_label(X_WCs, poses))

    def _color_output(self, view):
        def calc(context, output):
            output.get_mutable_value().mutable_data[:] = self._colors.Eval(context)[view]
        return calc

    def _depth_output(self, view, which):
        def calc(context, output):
            output.get_mutable_value().mutable_data[..., 0] = self._depths.Eval(context)[which][view]
        return calc

