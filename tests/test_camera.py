"""Camera intrinsics and extrinsics: a world point projected to (u, v) renders there."""

import numpy as np
import pytest
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    GeometryInstance,
    PerceptionProperties,
    RenderCameraCore,
    RenderLabel,
    Rgba,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import RgbdSensor

from ts_drake.diagram import build_loop
from ts_drake.scenario import load_scenario
from ts_drake.sensors import camera
from ts_drake.simulation import simulator_for

ENGINE_TYPES = {"vtk": "RenderEngineVtk", "gl": "RenderEngineGl", "moderngl": "moderngl"}


def render_markers(points_W, X_WC, config, radius=0.04):
    """Label and depth images of labelled spheres (label i + 1) seen from X_WC by config.renderer."""
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    source = scene_graph.RegisterSource("markers")
    for i, p in enumerate(points_W):
        gid = scene_graph.RegisterAnchoredGeometry(source, GeometryInstance(RigidTransform(p), Sphere(radius), f"m{i}"))
        props = PerceptionProperties()
        props.AddProperty("phong", "diffuse", Rgba(1, 0, 0, 1))
        props.AddProperty("label", "id", RenderLabel(i + 1))
        scene_graph.AssignRole(source, gid, props)
    if config.renderer == "moderngl":
        from ts_drake.sensors.opengl_cameras import OpenGlCameras

        sensor = builder.AddSystem(OpenGlCameras(scene_graph.world_frame_id(), {"left": X_WC},
                                                 camera.pinhole_camera(config), camera.room_lights()))
        ports = sensor.camera_ports()["left"]
        builder.Connect(scene_graph.get_query_output_port(), ports.query_object_input_port())
        context = sensor.GetMyContextFromRoot(builder.Build().CreateDefaultContext())
        return (np.array(ports.label_image_output_port().Eval(context).data)[..., 0],
                np.array(ports.depth_image_32F_output_port().Eval(context).data)[..., 0])
    scene_graph.AddRenderer(camera.RENDERER, camera.make_render_engine(config.renderer))
    assert ENGINE_TYPES[config.renderer] in scene_graph.GetRendererTypeName(camera.RENDERER)
    core = RenderCameraCore(camera.RENDERER, camera.camera_info(config), ClippingRange(config.near, config.far),
                            RigidTransform())
    sensor = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), X_WC, ColorRenderCamera(core, False),
                                          DepthRenderCamera(core, DepthRange(config.near, config.far))))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    diagram = builder.Build()
    context = sensor.GetMyContextFromRoot(diagram.CreateDefaultContext())
    labels = np.array(sensor.label_image_output_port().Eval(context).data)[..., 0]
    depth = np.array(sensor.depth_image_32F_output_port().Eval(context).data)[..., 0]
    return labels, depth


def test_paper_intrinsics():
    K = camera.intrinsic_matrix(camera.CameraConfig())
    np.testing.assert_allclose(K, [[381.362, 0, 320.5], [0, 381.362, 240.5], [0, 0, 1]], atol=1e-3)


def test_level_camera_axes():
    # Optical z along robot x, optical x along robot -y (right), optical y along robot -z (down).
    R = camera.left_camera_pose(camera.CameraConfig()).rotation().matrix()
    np.testing.assert_allclose(R[:, 2], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(R[:, 0], [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(R[:, 1], [0, 0, -1], atol=1e-12)


MOUNTS = [([0.1, 0.0, 0.3], [0, 0, 0]), ([0.05, 0.1, 0.4], [0, 10, 5])]


def assert_points_render_at_their_projections(side, mount, renderer):
    config = camera.CameraConfig(mount_xyz=mount[0], mount_rpy_deg=mount[1], renderer=renderer)
    robot = camera.robot_pose_transform([1.0, -2.0, 0.3])
    X_RC = camera.left_camera_pose(config) if side == "left" else camera.right_camera_pose(config)
    X_WC = robot @ X_RC
    # Points 1.5-3.5 m ahead of the camera, spread over the image.
    points_C = np.array([[0.6, -0.3, 2.5], [-0.9, 0.5, 3.5], [0.1, 0.2, 1.5], [-0.3, -0.4, 2.0]])
    points_W = X_WC.multiply(points_C.T).T
    labels, depth = render_markers(points_W, X_WC, config)
    u, v, z = camera.project_points(config, X_WC, points_W)
    for i in range(len(points_W)):
        rows, cols = np.nonzero(labels == i + 1)
        assert len(rows) > 20, f"marker {i} not visible"
        # Drake's pixel (col, row) has its centre at (col + 0.5, row + 0.5). The centroid of a
        # sphere's pixels falls within 0.14 px of its centre's projection with either engine.
        assert abs(cols.mean() + 0.5 - u[i]) < 0.2 and abs(rows.mean() + 0.5 - v[i]) < 0.2
        # The nearest surface point of the sphere is one radius closer than its centre.
        assert depth[rows, cols].min() == pytest.approx(z[i] - 0.04, abs=0.01)


@pytest.mark.parametrize("renderer", ["vtk", "moderngl"])
@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("mount", MOUNTS)
def test_world_point_renders_at_its_projection(side, mount, renderer):
    assert_points_render_at_their_projections(side, mount, renderer)


def test_right_camera_disparity():
    config = camera.CameraConfig()
    X_WL = camera.left_camera_pose(config)
    X_WR = camera.right_camera_pose(config)
    point = X_WL.multiply(np.array([0.2, 0.1, 2.0]))
    uL, vL, _ = camera.project_points(config, X_WL, point[None])
    uR, vR, _ = camera.project_points(config, X_WR, point[None])
    f = camera.focal_length_px(config)
    assert uL[0] - uR[0] == pytest.approx(f * config.baseline / 2.0)
    assert vL[0] == pytest.approx(vR[0])


@pytest.mark.parametrize("mode", ["stereo", "rgbd"])
def test_frame_grabber_captures_once_per_frame(mode):
    scenario = load_scenario(None, f"{{camera: {{enabled: 'on', mode: {mode}, rate_hz: 10, width: 160, "
                             f"height: 120}}, trajectory: {{name: SS}}}}")
    loop = build_loop(scenario)
    simulator = simulator_for(loop, scenario)
    simulator.AdvanceTo(1.05)  # events at t are handled when the simulator steps past t
    grabber = loop.camera_consumer
    frame = grabber.frame_output.Eval(grabber.GetMyContextFromRoot(simulator.get_context()))
    assert len(grabber.render_seconds) == 11  # t = 0, 0.1, ..., 1.0
    assert frame.index == 10 and frame.time == pytest.approx(1.0)
    assert frame.left.shape == (120, 160, 3) and frame.left.dtype == np.uint8
    assert not frame.left.flags.writeable
    if mode == "stereo":
        assert frame.right.shape == (120, 160, 3) and frame.depth is None
        assert not np.array_equal(frame.left, frame.right)  # 7 cm apart
    else:
        assert frame.right is None and frame.depth.shape == (120, 160)
        assert np.nanmedian(frame.depth[frame.depth < np.inf]) > 0.5


def test_pixel_noise_is_seeded_and_of_the_configured_size():
    from ts_drake.sensors.frame_grabber import add_pixel_noise

    image = np.full((200, 300, 3), 128, np.uint8)
    a = add_pixel_noise(image, 4.0, np.random.default_rng([1, 2]))
    b = add_pixel_noise(image, 4.0, np.random.default_rng([1, 2]))
    np.testing.assert_array_equal(a, b)
    assert (a.astype(float) - 128).std() == pytest.approx(4.0, rel=0.05)
    assert add_pixel_noise(image, 0.0, None) is image
