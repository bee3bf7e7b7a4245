#!/usr/bin/env python3
"""The two render engines prototyped for the cameras, timed on the real world along LRU.

Usage: scripts/bench_render_candidates.py [--views 60]

- moderngl: OpenGL 3.3 on EGL (Mesa's llvmpipe here), ts_drake.render.opengl as shipped: the stereo pair in
  one pass, with 1 and 2 llvmpipe threads, and the image alone.
- numba: a compiled CPU rasteriser (scripts/prototypes/numba_raster.py: integer edge functions, a z-buffer
  on 1/z, perspective-correct trilinear sampling in integers, no fast-math), one image per thread: the pair
  is the two images in two threads.

Both draw the same meshes (the world's OBJ files) with the same lights and intrinsics. Prints the median ms
per image and per pair, and whether each engine gives the same bits twice. Each configuration runs in a
fresh process (llvmpipe reads its thread count once).
"""

import argparse
import hashlib
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts" / "prototypes"))

import numpy as np  # noqa: E402

from ts_drake import MODELS_DIR  # noqa: E402
from ts_drake.child_process import in_fresh_process  # noqa: E402

WORLD = MODELS_DIR / "world" / "corridors"


def _setup():
    from ts_drake.render.mesh import read_obj
    from ts_drake.scenario import load_scenario
    from ts_drake.sensors.camera import pinhole_camera, room_lights
    from ts_drake.sensors.camera_config import left_camera_mount_matrix
    from ts_drake.trajectory.desired import make_trajectory

    scenario = load_scenario(None, "{trajectory: {name: LRU}}")
    g = make_trajectory(scenario.trajectory)
    X_RC = left_camera_mount_matrix(scenario.camera)
    X_LR = np.eye(4)
    X_LR[0, 3] = scenario.camera.baseline
    rigs = []
    for x, y, th in g.poses_at(np.linspace(0, g.duration, 60, endpoint=False)):
        X_WR = np.eye(4)
        X_WR[:2, :2] = [[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]]
        X_WR[:2, 3] = [x, y]
        rigs.append((X_WR @ X_RC, X_WR @ X_RC @ X_LR))
    meshes = [read_obj(WORLD / "building.obj"), read_obj(WORLD / "ceiling.obj")]
    return pinhole_camera(scenario.camera), room_lights(), meshes, rigs


def _medians(samples):
    return 1e3 * float(np.median(samples[3:]))


def moderngl_run(threads, views):
    from ts_drake.render.opengl import OpenGlRenderer
    from ts_drake.sensors.opengl_cameras import lights_from_parameters

    camera, lights, meshes, rigs = _setup()
    renderer = OpenGlRenderer(camera, 2, lights=lights_from_parameters(lights), threads=threads)
    single = OpenGlRenderer(camera, 1, lights=lights_from_parameters(lights), threads=threads)
    poses = {}
    for k, mesh in enumerate(meshes):
        renderer.add_geometry(k, mesh, k + 1)
        single.add_geometry(k, mesh, k + 1)
        poses[k] = np.eye(4)
    pair, image, digests = [], [], []
    for _ in range(2):
        h = hashlib.sha256()
        for left, right in rigs[:views]:
            start = time.perf_counter()
            images = renderer.render_color([left, right], poses)
            pair.append(time.perf_counter() - start)
            h.update(images.tobytes())
            start = time.perf_counter()
            single.render_color([left], poses)
            image.append(time.perf_counter() - start)
        digests.append(h.hexdigest())
    return renderer.device, _medians(image), _medians(pair), digests[0] == digests[1]


