"""The rendered world: every view along every template is lit and rich in ORB features."""

import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
from test_bad_input import FLAT_WORLD

from ts_drake.scenario import ScenarioError, load_scenario, rendered_world_sdf, world_sdf
from ts_drake.trajectory.desired import make_trajectory
from ts_drake.trajectory.templates import TEMPLATES
from ts_drake.world import layout
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.views import CameraViews
from ts_drake.world.walkers import LEAD_S, WalkerPath, on_walkers, walker_paths

# The paper's SLAM front end: ORB, 800 features, scale 1.15, 12 levels.
ORB = cv2.ORB_create(nfeatures=800, scaleFactor=1.15, nlevels=12)


def test_floor_plan():
    walls = layout.walls()
    xs = [c for w in walls for c in (w.x0, w.x1)]
    assert max(xs) - min(xs) == pytest.approx(30.0)
    assert all(w.height == 2.5 for w in walls)
    # Inside a room, in the corridor, and inside a wall.
    d = layout.distance_to_walls([[-7.5, 8.0], [5.0, 0.0], [0.0, 8.0]])
    assert d[0] > 5 and d[1] == pytest.approx(1.9) and d[2] < 0


def grey_views(views, name, spacing):
    """(pose, grey left image) every `spacing` m along the template `name`."""
    g = make_trajectory(load_scenario(None, f"{{trajectory: {{name: {name}}}}}").trajectory)
    for pose in g.poses_every(spacing):
        views.set_pose(pose)
        yield pose, cv2.cvtColor(views.color(), cv2.COLOR_RGB2GRAY)


def assert_lit_with_orb_features(views, name):
    counts = []
    for pose, grey in grey_views(views, name, 0.5):
        counts.append(len(ORB.detect(grey)))
        assert 60 < grey.mean() < 190, f"view at {pose} is too dark or too bright"
        assert (grey < 8).mean() < 0.05 and (grey > 247).mean() < 0.05, f"view at {pose} is clipped"
    assert min(counts) >= 300, f"{name}: fewest ORB keypoints {min(counts)} (median {np.median(counts)})"


@pytest.mark.parametrize("name", list(TEMPLATES))
def test_every_view_is_lit_and_has_orb_features(camera_views, name):
    assert_lit_with_orb_features(camera_views, name)


@pytest.mark.slow
def test_a_textureless_box_is_drawn_plain_and_nothing_else_changes(tmp_path, monkeypatch):
    # The straight SS starts at (-12, 0) looking along +x; the box covers the floor, walls and ceiling
    # of its first 5 m. Its view there loses its texture; a view of a room far from the box does not.
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    scenario = load_scenario(None, "{disturbances: {textureless: [[-12.5, -3, -7, 3]]}}")
    plain_sdf = rendered_world_sdf(scenario)
    assert plain_sdf != world_sdf(scenario) and plain_sdf.is_relative_to(tmp_path)
    assert rendered_world_sdf(scenario) == plain_sdf  # cached: generated once
    plain, textured = CameraViews(plain_sdf), CameraViews(world_sdf(scenario))

    def view(views, pose):
        views.set_pose(pose)
        return cv2.cvtColor(views.color(), cv2.COLOR_RGB2GRAY)

    # Texture energy (mean |Laplacian|) of the near floor, the near ceiling and the near left wall.
    regions = (np.s_[330:], np.s_[:50], np.s_[100:250, :70])
    for grey, plain_view in ((view(textured, (-12.0, 0.0, 0.0)), False), (view(plain, (-12.0, 0.0, 0.0)), True)):
        energy = np.abs(cv2.Laplacian(grey, cv2.CV_32F))
        for region in regions:
            assert (energy[region].mean() < 0.1) == plain_view
    # Far from the box the views agree but for a few pixels where coincident faces meet (a wall's foot on
    # the floor, two walls at a corner): the plain pieces are drawn as one more part, which changes the
    # order VTK draws coincident faces in.
    differ = view(plain, (-7.5, 9.0, 0.0)) != view(textured, (-7.5, 9.0, 0.0))
    assert differ.mean() < 1e-3


