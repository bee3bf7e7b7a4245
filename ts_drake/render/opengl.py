"""An OpenGL 3.3 renderer of triangle meshes (moderngl on a headless EGL context): colour, metric depth and
label images of one scene from pinhole cameras with Drake's intrinsics.

What differs from Drake's GL engine: textures are sampled through their mipmaps, trilinearly, so a far wall
or a floor at a grazing angle neither aliases nor swims as the camera moves (Drake's GL engine samples the
nearest texel of the full-size texture, its VTK engine interpolates it bilinearly, without mipmaps).

Lighting is Lambert's over directional lights, at the vertices: the sum of intensity * max(0, -n . d), the
colour texture * diffuse * that sum, clamped by the framebuffer, as Drake's VTK engine gives a surface
without specular or ambient terms (per vertex, which is per pixel on the planar faces of the worlds).
Colour and depth are separate passes, so a stereo pair that no one asks the depth of pays for colour alone.
Depth is the camera-frame z of the surface, interpolated perspective-correctly (exact for a planar
triangle) rather than read back from the depth buffer; beyond the far plane it is inf, as in Drake.

Without a GPU, Mesa's llvmpipe draws on the CPU; `configure_llvmpipe` fixes its thread count and the
processor features it compiles for before the first context is made. The shaders avoid the operations
llvmpipe approximates with the processor's own estimate instructions (normalize, inversesqrt: RSQRTPS,
whose bits differ between Intel and AMD), so the same scene should give the same images on both.
"""

import os
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from ts_drake.render import egl as _egl

MAX_LIGHTS = 8
EMPTY_LABEL = 32766  # Drake's RenderLabel::kEmpty: nothing was hit

_PROJECTION = """
uniform mat4 X_CG;       // geometry frame to camera frame
uniform vec4 intrinsics; // 2 fx / W, 2 fy / H, 2 cx / W - 1, 2 cy / H - 1
uniform vec2 clip;       // near, far
vec4 project(vec4 p_C) {
    // Pixel (i, j) spans [i, i + 1] x [j, j + 1] with u = fx x / z + cx. Framebuffer rows grow upwards and
    // image rows downwards, so mapping v = 0 to the bottom makes row 0 of the read-back the image's top.
    float n = clip.x, f = clip.y;
    return vec4(intrinsics.x * p_C.x + intrinsics.z * p_C.z, intrinsics.y * p_C.y + intrinsics.w * p_C.z,
                (f + n) / (f - n) * p_C.z - 2.0 * f * n / (f - n), p_C.z);
}
"""

_COLOR_VERTEX = """
#version 330
%(projection)s
uniform int light_count;
uniform vec3 light_directions[%(lights)d];  // camera frame, unit: the direction the light travels
uniform float light_intensities[%(lights)d];
in vec3 p_G;
in vec3 n_G;
in vec2 uv;
out vec2 st;
out float light;
void main() {
    vec4 p_C = X_CG * vec4(p_G, 1.0);
    vec3 n = mat3(X_CG) * n_G;  // unit: the meshes' normals are, and X_CG is rigid (no normalize: see above)
    light = 0.0;
    for (int i = 0; i < light_count; ++i)
        light += light_intensities[i] * max(0.0, -dot(n, light_directions[i]));
    st = uv;
    gl_Position = project(p_C);
}
"""

_COLOR_FRAGMENT = """
#version 330
uniform sampler2D diffuse_map;
uniform vec4 diffuse;
uniform float anisotropy;  // the longest footprint, in texels of the level sampled, before it blurs
in vec2 st;
in float light;
out vec4 color;
void main() {
    // The level of detail of a footprint of axes dx, dy (texels of level 0): its minor axis, unless that
    // makes the major one longer than `anisotropy` texels. 1 is OpenGL's isotropic rule.
    vec2 size = vec2(textureSize(diffuse_map, 0));
    vec2 dx = dFdx(st) * size, dy = dFdy(st) * size;
    float a2 = dot(dx, dx), b2 = dot(dy, dy);
    float major2 = max(a2, b2), minor2 = min(a2, b2);
    float lod = 0.5 * log2(max(major2 / (anisotropy * anisotropy), minor2));
    color = vec4(textureLod(diffuse_map, st, lod).rgb * diffuse.rgb * light, 1.0);
}
"""

