"""Writes a textured world (SDF + one multi-material OBJ/MTL + PNG textures).

OBJ+MTL is the one textured format that both RenderEngineVtk (the cameras) and
Meshcat (the replay) draw with their textures. Faces are wound counter-clockwise
seen from the room: VTK lights and draws only front faces.

A variant with plain regions (`plain_boxes`, the textureless disturbance) draws
the same panels with the same random choices, cut at the boxes' edges, and gives
the pieces inside a box a plain grey material.
"""

import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import cv2
import numpy as np

from ts_drake import noise
from ts_drake.world import layout, textures

PANEL_SIZE = 2.5  # metres of wall or floor covered by one texture
TEXTURE_PIXELS = 512  # ~205 texels per metre
WALL_TEXTURES = 40
FLOOR_TEXTURES = 6
CEILING_TEXTURES = 2


PLAIN = "plain"  # the untextured material of plain regions
PLAIN_MTL = f"newmtl {PLAIN}\nKa 1 1 1\nKd 0.6 0.6 0.6\nKs 0 0 0\n"


class ObjWriter:
    """Accumulates the faces of a multi-material OBJ (also used for the walker model)."""

    def __init__(self, plain_boxes=()):
        self.plain_boxes = np.asarray(plain_boxes, float).reshape(-1, 4)
        self.lines = []
        self.vertex_count = 0
        self.uv_count = 0
        self.normal_count = 0

    def plain(self, xy):
        """Whether a floor-plan point lies in a plain box."""
        b = self.plain_boxes
        return bool(np.any((b[:, 0] <= xy[0]) & (xy[0] <= b[:, 2]) & (b[:, 1] <= xy[1]) & (xy[1] <= b[:, 3])))

    def cuts(self, start, end):
        """Fractions in (0, 1) where the segment start->end (floor plan) crosses a plain box's edge."""
        start, end = np.asarray(start, float)[:2], np.asarray(end, float)[:2]
        d = end - start
        out = []
        for x0, y0, x1, y1 in self.plain_boxes:
            for axis, (lo, hi) in enumerate(((x0, x1), (y0, y1))):
                if abs(d[axis]) > 1e-12:
                    out += [(edge - start[axis]) / d[axis] for edge in (lo, hi)]
        return sorted(f for f in set(out) if 1e-9 < f < 1 - 1e-9)

    def cut_quad(self, material, corners, uvs):
        """`quad`, cut where the quad's bottom edge (corners 0 -> 1) and its side (1 -> 2, for floors) cross
        plain boxes; the pieces inside a box are plain."""
        if not len(self.plain_boxes):
            return self.quad(material, corners, uvs)
        p, t = np.asarray(corners, float), np.asarray(uvs, float)
        a_cuts = [0.0, *self.cuts(p[0], p[1]), 1.0]
        b_cuts = [0.0, *self.cuts(p[1], p[2]), 1.0]

        def at(a, b, values):  # bilinear in the quad: a along 0 -> 1, b along 0 -> 3
            return (1 - b) * ((1 - a) * values[0] + a * values[1]) + b * ((1 - a) * values[3] + a * values[2])

        for a0, a1 in zip(a_cuts[:-1], a_cuts[1:]):
            for b0, b1 in zip(b_cuts[:-1], b_cuts[1:]):
                box = [(a0, b0), (a1, b0), (a1, b1), (a0, b1)]
                centre = at(0.5 * (a0 + a1), 0.5 * (b0 + b1), p)
                self.quad(PLAIN if self.plain(centre[:2]) else material, [tuple(at(a, b, p)) for a, b in box],
                          [tuple(at(a, b, t)) for a, b in box])

    def quad(self, material, corners, uvs):
        """One textured quad; corners counter-clockwise seen from its front."""
        self.lines.append(f"usemtl {material}")
        for x, y, z in corners:
            self.lines.append(f"v {x:.4f} {y:.4f} {z:.4f}")
        for u, v in uvs:
            self.lines.append(f"vt {u:.4f} {v:.4f}")
        p = np.asarray(corners, float)
        normal = np.cross(p[1] - p[0], p[2] - p[0])
        normal /= np.linalg.norm(normal)
        self.lines.append("vn {:.4f} {:.4f} {:.4f}".format(*normal))
        self.normal_count += 1
        i, j, n = self.vertex_count, self.uv_count, self.normal_count
        self.lines.append("f " + " ".join(f"{i + k + 1}/{j + k + 1}/{n}" for k in range(4)))
        self.vertex_count += 4
        self.uv_count += 4


