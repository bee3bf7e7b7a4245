"""Triangle meshes for the rasteriser: an OBJ with its MTL materials and PNG textures, and the primitive shapes
(box, sphere, cylinder, capsule) tessellated in their geometry frame as Drake's shapes are defined.

Faces are wound counter-clockwise seen from outside (their front); texture coordinates follow OBJ (v up from
the image's bottom row); normals are per vertex, so curved shapes shade smoothly.
"""

from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

SPHERE_STEPS = 64  # tessellation of a sphere, cylinder or capsule: segments around (and half of them up)


class MeshError(ValueError):
    """A mesh or material file the renderer cannot draw."""


@dataclass
class Material:
    diffuse: tuple  # (r, g, b, a) in [0, 1]; multiplies the texture
    texture: np.ndarray | None = None  # H x W x 3 RGB uint8, rows from the top


@dataclass
class TriangleMesh:
    vertices: np.ndarray  # N x 3 [m], geometry frame
    normals: np.ndarray  # N x 3 unit
    uvs: np.ndarray  # N x 2, OBJ convention
    faces: np.ndarray  # T x 3 vertex indices, counter-clockwise seen from the front
    face_materials: np.ndarray  # T indices into `materials`
    materials: list = field(default_factory=list)


def _read_mtl(path):
    """{name: Material} of an MTL file (Kd and map_Kd; a missing texture is an error, as in Drake)."""
    materials, name = {}, None
    for line in path.read_text().splitlines():
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if words[0] == "newmtl":
            name = " ".join(words[1:])
            materials[name] = Material((1.0, 1.0, 1.0, 1.0))
        elif name is not None and words[0] == "Kd":
            materials[name].diffuse = (*map(float, words[1:4]), materials[name].diffuse[3])
        elif name is not None and words[0] == "d":
            materials[name].diffuse = (*materials[name].diffuse[:3], float(words[1]))
        elif name is not None and words[0] == "map_Kd":
            materials[name].texture = read_texture(path.parent / words[-1])
    return materials


def read_texture(path):
    """An RGB uint8 image (grey and 16-bit images converted, alpha dropped)."""
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise MeshError(f"texture '{path}' cannot be read (a PNG or JPEG file is expected)")
    if image.dtype != np.uint8:
        image = (image // 257).astype(np.uint8) if image.dtype == np.uint16 else cv2.convertScaleAbs(image)
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2RGB)
    elif image.shape[2] == 4:
        image = cv2.cvtColor(image, cv2.COLOR_BGRA2RGB)
    else:
        image = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    return np.ascontiguousarray(image)


def read_obj(path, diffuse=(1.0, 1.0, 1.0, 1.0), diffuse_map=None):
    """The triangles of an OBJ file, its polygons fanned; materials from its MTL files. A face without a
    material takes `diffuse` and `diffuse_map` (a texture path), as Drake gives a mesh the geometry's
    perception properties."""
    path = Path(path)
    positions, uvs, normals = [], [], []
    materials = {"": Material(tuple(diffuse), None if diffuse_map is None else read_texture(diffuse_map))}
    current = ""
    corners, face_material = [], []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        words = line.split()
        if not words:
            continue
        key = words[0]
        if key == "v":
            positions.append([float(x) for x in words[1:4]])
        elif key == "vt":
            uvs.append([float(x) for x in words[1:3]])
        elif key == "vn":
            normals.append([float(x) for x in words[1:4]])
        elif key == "mtllib":
            materials.update(_read_mtl(path.parent / " ".join(words[1:])))
        elif key == "usemtl":
            current = " ".join(words[1:])
            if current not in materials:
                raise MeshError(f"{path}:{number}: material '{current}' is in no mtllib of the file")
        elif key == "f":
            refs = [[int(i) if i else 0 for i in (w.split("/") + ["", ""])[:3]] for w in words[1:]]
            for k in range(1, len(refs) - 1):  # a fan of triangles
                corners.append([refs[0], refs[k], refs[k + 1]])
                face_material.append(current)
    if not corners:
        raise MeshError(f"{path}: no faces")
    return _indexed(path, np.array(positions), np.array(uvs).reshape(-1, 2), np.array(normals).reshape(-1, 3),
                    corners, face_material, materials)