_DEPTH_VERTEX = """
#version 330
%(projection)s
in vec3 p_G;
out float z_C;
void main() {
    vec4 p_C = X_CG * vec4(p_G, 1.0);
    z_C = p_C.z;
    gl_Position = project(p_C);
}
"""

_DEPTH_FRAGMENT = """
#version 330
uniform float far;
uniform float label;
in float z_C;
layout(location = 0) out float depth;
layout(location = 1) out float label_out;
void main() {
    depth = z_C <= far ? z_C : 1.0 / 0.0;
    label_out = label;
}
"""


def _source(text):
    return text % {"projection": _PROJECTION, "lights": MAX_LIGHTS}


def configure_llvmpipe(threads):
    """Mesa's software rasteriser: `threads` drawing threads, and code for AVX2 + FMA in 256-bit vectors
    whatever the host has beyond them (GALLIUM_OVERRIDE_CPU_CAPS=avx clears AVX-512), so that an AVX-512
    host compiles what an AVX2 one does. Mesa reads these once per process, at its first context (this
    renderer's or VTK's): a process that renders with VTK first keeps VTK's settings. A value already in
    the environment is kept (a user's own choice)."""
    os.environ.setdefault("LP_NUM_THREADS", str(int(threads)))
    os.environ.setdefault("LP_NATIVE_VECTOR_WIDTH", "256")
    os.environ.setdefault("GALLIUM_OVERRIDE_CPU_CAPS", "avx")


@dataclass
class Light:
    direction: tuple  # the direction the light travels (need not be unit)
    intensity: float
    in_camera_frame: bool  # else in the world frame


@dataclass(frozen=True)
class PinholeCamera:
    width: int  # [px]
    height: int
    fx: float  # [px]
    fy: float
    cx: float  # [px], Drake's convention: the centre of pixel (i, j) is at (i + 0.5, j + 0.5)
    cy: float
    near: float  # [m]
    far: float


class _Part:
    """The triangles of one material of one geometry, as two vertex arrays (colour and depth passes)."""

    def __init__(self, ctx, color_program, depth_program, mesh, material_index, texture):
        corners = mesh.faces[mesh.face_materials == material_index].reshape(-1)
        data = np.hstack([mesh.vertices[corners], mesh.normals[corners], mesh.uvs[corners]]).astype("f4")
        self.buffer = ctx.buffer(data.tobytes())
        self.color = ctx.vertex_array(color_program, [(self.buffer, "3f 3f 2f", "p_G", "n_G", "uv")])
        self.depth = ctx.vertex_array(depth_program, [(self.buffer, "3f 20x", "p_G")])
        self.diffuse = tuple(float(c) for c in mesh.materials[material_index].diffuse)
        self.texture = texture


