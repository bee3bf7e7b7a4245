"""The floor plan of any world SDF: where its walls stand at the robot's height, and how far it extends.

The failure monitor's wall check and the scenario's checks of the desired path
read the world that is loaded, not a built-in plan. The SDF is parsed by Drake;
every vertical face of its boxes and OBJ meshes that reaches into the robot's
height band is a wall surface, kept as its 2D footprint (a segment). Other
shapes (cylinders, spheres, ...) add nothing. The world's extent is the xy
bounding box of all its box and mesh vertices.
"""

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROBOT_BAND_M = (0.02, 0.4)  # heights at which a surface can touch the robot's body [m]


class WorldError(ValueError):
    """A world file that cannot be read; the message is one line."""


@dataclass(frozen=True)
class FloorPlan:
    segments: np.ndarray  # (N, 2, 2) footprints of the wall surfaces [m]
    lower: np.ndarray | None  # xy lower corner of the world's extent; None: the world has no box or mesh
    upper: np.ndarray | None

    def distance(self, points_xy):
        """Distance from each point (N x 2) to the nearest wall surface [m] (inf without walls)."""
        p = np.atleast_2d(np.asarray(points_xy, float))
        if len(self.segments) == 0:
            return np.full(len(p), np.inf)
        a, b = self.segments[:, 0], self.segments[:, 1]
        ab = b - a
        t = np.clip(np.einsum("nsk,sk->ns", p[:, None, :] - a, ab) / np.maximum(np.einsum("sk,sk->s", ab, ab),
                                                                               1e-18), 0.0, 1.0)
        closest = a + t[..., None] * ab
        return np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1)

    def closer_than(self, min_distance):
        """A test `too_close(xy)`: whether the point xy is within `min_distance` of a wall.

        It remembers the last distance it computed: while the point stays within
        (that distance - min_distance) of where it was computed, no wall can be
        that close, so the answer is False without measuring again (the failure
        monitor asks at every simulator step, and the robot moves millimetres
        between them).
        """
        last_xy, last_distance = None, 0.0

        def too_close(xy):
            nonlocal last_xy, last_distance
            xy = np.asarray(xy, float)
            if last_xy is not None and np.hypot(*(xy - last_xy)) < last_distance - min_distance:
                return False
            last_xy, last_distance = xy.copy(), float(self.distance(xy[None])[0])
            return last_distance < min_distance

        return too_close

    def inside(self, points_xy):
        """Whether each point lies within the world's extent (True everywhere when it has none)."""
        p = np.atleast_2d(np.asarray(points_xy, float))
        if self.lower is None:
            return np.ones(len(p), bool)
        return np.all((p >= self.lower) & (p <= self.upper), axis=1)


def _box_faces(shape):
    hx, hy, hz = shape.width() / 2, shape.depth() / 2, shape.height() / 2
    c = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    return c, faces


def _obj_faces(path, scale):
    """(vertices, faces) of an OBJ file, faces as 0-based vertex indices; WorldError naming the line of a vertex
    that is not three numbers or a face index that is not one of its vertices."""
    vertices, faces = [], []
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError as e:
        raise WorldError(f"cannot read mesh {path} ({e.strerror})") from None
    for number, line in enumerate(lines, 1):
        parts = line.split()
        if not parts or parts[0] not in ("v", "f"):
            continue
        try:
            if parts[0] == "v" and len(parts) >= 4:
                vertices.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f" and len(parts) >= 4:
                faces.append((number, [int(v.split("/")[0]) for v in parts[1:]]))
        except ValueError:
            raise WorldError(f"mesh {path}, line {number}: {line.strip()[:60]!r} is not a vertex of three numbers "
                             "or a face of vertex indices") from None
    v = np.array(vertices, float).reshape(-1, 3) * np.asarray(scale, float)
    if not np.isfinite(v).all():
        raise WorldError(f"mesh {path}: a vertex is not finite")
    # OBJ indices start at 1; negative ones count from the end.
    out = []
    for number, face in faces:
        if not all(1 <= i <= len(v) or -len(v) <= i <= -1 for i in face):
            raise WorldError(f"mesh {path}, line {number}: a face index is not one of its {len(v)} vertices")
        out.append([i - 1 if i > 0 else len(v) + i for i in face])
    return v, out


