"""ts_drake's OpenGL engine (camera.renderer: moderngl): the scene SceneGraph holds, drawn with Drake's
camera model, against closed forms and against RenderEngineVtk on the same scene.

Both engines draw through EGL, so they share this process.
"""

import cv2
import numpy as np
import pytest
from pydrake.geometry import (
    Box,
    Capsule,
    ClippingRange,
    ColorRenderCamera,
    Cylinder,
    DepthRange,
    DepthRenderCamera,
    Ellipsoid,
    GeometryInstance,
    LightParameter,
    Mesh,
    PerceptionProperties,
    RenderCameraCore,
    RenderLabel,
    Rgba,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import RgbdSensor

from ts_drake import MODELS_DIR
from ts_drake.child_process import in_fresh_process
from ts_drake.render.opengl import EMPTY_LABEL
from ts_drake.render.scene import SceneError
from ts_drake.sensors import camera
from ts_drake.sensors.opengl_cameras import OpenGlCameras

SMALL = camera.CameraConfig(width=320, height=240, hfov_deg=70.0, principal_point=[158.3, 121.7])
# A camera 1.2 m up, looking along world +x, rolled and pitched, so that no frame coincides with another.
X_WC = RigidTransform(RotationMatrix(RollPitchYaw(np.radians([-95.0, 3.0, -88.0]))), [0.2, -0.1, 1.2])


def write_png(path, rgb):
    assert cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))


def _properties(diffuse=(1.0, 1.0, 1.0, 1.0), label=1, diffuse_map=None):
    properties = PerceptionProperties()
    properties.AddProperty("phong", "diffuse", Rgba(*diffuse))
    properties.AddProperty("label", "id", RenderLabel(label))
    if diffuse_map is not None:
        properties.AddProperty("phong", "diffuse_map", str(diffuse_map))
    return properties


def render(geometries, config=SMALL, lights=None, renderer="moderngl", pose=X_WC):
    """(colour H x W x 3, depth H x W, label H x W) of anchored `geometries` [(shape, X_WG, properties)]."""
    lights = camera.room_lights() if lights is None else lights
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    source = scene_graph.RegisterSource("test")
    for i, (shape, X_WG, properties) in enumerate(geometries):
        gid = scene_graph.RegisterAnchoredGeometry(source, GeometryInstance(X_WG, shape, f"g{i}"))
        scene_graph.AssignRole(source, gid, properties)
    if renderer == "moderngl":
        system = builder.AddSystem(OpenGlCameras(scene_graph.world_frame_id(), {"left": pose},
                                                 camera.pinhole_camera(config), lights))
        ports = system.camera_ports()["left"]
    else:
        scene_graph.AddRenderer(camera.RENDERER, camera.make_render_engine(renderer, lights))
        core = RenderCameraCore(camera.RENDERER, camera.camera_info(config),
                                ClippingRange(config.near, config.far), RigidTransform())
        system = ports = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), pose,
                                                      ColorRenderCamera(core, False),
                                                      DepthRenderCamera(core, DepthRange(config.near, config.far))))
    builder.Connect(scene_graph.get_query_output_port(), ports.query_object_input_port())
    diagram = builder.Build()
    context = system.GetMyContextFromRoot(diagram.CreateDefaultContext())
    color = np.array(ports.color_image_output_port().Eval(context).data)[..., :3]
    depth = np.array(ports.depth_image_32F_output_port().Eval(context).data)[..., 0]
    label = np.array(ports.label_image_output_port().Eval(context).data)[..., 0]
    return color, depth, label


def _in_front(distance, rpy_deg=(0, 0, 0)):
    """X_WG of a frame `distance` m along the camera's optical axis, rotated by rpy (degrees) in the camera."""
    return X_WC @ RigidTransform(RotationMatrix(RollPitchYaw(np.radians(rpy_deg))), [0.0, 0.0, distance])


def test_depth_matches_the_geometry_within_a_millimetre_at_five_metres():
    # A 20 x 20 m slab whose near face is 5 m ahead, turned 35 degrees about the camera's y axis.
    turn = 35.0
    X_WG = _in_front(5.0, (0, turn, 0)) @ RigidTransform([0.0, 0.0, 0.05])
    _, depth, label = render([(Box(20.0, 20.0, 0.1), X_WG, _properties())])
    K = camera.intrinsic_matrix(SMALL)
    rows, cols = np.nonzero(label == 1)
    assert len(rows) > 0.9 * depth.size
    # The near face is the plane n . p = 5 cos(turn) in the camera frame, n = (sin(turn), 0, cos(turn)).
    n = np.array([np.sin(np.radians(turn)), 0.0, np.cos(np.radians(turn))])
    rays = np.linalg.solve(K, np.stack([cols + 0.5, rows + 0.5, np.ones_like(cols, float)]))
    expected = 5.0 * n[2] / (n @ rays)
    error = np.abs(depth[rows, cols] - expected)
    assert error.max() < 1e-3, f"depth off by up to {error.max() * 1e3:.2f} mm"
    assert np.isinf(depth[label == EMPTY_LABEL]).all()


