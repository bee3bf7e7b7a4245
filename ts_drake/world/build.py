"""Writes a textured world (SDF + one multi-material OBJ/MTL + PNG textures).

OBJ+MTL is the one textured format that both RenderEngineVtk (the cameras) and
Meshcat (the replay) draw with their textures. Faces are wound counter-clockwise
seen from the room: VTK lights and draws only front faces.
"""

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


class _ObjWriter:
    def __init__(self):
        self.lines = []
        self.vertex_count = 0
        self.uv_count = 0
        self.normal_count = 0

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
        u0, u1 = (0.0, u_span) if rng.random() < 0.5 else (1.0, 1.0 - u_span)
        v1 = height / PANEL_SIZE
        obj.quad(f"wall{rng.integers(WALL_TEXTURES)}",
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
            obj.quad(f"{prefix}{rng.integers(count)}", corners, uv[turn:] + uv[:turn])


def write_world(folder, seed=0):
    """Generates the `corridors` world into `folder`; returns the SDF path."""
    folder = Path(folder)
    (folder / "textures").mkdir(parents=True, exist_ok=True)
    rng = noise.generator(noise.WORLD_LAYOUT, seed)
    materials = []
    for prefix, count, make in (("wall", WALL_TEXTURES, textures.wall_texture),
                                ("floor", FLOOR_TEXTURES, textures.floor_texture),
                                ("ceiling", CEILING_TEXTURES, textures.ceiling_texture)):
        for i in range(count):
            name = f"{prefix}{i}"
            image = make(seed * 1000 + i, TEXTURE_PIXELS)
            cv2.imwrite(str(folder / "textures" / f"{name}.png"), image[..., ::-1],
                        [cv2.IMWRITE_PNG_COMPRESSION, 9])
            materials.append(f"newmtl {name}\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nmap_Kd textures/{name}.png\n")

    building, ceiling = _ObjWriter(), _ObjWriter()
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


_SDF = """<?xml version="1.0"?>
<!-- Generated by scripts/make_world.py; see ts_drake/world/layout.py for the plan. -->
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