def _file_uri(uri, including):
    """The file an SDF <uri> names (a path, absolute or relative to the including file, or file://), or None for
    other schemes (package://, model://: Drake resolves those)."""
    if uri.startswith("file://"):
        return Path(uri[len("file://"):])
    if "://" in uri:
        return None
    return including.parent / uri


def check_sdf_tree(path, stack=()):
    """WorldError if an SDF or a file it names cannot be read, or if its <include>s loop back to a file that
    includes them (Drake's parser would recurse until the process crashes). Checked before Drake parses it."""
    import xml.etree.ElementTree as ET

    path = Path(path)
    try:
        key = path.resolve(strict=True)
        root = ET.parse(path).getroot()
    except (OSError, RuntimeError) as e:  # RuntimeError: a symlink loop, on some Pythons
        raise WorldError(f"cannot read {path} ({getattr(e, 'strerror', None) or e})") from None
    except ET.ParseError as e:
        raise WorldError(f"world {path} cannot be parsed: it is not XML ({e})") from None
    if key in stack:
        raise WorldError(f"world {stack[0]} includes itself: {' -> '.join(str(p) for p in (*stack, key))}")
    includes = {id(uri) for include in root.iter("include") for uri in include.iter("uri")}
    for element in root.iter("uri"):
        target = _file_uri((element.text or "").strip(), path)
        if target is None:
            continue
        included = id(element) in includes
        if target.is_dir() and included:
            target = target / "model.sdf"
        if included:
            check_sdf_tree(target, (*stack, key))
        else:
            try:
                target.resolve(strict=True)
            except (OSError, RuntimeError) as e:
                raise WorldError(f"world {path} names {target}, which cannot be read "
                                 f"({getattr(e, 'strerror', None) or e})") from None


def _wall_segments(vertices_W, faces):
    out = []
    low, high = ROBOT_BAND_M
    for face in faces:
        p = vertices_W[face]
        normal = np.cross(p[1] - p[0], p[2] - p[0])
        norm = np.linalg.norm(normal)
        if norm < 1e-12 or abs(normal[2]) > 0.1 * norm:
            continue  # degenerate, or not vertical
        if p[:, 2].max() < low or p[:, 2].min() > high:
            continue  # above or below the robot
        along = np.array([-normal[1], normal[0]]) / np.hypot(normal[0], normal[1])
        s = p[:, :2] @ along
        out.append([p[np.argmin(s), :2], p[np.argmax(s), :2]])
    return out


@functools.lru_cache(maxsize=8)
def _plan(path):
    from pydrake.geometry import Box, Mesh
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    check_sdf_tree(path)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    try:
        Parser(plant).AddModels(path)
        plant.Finalize()
    except RuntimeError as e:
        raise WorldError(f"world {path} cannot be parsed: {str(e).strip().splitlines()[0][:200]}") from None
    diagram = builder.Build()
    context = scene_graph.GetMyContextFromRoot(diagram.CreateDefaultContext())
    query = scene_graph.get_query_output_port().Eval(context)
    inspector = query.inspector()
    segments, points = [], []
    for geometry_id in inspector.GetAllGeometryIds():
        shape = inspector.GetShape(geometry_id)
        if isinstance(shape, Box):
            vertices, faces = _box_faces(shape)
        elif isinstance(shape, Mesh) and shape.extension() == ".obj":
            vertices, faces = _obj_faces(shape.source().path(), shape.scale3())
        else:
            continue
        if len(vertices) == 0:
            continue
        vertices_W = query.GetPoseInWorld(geometry_id).multiply(vertices.T).T
        segments += _wall_segments(vertices_W, faces)
        points.append(vertices_W[:, :2])
    points = np.vstack(points) if points else None
    return FloorPlan(np.array(segments, float).reshape(-1, 2, 2), None if points is None else points.min(axis=0),
                     None if points is None else points.max(axis=0))


def floor_plan(world_sdf):
    """The FloorPlan of a world SDF (parsed once per process); WorldError if it cannot be read."""
    return _plan(str(Path(world_sdf).resolve()))