def test_a_lit_face_has_the_closed_form_colour_and_the_lights_their_frames():
    # A face turned to the camera (normal -z of the camera), lit by a camera-frame light along the optical
    # axis (0.8) and by a world light travelling along world -z (0.5), which the camera's pitch and roll let
    # graze it.
    lights = [LightParameter(type="directional", frame="camera", direction=[0, 0, 1], intensity=0.8),
              LightParameter(type="directional", frame="world", direction=[0, 0, -1], intensity=0.5)]
    diffuse = (0.5, 0.25, 1.0, 1.0)
    color, _, label = render([(Box(1.0, 1.0, 1.0), _in_front(3.0), _properties(diffuse))], lights=lights)
    h, w = label.shape
    n_W = X_WC.rotation().matrix() @ [0.0, 0.0, -1.0]
    assert 0.02 < n_W[2] < 0.2
    expected = np.rint(255 * (0.8 + 0.5 * n_W[2]) * np.array(diffuse[:3]))
    assert np.abs(color[h // 2, w // 2].astype(int) - expected).max() <= 1
    # From above, the top face sees both lights: it is brighter than the camera light alone gives.
    above = RigidTransform(RotationMatrix(RollPitchYaw(np.radians([180.0, 0.0, 0.0]))), [0.0, 0.0, 4.0])
    top, _, _ = render([(Box(1.0, 1.0, 1.0), RigidTransform(), _properties(diffuse))], lights=lights, pose=above)
    expected = np.minimum(255, np.rint(255 * 1.3 * np.array(diffuse[:3])))
    assert np.abs(top[h // 2, w // 2].astype(int) - expected).max() <= 1


def test_a_texture_is_drawn_the_right_way_up_and_round(tmp_path):
    # Quadrants of distinct colours on the face a box turns to the camera (+z of its frame faces it).
    image = np.zeros((64, 64, 3), np.uint8)
    image[:32, :32], image[:32, 32:], image[32:, :32], image[32:, 32:] = (255, 0, 0), (0, 255, 0), (0, 0, 255), \
        (255, 255, 0)
    path = tmp_path / "quadrants.png"
    write_png(path, image)
    geometry = (Box(1.0, 1.0, 1.0), _in_front(2.0, (180, 0, 0)), _properties(diffuse_map=path))
    ours, _, label = render([geometry], lights=[LightParameter(type="directional", frame="camera",
                                                               direction=[0, 0, 1], intensity=1.0)])
    vtk, _, _ = render([geometry], lights=[LightParameter(type="directional", frame="camera",
                                                          direction=[0, 0, 1], intensity=1.0)], renderer="vtk")
    rows, cols = np.nonzero(label == 1)
    top, left = rows.min() + 10, cols.min() + 10
    bottom, right = rows.max() - 10, cols.max() - 10
    for r, c in ((top, left), (top, right), (bottom, left), (bottom, right)):
        assert np.abs(ours[r, c].astype(int) - vtk[r, c]).max() <= 8, f"pixel ({r}, {c}): {ours[r, c]} vs {vtk[r, c]}"


def _every_shape(tmp_path):
    texture = np.random.default_rng(0).integers(0, 256, (32, 32, 3), np.uint8)
    path = tmp_path / "noise.png"
    write_png(path, texture)
    walker = Mesh(str(MODELS_DIR / "walker" / "walker.obj"), 0.5)
    return [
        (Box(0.5, 0.4, 0.3), _in_front(3.0, (20, 30, 0)) @ RigidTransform([-0.6, -0.4, 0]),
         _properties((0.9, 0.4, 0.2, 1), 1, path)),
        (Sphere(0.3), _in_front(3.5) @ RigidTransform([0.5, -0.4, 0]), _properties((0.2, 0.8, 0.3, 1), 2)),
        (Cylinder(0.2, 0.6), _in_front(3.0, (60, 0, 0)) @ RigidTransform([-0.6, 0.5, 0]),
         _properties((0.3, 0.3, 0.9, 1), 3)),
        (Capsule(0.15, 0.5), _in_front(2.5, (0, 70, 0)) @ RigidTransform([0.6, 0.5, 0]),
         _properties((0.8, 0.8, 0.2, 1), 4)),
        (walker, _in_front(4.0, (90, 0, 0)) @ RigidTransform([0.0, 0.0, 0]), _properties((1, 1, 1, 1), 5)),
    ]


def test_every_shape_of_the_worlds_matches_vtk(tmp_path):
    geometries = _every_shape(tmp_path)
    ours = render(geometries)
    vtk = render(geometries, renderer="vtk")
    for label in range(1, len(geometries) + 1):
        a, b = ours[2] == label, vtk[2] == label
        iou = (a & b).sum() / (a | b).sum()
        # Tessellations differ at the silhouettes of curved shapes (ours: 64 segments round).
        assert iou > 0.95, f"geometry {label}: silhouettes overlap {iou:.3f}"
        both = a & b
        assert np.median(np.abs(ours[1][both] - vtk[1][both])) < 1e-3
        assert np.abs(ours[0][both].mean(axis=0) - vtk[0][both].mean(axis=0)).max() < 6.0
    assert ((ours[2] == EMPTY_LABEL) == (vtk[2] == int(RenderLabel.kEmpty))).mean() > 0.99


def test_a_shape_it_cannot_draw_is_a_one_line_error_naming_it():
    with pytest.raises(SceneError, match=r"geometry 'g0': the renderer cannot draw a Ellipsoid; it draws "
                                         r"Box, Sphere, Cylinder, Capsule, Mesh \(OBJ\)"):
        render([(Ellipsoid(0.1, 0.2, 0.3), _in_front(2.0), _properties())])


def test_the_same_scene_gives_the_same_bits(tmp_path):
    geometries = _every_shape(tmp_path)
    first, again = render(geometries), render(geometries)
    for a, b in zip(first, again):
        assert np.array_equal(a, b)


def test_two_engines_in_one_process_draw_their_own_scenes(tmp_path):
    # OpenGL names are per context: each renderer makes its own context current, else the second would
    # draw with the first's buffers (same names, other scene).
    shapes = _every_shape(tmp_path)
    alone_a, alone_b = render(shapes[:2]), render(shapes[2:])
    builder = DiagramBuilder()
    systems = []
    for part in (shapes[:2], shapes[2:]):
        scene_graph = builder.AddSystem(SceneGraph())
        source = scene_graph.RegisterSource("test")
        for i, (shape, X_WG, properties) in enumerate(part):
            gid = scene_graph.RegisterAnchoredGeometry(source, GeometryInstance(X_WG, shape, f"g{i}"))
            scene_graph.AssignRole(source, gid, properties)
        system = builder.AddSystem(OpenGlCameras(scene_graph.world_frame_id(), {"left": X_WC},
                                                 camera.pinhole_camera(SMALL), camera.room_lights()))
        builder.Connect(scene_graph.get_query_output_port(), system.query_object_input_port())
        systems.append(system)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    ports = [s.camera_ports()["left"] for s in systems]
    # Interleaved: a's colour, b's colour, then a's depth.
    color_a = np.array(ports[0].color_image_output_port().Eval(systems[0].GetMyContextFromRoot(context)).data)
    color_b = np.array(ports[1].color_image_output_port().Eval(systems[1].GetMyContextFromRoot(context)).data)
    depth_a = np.array(ports[0].depth_image_32F_output_port().Eval(systems[0].GetMyContextFromRoot(context)).data)
    assert np.array_equal(color_a[..., :3], alone_a[0]) and np.array_equal(color_b[..., :3], alone_b[0])
    assert np.array_equal(depth_a[..., 0], alone_a[1])
    # And each names its device after the other has drawn (glGetString answers for the current context).
    assert all(system.device for system in systems), [system.device for system in systems]


def _draws_the_same_after_the_last_vtk_window_is_freed():
    import gc

    from ts_drake.scenario import Scenario, world_sdf
    from ts_drake.world.views import CameraViews

    world = world_sdf(Scenario())
    ours = CameraViews(world, camera.CameraConfig(width=160, height=120))
    pose = np.array([-12.0, 0.0, 0.1])
    ours.set_pose(pose)
    before = ours.color()
    vtk = CameraViews(world, camera.CameraConfig(width=160, height=120, renderer="vtk"))
    vtk.set_pose(pose)
    assert vtk.color().std() > 10
    del vtk
    gc.collect()
    ours.set_pose(pose + [0.1, 0.0, 0.0])  # a new pose: the image is drawn again, not taken from the cache
    ours.color()
    ours.set_pose(pose)
    assert before.std() > 10 and np.array_equal(ours.color(), before)


@pytest.mark.slow
def test_it_keeps_drawing_after_a_vtk_render_window_is_freed():
    # VTK terminates the process's EGL display when its last render window is freed, and with it every
    # context on it: the engine sees that its context is gone and builds a new one (it drew nothing, before).
    # In a fresh process: the test session holds a VTK view open (conftest), which keeps the display.
    in_fresh_process(_draws_the_same_after_the_last_vtk_window_is_freed)