def _wall_face(obj, rng, start, end, height, z0=0.0):
    """Panels on the face running start->end; its front is on the right of that direction."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    length = np.linalg.norm(end - start)
    direction = (end - start) / length
    s = 0.0
    while s < length - 1e-6:
        w = min(PANEL_SIZE, length - s)
        p0, p1 = start + s * direction, start + (s + w) * direction
        u_span = w / PANEL_SIZE
        # A panel shorter than the texture shows its left or its right part (u grows along the face, so that
        # the texture reads the right way round from the front; its mirror image would read backwards).
        u0 = 0.0 if rng.random() < 0.5 else 1.0 - u_span
        u1 = u0 + u_span
        v1 = height / PANEL_SIZE
        obj.cut_quad(f"wall{rng.integers(WALL_TEXTURES)}",
                 [(*p0, z0), (*p1, z0), (*p1, z0 + height), (*p0, z0 + height)],
                 [(u0, 0.0), (u1, 0.0), (u1, v1), (u0, v1)])
        s += w


def _wall_box(obj, rng, wall):
    a, b = np.array([wall.x0, wall.y0]), np.array([wall.x1, wall.y1])
    d = (b - a) / np.linalg.norm(b - a)
    n = np.array([-d[1], d[0]])  # left of a->b
    h = wall.thickness / 2
    a, b = a - h * d, b + h * d  # close the corners
    # Left face (front towards +n) runs b->a; right face (front towards -n) runs a->b.
    _wall_face(obj, rng, b + h * n, a + h * n, wall.height)
    _wall_face(obj, rng, a - h * n, b - h * n, wall.height)
    _wall_face(obj, rng, a + h * n, a - h * n, wall.height)  # end caps
    _wall_face(obj, rng, b - h * n, b + h * n, wall.height)


def _tiled_plane(obj, rng, prefix, count, z, facing_up):
    s = layout.HALF_SIZE
    edges = np.arange(-s, s + 1e-6, PANEL_SIZE)
    uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
    for x0, x1 in zip(edges[:-1], edges[1:]):
        for y0, y1 in zip(edges[:-1], edges[1:]):
            corners = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
            if not facing_up:
                corners = corners[::-1]
            turn = int(rng.integers(4))  # rotate the texture to break repetition
            obj.cut_quad(f"{prefix}{rng.integers(count)}", corners, uv[turn:] + uv[:turn])


def write_world(folder, seed=0, plain_boxes=(), textures_from=None):
    """Generates the `corridors` world into `folder`; returns the SDF path.

    `plain_boxes` ([[x0, y0, x1, y1], ...] m) are drawn plain: their walls, floor and ceiling. With
    `textures_from` (a folder of this seed's textures), `folder`/textures links to it instead of
    drawing them again."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if textures_from is None:
        (folder / "textures").mkdir(exist_ok=True)
    elif not (folder / "textures").exists():
        (folder / "textures").symlink_to(Path(textures_from).resolve(), target_is_directory=True)
    rng = noise.generator(noise.WORLD_LAYOUT, seed)
    materials = [PLAIN_MTL] if len(plain_boxes) else []
    for prefix, count, make in (("wall", WALL_TEXTURES, textures.wall_texture),
                                ("floor", FLOOR_TEXTURES, textures.floor_texture),
                                ("ceiling", CEILING_TEXTURES, textures.ceiling_texture)):
        for i in range(count):
            name = f"{prefix}{i}"
            if textures_from is None:
                image = make(seed * 1000 + i, TEXTURE_PIXELS)
                cv2.imwrite(str(folder / "textures" / f"{name}.png"), image[..., ::-1],
                            [cv2.IMWRITE_PNG_COMPRESSION, 9])
            materials.append(f"newmtl {name}\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nmap_Kd textures/{name}.png\n")

    building, ceiling = ObjWriter(plain_boxes), ObjWriter(plain_boxes)
    for wall in layout.walls():
        _wall_box(building, rng, wall)
    _tiled_plane(building, rng, "floor", FLOOR_TEXTURES, 0.0, facing_up=True)
    _tiled_plane(ceiling, rng, "ceiling", CEILING_TEXTURES, layout.WALL_HEIGHT, facing_up=False)

    (folder / "building.mtl").write_text("\n".join(materials))
    for name, obj in (("building", building), ("ceiling", ceiling)):
        (folder / f"{name}.obj").write_text("\n".join(["mtllib building.mtl", *obj.lines]) + "\n")
    sdf = folder / "world.sdf"
    sdf.write_text(_SDF)
    return sdf


def plain_world(boxes, world_folder, seed=0):
    """The SDF of a variant of the corridors world in `world_folder` (generated with `seed`) whose `boxes`
    are plain, generated once into the user's cache (textures linked, not copied) and reused.

    The cache entry is keyed by the textures' folder too: an entry links to one checkout's textures, and
    if that checkout were deleted, a renderer reading the entry would draw every surface plain without a
    word. For the same reason a missing textures folder is an error."""
    textures = (Path(world_folder) / "textures").resolve()
    if not textures.is_dir():
        raise FileNotFoundError(f"the world's textures are missing: {textures}")
    key = hashlib.sha1(json.dumps([seed, [list(map(float, b)) for b in boxes], str(textures)]).encode()
                       ).hexdigest()[:12]
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "ts_drake" / "worlds"
    folder = cache / f"corridors-plain-{key}"
    if (folder / "world.sdf").exists():
        return folder / "world.sdf"
    try:
        for entry in cache.glob("corridors-plain-*"):  # those of deleted checkouts: unusable, so removed
            if (entry / "textures").is_symlink() and not (entry / "textures").exists():
                shutil.rmtree(entry, ignore_errors=True)
        cache.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=cache, prefix=".part-"))
    except OSError as e:
        raise WorldCacheError(f"cannot write the world cache {cache} ({e.strerror or e}): set XDG_CACHE_HOME to a "
                              "writable folder") from None
    try:
        write_world(tmp, seed, boxes, textures_from=textures)
    except OSError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise WorldCacheError(f"cannot write the world cache {cache} ({e.strerror or e})") from None
    try:
        tmp.rename(folder)  # atomic: parallel runs that lose the race keep the winner's copy
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
    return folder / "world.sdf"


class WorldCacheError(OSError):
    """The user's cache cannot hold a generated world; the message is one line."""


_SDF = """<?xml version="1.0"?>
<!-- Generated by `ts-drake make-world`; see ts_drake/world/layout.py for the plan. -->
<sdf version="1.9">
  <model name="corridors">
    <static>true</static>
    <link name="building">
      <visual name="surfaces">
        <geometry>
          <mesh><uri>building.obj</uri></mesh>
        </geometry>
      </visual>
      <!-- Seen by the cameras only: ts_drake removes its illustration role so
           that the replay can look into the building from above. -->
      <visual name="ceiling">
        <geometry>
          <mesh><uri>ceiling.obj</uri></mesh>
        </geometry>
      </visual>
    </link>
  </model>
</sdf>
"""