def test_a_plain_world_outlives_the_checkout_that_first_made_it(tmp_path, monkeypatch):
    # A cached plain variant links to the textures of the checkout that made it. Reused after that
    # checkout is deleted, it would render every surface plain without a word.
    from ts_drake.world.build import plain_world

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    shipped = world_sdf(load_scenario(None, "")).parent
    box = [[-12.5, -3, -7, 3]]
    gone = tmp_path / "gone"
    shutil.copytree(shipped / "textures", gone / "textures")
    first = plain_world(box, gone)
    shutil.rmtree(gone)
    again = plain_world(box, shipped)
    assert again != first and (again.parent / "textures").resolve() == (shipped / "textures").resolve()
    assert not first.parent.exists()  # the deleted checkout's entry is cleared away
    pngs = sorted(p.name for p in (again.parent / "textures").glob("*.png"))
    assert pngs and pngs == sorted(p.name for p in (shipped / "textures").glob("*.png"))
    with pytest.raises(FileNotFoundError, match="the world's textures are missing"):
        plain_world(box, gone)


def test_textureless_boxes_need_the_corridors_world(tmp_path):
    sdf = tmp_path / "flat.sdf"
    sdf.write_text(FLAT_WORLD)
    with pytest.raises(ScenarioError, match="disturbances.textureless draws plain regions into the generated "
                                            "corridors world only"):
        load_scenario(None, f"{{world: {sdf}, trajectory: {{name: SS}}, "
                            "disturbances: {textureless: [[0, 0, 1, 1]]}}")


@pytest.mark.slow
@pytest.mark.parametrize("renderer", ["vtk", "moderngl"])
def test_walkers_cross_the_path_ahead_of_the_robot_and_are_seen(renderer):
    scenario = load_scenario(None, f"{{trajectory: {{name: LRU}}, disturbances: {{walkers: 3}}, "
                                   f"camera: {{renderer: {renderer}}}}}")
    g = make_trajectory(scenario.trajectory)
    plan = floor_plan(world_sdf(scenario))
    paths = walker_paths(g, plan, 3, scenario.random_seed)
    again = walker_paths(g, plan, 3, scenario.random_seed)  # seeded
    assert all(np.array_equal(a.pose(t), b.pose(t)) for a, b in zip(paths, again) for t in (0.0, 7.3, 41.0))
    for path in paths:
        # At its crossing time the walker is on the path, heading across it; it crosses once at 1 m/s,
        # standing before and after, and keeps clear of the walls.
        on_path = path.pose(path.crossing_time)
        np.testing.assert_allclose(on_path[:2], path.centre, atol=1e-9)
        assert abs(np.cos(on_path[2] - np.arctan2(path.direction[1], path.direction[0])) - 1) < 1e-9
        times = np.arange(0.0, 70.0, 0.01)
        xy = np.array([path.pose(t)[:2] for t in times])
        speeds = np.linalg.norm(np.diff(xy, axis=0), axis=1) / 0.01
        crossing = np.abs(times[1:] - path.crossing_time) < path.reach - 0.02
        np.testing.assert_allclose(speeds[crossing], 1.0, rtol=1e-6)
        assert np.all(speeds[np.abs(times[1:] - path.crossing_time) > path.reach + 0.02] < 1e-9)
        assert plan.distance(xy).min() >= 0.35
    # Seen by the camera: from the desired pose at the first crossing, the walker is ahead.
    path = paths[0]
    views = CameraViews(world_sdf(scenario), scenario.camera, walkers=paths)
    empty = CameraViews(world_sdf(scenario), scenario.camera)
    t = path.crossing_time + 0.25  # the walker is 25 cm past the path's centre line
    pose = g.pose(path.crossing_time)
    assert np.linalg.norm(path.centre - pose[:2]) == pytest.approx(LEAD_S * scenario.trajectory.speed, rel=0.3)
    views.set_time(t)
    views.set_pose(pose)
    empty.set_pose(pose)
    depth, depth_empty = views.depth(), empty.depth()
    nearer = depth < depth_empty - 0.2
    assert nearer.mean() > 0.01  # part of the view is the walker, in front of what was there
    distance = np.linalg.norm(path.pose(t)[:2] - pose[:2])
    assert np.median(depth[nearer]) == pytest.approx(distance, abs=0.8)