class OpenGlRenderer:
    """Renders the added geometries as seen by `views` cameras of one pinhole model (a stereo pair: 2).
    The views are drawn one above the other in one framebuffer, read back at once: a pair costs one
    synchronisation of llvmpipe's threads, not two. Poses are 4 x 4 homogeneous float64 matrices.

    Each call makes its own context current (and restores the one before): OpenGL object names are per
    context, so two renderers in one process would otherwise draw with each other's buffers."""

    def __init__(self, camera: PinholeCamera, views=1, background=(0.6, 0.6, 0.6), lights=(), threads=2,
                 anisotropy=4.0):
        if len(lights) > MAX_LIGHTS:
            raise ValueError(f"the OpenGL renderer takes at most {MAX_LIGHTS} lights, got {len(lights)}")
        configure_llvmpipe(threads)
        import moderngl

        self._moderngl = moderngl
        self.camera, self.views = camera, int(views)
        self.background = tuple(float(c) for c in background[:3])
        self.lights = list(lights)
        self._anisotropy = float(anisotropy)
        self._meshes = {}  # key -> (mesh, label): what a new context is given
        self._build()

    def _build(self):
        """A new context with the programs, framebuffers and every added geometry. The context that was
        current before is current again after."""
        moderngl, camera = self._moderngl, self.camera
        previous = _egl.current()
        self.ctx = moderngl.create_standalone_context(backend="egl")
        self._egl_context = _egl.current()[2]
        # Read now, while this context is current: glGetString answers for whichever context is.
        self._device = self.ctx.info["GL_RENDERER"]
        self.ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.front_face = "cw"  # the projection's flip of y mirrors the winding of the front faces
        self.color_program = self.ctx.program(vertex_shader=_source(_COLOR_VERTEX),
                                              fragment_shader=_source(_COLOR_FRAGMENT))
        self.depth_program = self.ctx.program(vertex_shader=_source(_DEPTH_VERTEX),
                                              fragment_shader=_source(_DEPTH_FRAGMENT))
        size = (camera.width, camera.height * self.views)
        self._color = self.ctx.framebuffer([self.ctx.renderbuffer(size, 4)], self.ctx.depth_renderbuffer(size))
        self._depth = self.ctx.framebuffer([self.ctx.renderbuffer(size, 1, dtype="f4"),
                                            self.ctx.renderbuffer(size, 1, dtype="f4")],  # labels < 2^24: exact
                                           self.ctx.depth_renderbuffer(size))
        for program in (self.color_program, self.depth_program):
            self._set(program, "intrinsics", (2 * camera.fx / camera.width, 2 * camera.fy / camera.height,
                                              2 * camera.cx / camera.width - 1, 2 * camera.cy / camera.height - 1))
            self._set(program, "clip", (camera.near, camera.far))
        self._set(self.depth_program, "far", camera.far)
        self._set(self.color_program, "diffuse_map", 0)
        self._set(self.color_program, "anisotropy", self._anisotropy)
        self._white = self._texture(np.full((1, 1, 3), 255, np.uint8))
        self._textures = {}
        self.geometries = {}  # key -> ([_Part], label)
        for key, (mesh, label) in self._meshes.items():
            self._add_geometry(key, mesh, label)
        _egl.make_current(*previous)

    @contextmanager
    def _current(self):
        """This renderer's context, current for the block. If another library terminated the EGL display it
        lived on (VTK does when one of its render windows is freed, and the display is the process's
        one), its objects are gone and it draws nothing: then a new context is built first."""
        self.ctx.__enter__()
        if _egl.current()[2] != self._egl_context:
            self.ctx.__exit__(None, None, None)
            self._build()
            self.ctx.__enter__()
        try:
            yield
        finally:
            self.ctx.__exit__(None, None, None)

    def clear(self):
        """Removes every geometry."""
        self._meshes.clear()
        self.geometries.clear()

    @property
    def device(self):
        """What draws: e.g. 'llvmpipe (LLVM 15.0.6, 256 bits)' or a GPU's name."""
        return self._device

    def _texture(self, image):
        """A mipmapped texture of an H x W x 3 RGB image (rows from the top), sampled trilinearly, clamped
        at its edges (Drake's engines repeat only a texture scaled beyond 1)."""
        moderngl = self._moderngl
        rows = image[::-1]  # GL's first row is the bottom one (v = 0), as in OBJ
        # Stored as RGBA: llvmpipe fetches 4-byte texels faster than 3-byte ones (2 ms a pair), same colours.
        rgba = np.concatenate([rows, np.full((*rows.shape[:2], 1), 255, np.uint8)], axis=2)
        texture = self.ctx.texture((image.shape[1], image.shape[0]), 4, rgba.tobytes())
        texture.build_mipmaps()
        texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = False
        return texture

    def add_geometry(self, key, mesh, label):
        """`mesh`: a ts_drake.render.mesh.TriangleMesh in the frame its pose will give; equal textures are
        uploaded once."""
        self._meshes[key] = (mesh, int(label))
        with self._current():
            self._add_geometry(key, mesh, label)

    def _add_geometry(self, key, mesh, label):
        parts = []
        for index, material in enumerate(mesh.materials):
            if not np.any(mesh.face_materials == index):
                continue
            texture = self._white
            if material.texture is not None:
                content = (material.texture.shape, material.texture.tobytes())
                if content not in self._textures:
                    self._textures[content] = self._texture(material.texture)
                texture = self._textures[content]
            parts.append(_Part(self.ctx, self.color_program, self.depth_program, mesh, index, texture))
        self.geometries[key] = (parts, int(label))

    @staticmethod
    def _set(program, name, value):
        if name in program:  # the compiler drops a uniform no output depends on
            program[name].value = value

    def _draw(self, framebuffer, program, X_WCs, poses, color):
        if len(X_WCs) != self.views:
            raise ValueError(f"{self.views} camera poses expected, got {len(X_WCs)}")
        width, height = self.camera.width, self.camera.height
        for view, X_WC in enumerate(X_WCs):
            framebuffer.viewport = (0, view * height, width, height)
            X_CW = np.linalg.inv(X_WC)
            if color:
                self._lights(X_CW[:3, :3])
            for key, (parts, label) in self.geometries.items():
                program["X_CG"].write((X_CW @ poses[key]).T.astype("f4").tobytes())
                self._set(program, "label", float(label))
                for part in parts:
                    if color:
                        program["diffuse"].value = part.diffuse
                        part.texture.use(0)
                        part.color.render()
                    else:
                        part.depth.render()
        framebuffer.viewport = (0, 0, width, height * self.views)

    def _lights(self, R_CW):
        directions = np.zeros((MAX_LIGHTS, 3), "f4")
        intensities = np.zeros(MAX_LIGHTS, "f4")
        for i, light in enumerate(self.lights):
            d = np.asarray(light.direction, float) / np.linalg.norm(light.direction)
            directions[i] = d if light.in_camera_frame else R_CW @ d
            intensities[i] = light.intensity
        program = self.color_program
        self._set(program, "light_count", len(self.lights))
        if "light_directions" in program:
            program["light_directions"].write(directions.tobytes())
            program["light_intensities"].write(intensities.tobytes())

    def render_color(self, X_WCs, poses):
        """views x H x W x 4 RGBA uint8: the images of the cameras at X_WCs (one pose a view); `poses`:
        {geometry key: X_WG}."""
        with self._current():
            return self._render_color(X_WCs, poses)

    def _render_color(self, X_WCs, poses):
        self._color.use()
        self._color.clear(*self.background, 1.0, depth=1.0)
        self._draw(self._color, self.color_program, X_WCs, poses, color=True)
        c = self.camera
        return np.frombuffer(self._color.read(components=4), np.uint8).reshape(self.views, c.height, c.width, 4)

    def render_depth_label(self, X_WCs, poses):
        """(depth views x H x W float32 [m], inf where nothing is nearer than far; label views x H x W
        int16) of the cameras at X_WCs."""
        with self._current():
            return self._render_depth_label(X_WCs, poses)

    def _render_depth_label(self, X_WCs, poses):
        framebuffer = self._depth
        framebuffer.use()
        # Each attachment has its own clear value: one clear each, masked to it.
        for i, value in enumerate((np.inf, float(EMPTY_LABEL))):
            framebuffer.color_mask = tuple((k == i,) * 4 for k in range(2))
            framebuffer.clear(value, 0.0, 0.0, 0.0, depth=1.0)
        framebuffer.color_mask = ((True,) * 4,) * 2
        self._draw(framebuffer, self.depth_program, X_WCs, poses, color=False)
        shape = (self.views, self.camera.height, self.camera.width)
        depth = np.frombuffer(framebuffer.read(components=1, attachment=0, dtype="f4"), np.float32)
        label = np.frombuffer(framebuffer.read(components=1, attachment=1, dtype="f4"), np.float32)
        return depth.reshape(shape), label.astype(np.int16).reshape(shape)
