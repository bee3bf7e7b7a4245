"""SceneGraph's perception scene as triangle meshes: every geometry with a perception role, its shape
tessellated, its material from the properties Drake's engines read, and its label.

A mesh's materials follow Drake's rule: the OBJ's own MTL materials; else the geometry's `phong/diffuse_map`
and `phong/diffuse`; else a PNG of the OBJ's name beside it; else the diffuse colour alone.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Box, Capsule, Cylinder, Mesh, RenderLabel, Rgba, Role, Sphere

from ts_drake.render import mesh as meshes

SHAPES = ("Box", "Sphere", "Cylinder", "Capsule", "Mesh (OBJ)")
DEFAULT_DIFFUSE = (0.9, 0.7, 0.2, 1.0)  # Drake's default diffuse colour of a geometry without one


class SceneError(ValueError):
    """A perception geometry the renderer cannot draw."""


@dataclass
class SceneGeometry:
    geometry_id: object  # pydrake GeometryId
    name: str
    mesh: meshes.TriangleMesh  # in the geometry frame
    label: int  # RenderLabel value


def _diffuse(properties):
    rgba = properties.GetPropertyOrDefault("phong", "diffuse", Rgba(*DEFAULT_DIFFUSE))
    return (rgba.r(), rgba.g(), rgba.b(), rgba.a())


def _diffuse_map(properties):
    path = properties.GetPropertyOrDefault("phong", "diffuse_map", "")
    return path or None


def shape_mesh(shape, properties, name="geometry"):
    """The TriangleMesh of a Drake shape with its perception `properties`; a SceneError names a shape it
    cannot draw."""
    diffuse, diffuse_map = _diffuse(properties), _diffuse_map(properties)
    if isinstance(shape, Mesh):
        source = shape.source()
        path = Path(source.path()) if source.is_path() else None
        if path is None or path.suffix.lower() != ".obj":
            raise SceneError(f"geometry '{name}': the renderer draws OBJ meshes only, got "
                             f"'{path if path is not None else 'an in-memory mesh'}'")
        if diffuse_map is None and path.with_suffix(".png").exists():
            diffuse_map = str(path.with_suffix(".png"))
        mesh = meshes.read_obj(path, diffuse, diffuse_map)
        mesh.vertices = mesh.vertices * np.asarray(shape.scale3(), float)
        if np.prod(np.sign(shape.scale3())) < 0:  # a mirroring scale turns the faces inside out
            mesh.faces = mesh.faces[:, ::-1].copy()
        mesh.normals = mesh.normals / np.asarray(shape.scale3(), float)
        mesh.normals /= np.maximum(np.linalg.norm(mesh.normals, axis=1, keepdims=True), 1e-300)
        return mesh
    material = meshes.Material(diffuse, None if diffuse_map is None else meshes.read_texture(diffuse_map))
    if isinstance(shape, Box):
        return meshes.box(shape.size(), material)
    if isinstance(shape, Sphere):
        return meshes.sphere(shape.radius(), material)
    if isinstance(shape, Cylinder):
        return meshes.cylinder(shape.radius(), shape.length(), material)
    if isinstance(shape, Capsule):
        return meshes.capsule(shape.radius(), shape.length(), material)
    raise SceneError(f"geometry '{name}': the renderer cannot draw a {type(shape).__name__}; it draws "
                     f"{', '.join(SHAPES)}")


def perception_scene(inspector):
    """[SceneGeometry] of every geometry with a perception role in a SceneGraphInspector."""
    scene = []
    for geometry_id in inspector.GetAllGeometryIds(Role.kPerception):
        properties = inspector.GetPerceptionProperties(geometry_id)
        name = inspector.GetName(geometry_id)
        try:
            mesh = shape_mesh(inspector.GetShape(geometry_id), properties, name)
        except meshes.MeshError as error:
            raise SceneError(f"geometry '{name}': {error}") from None
        label = properties.GetPropertyOrDefault("label", "id", RenderLabel.kDontCare)
        scene.append(SceneGeometry(geometry_id, name, mesh, int(label)))
    return scene