def test_on_walkers_finds_the_points_on_a_walker_where_it_stood_then():
    # A walker crossing x = 3 along +y from y = -1 (t <= 9) to y = 1 (t >= 11); the camera at the origin, 1 m up.
    walker = WalkerPath(np.array([3.0, 0.0]), np.array([0.0, 1.0]), 1.0, 10.0)
    origins = np.tile([0.0, 0.0, 1.0], (6, 1))
    points = np.array([[3.0, 0.0, 1.0],  # its centre at t = 10
                       [6.0, 0.0, 1.0],  # the wall behind it, along the same ray
                       [3.0, 0.0, 1.0],  # its centre, at t = 0, when it stood at y = -1
                       [3.0, -1.0, 1.7],  # there, near the top of its head (1.8 m)
                       [3.1, -1.0, 1.9],  # there, above its head
                       [2.7, -0.9, 1.0]])  # on the ray to its centre, 5 cm short of its front face (x = 2.75)
    times = np.array([10.0, 10.0, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(on_walkers(origins, points, times, [walker], np.full(6, 0.1)),
                                  [0, -1, -1, 0, -1, 0])
    assert on_walkers(origins[-1:], points[-1:], times[-1:], [walker], np.full(1, 0.01))[0] == -1
    # With a second walker standing at x = 5 on the ray to the wall, that point is on it (index 1).
    other = WalkerPath(np.array([5.0, 0.0]), np.array([0.0, 1.0]), 1.0, 100.0)
    other_at = other.positions([10.0])[0]
    wall = np.array([[6.0, other_at[1] * 6.0 / 5.0, 1.0], [5.0, other_at[1], 1.0]])
    np.testing.assert_array_equal(on_walkers(origins[:2], wall, times[:2], [walker, other], np.full(2, 0.1)), [-1, 1])


@pytest.mark.slow
def test_make_world_writes_the_committed_world_byte_for_byte(tmp_path):
    """`ts-drake make-world` at its default seed draws models/world/corridors/ as committed, every file."""
    from cli_helpers import ROOT, cli

    done = cli("make-world", "--out", str(tmp_path / "corridors"))
    assert done.returncode == 0, done.stderr[-2000:]
    committed = ROOT / "models" / "world" / "corridors"
    names = sorted(p.relative_to(committed) for p in committed.rglob("*") if p.is_file())
    assert names == sorted(p.relative_to(tmp_path / "corridors") for p in (tmp_path / "corridors").rglob("*")
                           if p.is_file())
    assert len(names) > 40
    for name in names:
        assert (committed / name).read_bytes() == (tmp_path / "corridors" / name).read_bytes(), name


def _face_orientations(obj_path):
    """(material, (dP/du x dP/dv) . n) of every face of an OBJ: positive where its texture reads the right way
    round seen from the front (n: the face's normal, by its counter-clockwise winding), negative where mirrored."""
    vertices, uvs, out, material = [], [], [], None
    for line in Path(obj_path).read_text().splitlines():
        kind, *values = line.split()
        if kind == "v":
            vertices.append([float(v) for v in values])
        elif kind == "vt":
            uvs.append([float(v) for v in values[:2]])
        elif kind == "usemtl":
            material = values[0]
        elif kind == "f":
            corners = [tuple(int(i) - 1 for i in v.split("/")[:2]) for v in values]
            P = np.array([vertices[v] for v, _ in corners[:3]])
            T = np.array([uvs[t] for _, t in corners[:3]])
            dP_duv = np.linalg.solve((T[1:] - T[0]), (P[1:] - P[0]))  # rows: dP/du, dP/dv
            n = np.cross(P[1] - P[0], P[2] - P[0])
            out.append((material, float(np.dot(np.cross(*dP_duv), n / np.linalg.norm(n)))))
    return out


@pytest.mark.parametrize("obj", ["world/corridors/building.obj", "world/corridors/ceiling.obj", "walker/walker.obj"])
def test_every_textured_face_reads_the_right_way_round_from_the_front(obj):
    """Walls (both sides and end caps), floor and ceiling: a texture's text and posters read as drawn, never
    mirrored (a wall panel once showed the mirror image of its texture one time in two)."""
    from cli_helpers import ROOT

    faces = [(m, o) for m, o in _face_orientations(ROOT / "models" / obj) if m != "plain"]
    assert len(faces) >= 5
    mirrored = [m for m, o in faces if o <= 0]
    assert not mirrored, f"{len(mirrored)} of {len(faces)} faces mirrored, e.g. {mirrored[:5]}"


class _Draws:
    """A stand-in for the world's generator that returns given values: to build one branch of _wall_face."""

    def __init__(self, random):
        self._random = random

    def random(self):
        return self._random

    def integers(self, *_):
        return 0


STRIPES = {"red": (0, 0, 255), "green": (0, 255, 0), "blue": (255, 0, 0), "yellow": (0, 255, 255)}  # BGR


@pytest.mark.parametrize("engine", ["moderngl", "vtk"])
@pytest.mark.parametrize("draw, length", [(0.2, 2.5), (0.8, 2.5), (0.2, 1.25), (0.8, 1.25)])
def test_a_wall_face_shows_its_texture_the_right_way_round_in_the_image(tmp_path, engine, draw, length):
    """A wall as the world's generator builds it (both of its random branches, a whole panel and half of one),
    textured with red, green, blue and yellow stripes left to right over black: in the image the stripes it
    shows run in that order left to right, above the black. This ties the face orientation above to what each
    engine draws."""
    from ts_drake.sensors.camera import CameraConfig
    from ts_drake.world.build import _SDF, ObjWriter, _wall_face

    texture = np.zeros((64, 64, 3), np.uint8)
    for k, colour in enumerate(STRIPES.values()):
        texture[:32, 16 * k:16 * (k + 1)] = colour
    cv2.imwrite(str(tmp_path / "marker.png"), texture)
    wall, far = ObjWriter(), ObjWriter()
    _wall_face(wall, _Draws(draw), (3.0, 0.5 * length), (3.0, -0.5 * length), 2.5)  # its front faces the robot
    far.quad("wall0", [(30, 0, 30), (30.1, 0, 30), (30.1, 0, 30.1), (30, 0, 30.1)], [(0, 0), (1, 0), (1, 1), (0, 1)])
    (tmp_path / "building.mtl").write_text("newmtl wall0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nmap_Kd marker.png\n")
    for name, obj in (("building", wall), ("ceiling", far)):
        (tmp_path / f"{name}.obj").write_text("\n".join(["mtllib building.mtl", *obj.lines]) + "\n")
    (tmp_path / "world.sdf").write_text(_SDF)
    views = CameraViews(tmp_path / "world.sdf", CameraConfig(renderer=engine))
    views.set_pose((0.0, 0.0, 0.0))
    image = views.color("left")[..., ::-1].astype(int)  # BGR, as the texture
    seen = {}
    for name, colour in STRIPES.items():
        rows, cols = np.nonzero(np.abs(image - colour).max(axis=2) < 60)
        if len(rows) > 300:
            seen[name] = (cols.mean(), rows.mean())
    rows, _ = np.nonzero(image.max(axis=2) < 30)
    expected = list(STRIPES)[:2] if length < 2.5 and draw < 0.5 else list(STRIPES)[2:] if length < 2.5 else \
        list(STRIPES)
    assert list(seen) == expected, (engine, draw, length, list(seen))
    columns = [seen[name][0] for name in expected]
    assert columns == sorted(columns), f"the stripes run {sorted(expected, key=lambda n: seen[n][0])}: mirrored"
    assert all(row < rows.mean() - 20 for _, row in seen.values()), "the stripes are under the black: upside down"