class NumbaRasteriser:
    """The prototype's kernels over the world's meshes (one geometry frame: the world)."""

    def __init__(self, camera, lights, meshes):
        import numba_raster as raster
        from numba_textures import texture_atlas

        self.raster, self.camera = raster, camera
        materials, parts, base = [], [], 0
        for mesh in meshes:
            parts.append((mesh.vertices, mesh.normals, mesh.uvs, mesh.faces + base,
                          mesh.face_materials + len(materials)))
            base += len(mesh.vertices)
            materials += mesh.materials
        self.p, self.n, self.uv, self.faces, self.face_material = (np.vstack([p[i] for p in parts]) if i < 4 else
                                                                   np.concatenate([p[i] for p in parts])
                                                                   for i in range(5))
        self.face_label = np.ones(len(self.faces), np.int16)
        self.geometry = np.zeros(len(self.p), np.int64)
        self.atlas = texture_atlas(materials)
        self.lights = lights
        self.stages = []  # (rasterise s, shade s) of each image: where its time goes

    def render(self, X_WC):
        r, c = self.raster, self.camera
        X_CW = np.linalg.inv(X_WC)
        p_C, n_C, light = np.empty_like(self.p), np.empty_like(self.n), np.empty(len(self.p))
        r.transform_vertices(self.p, self.n, self.geometry, X_CW[None, :3, :], p_C, n_C)
        directions = np.array([(np.asarray(x.direction) if x.frame == "camera" else X_CW[:3, :3] @ x.direction)
                               / np.linalg.norm(x.direction) for x in self.lights])
        r.vertex_light(n_C, directions, np.array([x.intensity for x in self.lights]), light)
        inv_z = np.zeros((c.height, c.width))
        triangle = np.full((c.height, c.width), -1, np.int64)
        planes = np.empty((2 * len(self.faces) + 8, 4, 3))
        plane_material = np.empty(len(planes), np.int64)
        plane_label = np.empty(len(planes), np.int16)
        start = time.perf_counter()
        r.rasterise(p_C, self.uv, light, self.faces, self.face_material, self.face_label, c.fx, c.fy, c.cx, c.cy,
                    c.near, c.far, inv_z, triangle, planes, plane_material, plane_label)
        color = np.empty((c.height, c.width, 4), np.uint8)
        depth = np.empty((c.height, c.width), np.float32)
        label = np.empty((c.height, c.width), np.int16)
        a = self.atlas
        rasterised = time.perf_counter()
        r.shade(inv_z, triangle, planes, plane_material, plane_label, a.texels, a.offsets, a.widths, a.heights,
                a.levels, a.diffuse, np.array([153, 153, 153], np.int64), c.near, c.far, color, depth, label, 32766)
        self.stages.append((rasterised - start, time.perf_counter() - rasterised))
        return color


def numba_run(views):
    from concurrent.futures import ThreadPoolExecutor

    camera, lights, meshes, rigs = _setup()
    engines = [NumbaRasteriser(camera, lights, meshes) for _ in range(2)]
    pool = ThreadPoolExecutor(2)
    engines[0].render(rigs[0][0])  # compiles (or loads the cache)
    pair, image, digests, alone = [], [], [], []
    for _ in range(2):
        h = hashlib.sha256()
        for left, right in rigs[:views]:
            start = time.perf_counter()
            images = list(pool.map(lambda job: job[0].render(job[1]), zip(engines, (left, right))))
            pair.append(time.perf_counter() - start)
            h.update(images[0].tobytes() + images[1].tobytes())
            start = time.perf_counter()
            engines[0].render(left)
            image.append(time.perf_counter() - start)
            alone.append(engines[0].stages[-1])
        digests.append(h.hexdigest())
    stages = np.array(alone[3:])
    rasterise, shade = 1e3 * np.median(stages, axis=0)
    split = f"rasterise {rasterise:.1f} ms, shade (attributes, texture sampling, colour) {shade:.1f} ms"
    return "numba (CPU)", _medians(image), _medians(pair), digests[0] == digests[1], split


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=60, help="poses along LRU, each rendered twice")
    args = parser.parse_args()
    print("| engine | threads | device | image ms | stereo pair ms | same bits twice |")
    print("|---|---|---|---|---|---|")
    for threads in (1, 2):
        device, image, pair, same = in_fresh_process(moderngl_run, threads, args.views)
        print(f"| moderngl | {threads} | {device} | {image:.1f} | {pair:.1f} | {'yes' if same else 'no'} |",
              flush=True)
    device, image, pair, same, split = in_fresh_process(numba_run, args.views)
    print(f"| numba | 1 an image | {device} | {image:.1f} | {pair:.1f} | {'yes' if same else 'no'} |", flush=True)
    print(f"\nnumba, one image (median): {split}")


if __name__ == "__main__":
    main()