def _indexed(path, positions, uvs, normals, corners, face_material, materials):
    """One vertex per distinct (position, uv, normal) reference; faces without normals get their face's."""
    keys, index, faces = {}, [], []
    for triangle in corners:
        face = []
        for p, t, n in triangle:
            key = (_resolve(p, len(positions), path), _resolve(t, len(uvs), path, True),
                   _resolve(n, len(normals), path, True))
            if key not in keys:
                keys[key] = len(index)
                index.append(key)
            face.append(keys[key])
        faces.append(face)
    faces = np.array(faces, np.int64)
    p_index = np.array([k[0] for k in index])
    vertices = positions[p_index]
    uv = np.array([uvs[k[1]] if k[1] >= 0 else (0.0, 0.0) for k in index], float).reshape(-1, 2)
    face_normals = _face_normals(vertices, faces)
    normal = np.zeros_like(vertices)
    for f, face in enumerate(faces):  # a vertex without an OBJ normal takes its (first) face's
        for v in face:
            if index[v][2] < 0 and not normal[v].any():
                normal[v] = face_normals[f]
    has = np.array([k[2] >= 0 for k in index])
    if has.any():
        given = normals[np.array([k[2] for k in index])[has]]
        normal[has] = given / np.maximum(np.linalg.norm(given, axis=1, keepdims=True), 1e-12)
    names = list(dict.fromkeys(face_material))
    return TriangleMesh(vertices, normal, uv, faces, np.array([names.index(m) for m in face_material], np.int64),
                        [materials[name] for name in names])


def _resolve(i, count, path, optional=False):
    """An OBJ index (1-based, negative from the end, 0 = absent) as a 0-based one (-1 = absent)."""
    if i == 0:
        if optional:
            return -1
        raise MeshError(f"{path}: a face corner has no vertex index")
    j = i - 1 if i > 0 else count + i
    if not 0 <= j < count:
        raise MeshError(f"{path}: index {i} is out of range (1-{count})")
    return j


def _face_normals(vertices, faces):
    n = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


def _mesh(vertices, normals, uvs, faces, material):
    return TriangleMesh(np.asarray(vertices, float), np.asarray(normals, float), np.asarray(uvs, float),
                        np.asarray(faces, np.int64), np.zeros(len(faces), np.int64), [material])


def box(size, material):
    """A box of `size` (x, y, z) centred on the origin; each face's texture spans the face."""
    half = 0.5 * np.asarray(size, float)
    vertices, normals, uvs, faces = [], [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            a, b = np.roll(np.eye(3), -1, axis=0)[axis], np.roll(np.eye(3), -2, axis=0)[axis]
            a = a if sign > 0 else -a  # (a, b, n) right-handed, so the face winds counter-clockwise
            base = len(vertices)
            for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                vertices.append(half * (n + s * a + t * b))
                normals.append(n)
                uvs.append(((s + 1) / 2, (t + 1) / 2))
            faces += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return _mesh(vertices, normals, uvs, faces, material)


def _revolved(profile, material):
    """A surface of revolution about z: `profile` rows of (radius, z, normal_r, normal_z), bottom to top."""
    steps = SPHERE_STEPS
    vertices, normals, uvs, faces = [], [], [], []
    for row, (r, z, nr, nz) in enumerate(profile):
        for k in range(steps + 1):
            a = 2 * np.pi * k / steps
            c, s = np.cos(a), np.sin(a)
            vertices.append((r * c, r * s, z))
            normals.append((nr * c, nr * s, nz))
            uvs.append((k / steps, row / (len(profile) - 1)))
    for row in range(len(profile) - 1):
        for k in range(steps):
            i, j = row * (steps + 1) + k, (row + 1) * (steps + 1) + k
            faces += [[i, i + 1, j + 1], [i, j + 1, j]]
    mesh = _mesh(vertices, normals, uvs, faces, material)
    # Drop the degenerate triangles at the poles.
    v = mesh.vertices[mesh.faces]
    keep = np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1) > 1e-12
    mesh.faces, mesh.face_materials = mesh.faces[keep], mesh.face_materials[keep]
    return mesh


def sphere(radius, material):
    rows = SPHERE_STEPS // 2
    profile = [(radius * np.sin(np.pi * i / rows), -radius * np.cos(np.pi * i / rows), np.sin(np.pi * i / rows),
                -np.cos(np.pi * i / rows)) for i in range(rows + 1)]
    return _revolved(profile, material)


def cylinder(radius, length, material):
    """A cylinder along z, capped."""
    h = 0.5 * length
    profile = [(0.0, -h, 0.0, -1.0), (radius, -h, 0.0, -1.0), (radius, -h, 1.0, 0.0), (radius, h, 1.0, 0.0),
               (radius, h, 0.0, 1.0), (0.0, h, 0.0, 1.0)]
    return _revolved(profile, material)


def capsule(radius, length, material):
    """A cylinder of `length` along z with hemispherical ends of `radius`."""
    quarter, h = SPHERE_STEPS // 4, 0.5 * length
    bottom = [(radius * np.sin(np.pi / 2 * i / quarter), -h - radius * np.cos(np.pi / 2 * i / quarter),
               np.sin(np.pi / 2 * i / quarter), -np.cos(np.pi / 2 * i / quarter)) for i in range(quarter + 1)]
    top = [(r, -z, nr, -nz) for r, z, nr, nz in reversed(bottom)]
    return _revolved(bottom + top, material)
