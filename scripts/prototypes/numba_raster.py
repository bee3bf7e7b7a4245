"""The rasteriser's compiled kernels: triangles in the camera frame to colour, depth and label images.

Two passes. The first clips each front-facing triangle at the near plane, projects it with the pinhole
intrinsics, and scan-converts it on a fixed-point grid (1/256 px) with integer edge functions and the
top-left rule, so that triangles sharing an edge cover each pixel once and no pixel falls between them; the
depth test keeps, per pixel, the triangle of largest 1/z. The second pass shades each pixel once: the
perspective-correct texture coordinates and light (planes of q/z over the image), the mip level from their
screen-space derivatives, a trilinear texture sample, the diffuse colour, the clipped metric depth and the
label.

Only IEEE arithmetic in a fixed order, no fast-math, no library functions whose last bits vary by processor
(the level of detail's logarithm is computed here), so the same scene gives the same images on any x86-64.
Pixel (i, j) has its centre at (i + 0.5, j + 0.5), Drake's convention.
"""

import math

import numba
import numpy as np

SUBPIXEL = 256  # fixed-point steps per pixel of the edge functions
_PLANES = 4  # attributes interpolated over a triangle: 1/z, u/z, v/z, light/z
KEEP = dict(cache=True, nogil=True, error_model="numpy")


@numba.njit(**KEEP)
def transform_vertices(points, normals, geometry, X_CG, p_C, n_C):
    """Vertices and normals of every geometry in the camera frame: p_C = R_CG p_G + p_CG (X_CG: G x 3 x 4)."""
    for k in range(points.shape[0]):
        X = X_CG[geometry[k]]
        for r in range(3):
            p_C[k, r] = X[r, 0] * points[k, 0] + X[r, 1] * points[k, 1] + X[r, 2] * points[k, 2] + X[r, 3]
            n_C[k, r] = X[r, 0] * normals[k, 0] + X[r, 1] * normals[k, 1] + X[r, 2] * normals[k, 2]


@numba.njit(**KEEP)
def vertex_light(n_C, light_directions_C, light_intensities, light):
    """Diffuse (Lambert) light at each vertex: sum of intensity * max(0, -n . d) over the directional lights
    (d: the direction the light travels, unit, camera frame)."""
    for k in range(n_C.shape[0]):
        total = 0.0
        for i in range(light_directions_C.shape[0]):
            d = light_directions_C[i]
            c = -(n_C[k, 0] * d[0] + n_C[k, 1] * d[1] + n_C[k, 2] * d[2])
            if c > 0.0:
                total += light_intensities[i] * c
        light[k] = total


@numba.njit(**KEEP, inline="always")
def _half_log2(bits):
    """0.5 log2(x) from the bits of a float64 x > 0: its exponent, and a polynomial in its mantissa (error
    < 0.001 levels), in plain arithmetic, so the same on every processor."""
    e = (bits >> 52) - 1023
    y = (bits & 0xFFFFFFFFFFFFF) * (1.0 / 4503599627370496.0)  # x = 2^e (1 + y), y in [0, 1)
    return 0.5 * (e + y * (1.4425449 + y * (-0.7181452 + y * (0.4575485 + y * (-0.2779042 + y * 0.0958776)))))


@numba.njit(**KEEP)
def _clip_near(poly, count, near, out):
    """Sutherland-Hodgman of polygon rows (x, y, z, u, v, light) against z >= near; returns the new count."""
    n = 0
    for i in range(count):
        a, b = poly[i], poly[(i + 1) % count]
        a_in, b_in = a[2] >= near, b[2] >= near
        if a_in:
            out[n, :] = a
            n += 1
        if a_in != b_in:
            t = (near - a[2]) / (b[2] - a[2])
            for c in range(6):
                out[n, c] = a[c] + t * (b[c] - a[c])
            out[n, 2] = near
            n += 1
    return n


@numba.njit(**KEEP)
def _edge_start(xa, ya, xb, yb, px, py):
    """Edge function of a -> b at (px, py) (fixed point), less one where the top-left rule excludes it."""
    e = (xb - xa) * (py - ya) - (yb - ya) * (px - xa)
    dy, dx = yb - ya, xb - xa
    if not (dy > 0 or (dy == 0 and dx < 0)):
        e -= 1
    return e


@numba.njit(**KEEP)
def rasterise(p_C, uv, light, faces, face_material, face_label, fx, fy, cx, cy, near, far, inv_z, triangle,
              planes, plane_material, plane_label):
    """Pass one: fills `inv_z` (H x W, 0 = nothing) and `triangle` (H x W, -1 = nothing) with the nearest
    clipped triangle at each pixel centre; `planes[t]` (4 x 3: q = a x + b y + c for q in 1/z, u/z, v/z,
    light/z, pixel coordinates) and its material and label. Returns the number of clipped triangles."""
    height, width = inv_z.shape
    poly = np.empty((3, 6))
    clipped = np.empty((4, 6))
    screen = np.empty((4, 2))
    fixed = np.empty((4, 2), np.int64)
    count = 0
    min_w, max_w = 1.0 / far, 1.0 / near
    for f in range(faces.shape[0]):
        for k in range(3):
            v = faces[f, k]
            poly[k, 0], poly[k, 1], poly[k, 2] = p_C[v, 0], p_C[v, 1], p_C[v, 2]
            poly[k, 3], poly[k, 4], poly[k, 5] = uv[v, 0], uv[v, 1], light[v]
        # Back faces (seen from behind: the camera on the back side of the plane) are not drawn.
        e1 = (poly[1, 0] - poly[0, 0], poly[1, 1] - poly[0, 1], poly[1, 2] - poly[0, 2])
        e2 = (poly[2, 0] - poly[0, 0], poly[2, 1] - poly[0, 1], poly[2, 2] - poly[0, 2])
        nx = e1[1] * e2[2] - e1[2] * e2[1]
        ny = e1[2] * e2[0] - e1[0] * e2[2]
        nz = e1[0] * e2[1] - e1[1] * e2[0]
        if nx * poly[0, 0] + ny * poly[0, 1] + nz * poly[0, 2] >= 0.0:
            continue
        if poly[0, 2] < near and poly[1, 2] < near and poly[2, 2] < near:
            continue
        n = _clip_near(poly, 3, near, clipped)
        for k in range(n):
            sx = fx * clipped[k, 0] / clipped[k, 2] + cx
            sy = fy * clipped[k, 1] / clipped[k, 2] + cy
            fixed[k, 0] = int(math.floor(sx * SUBPIXEL + 0.5))
            fixed[k, 1] = int(math.floor(sy * SUBPIXEL + 0.5))
            screen[k, 0] = fixed[k, 0] / SUBPIXEL
            screen[k, 1] = fixed[k, 1] / SUBPIXEL
        for k in range(1, n - 1):
            count = _scan(0, k, k + 1, clipped, screen, fixed, face_material[f], face_label[f], min_w, max_w,
                          width, height, inv_z, triangle, planes, plane_material, plane_label, count)
    return count


@numba.njit(**KEEP)
def _scan(i0, i1, i2, attributes, screen, fixed, material, label, min_w, max_w, width, height, inv_z, triangle,
          planes, plane_material, plane_label, count):
    x0, y0 = fixed[i0, 0], fixed[i0, 1]
    x1, y1 = fixed[i1, 0], fixed[i1, 1]
    x2, y2 = fixed[i2, 0], fixed[i2, 1]
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if area == 0:
        return count
    if area < 0:  # make the winding positive in image coordinates
        i1, i2 = i2, i1
        x1, y1, x2, y2 = x2, y2, x1, y1
    lo_i = max(0, (min(x0, x1, x2) - SUBPIXEL // 2 + SUBPIXEL - 1) // SUBPIXEL)
    hi_i = min(width - 1, (max(x0, x1, x2) - SUBPIXEL // 2) // SUBPIXEL)
    lo_j = max(0, (min(y0, y1, y2) - SUBPIXEL // 2 + SUBPIXEL - 1) // SUBPIXEL)
    hi_j = min(height - 1, (max(y0, y1, y2) - SUBPIXEL // 2) // SUBPIXEL)
    if lo_i > hi_i or lo_j > hi_j:
        return count
    # The planes of q / z over the image, through the three (snapped) vertices.
    ax, ay = screen[i1, 0] - screen[i0, 0], screen[i1, 1] - screen[i0, 1]
    bx, by = screen[i2, 0] - screen[i0, 0], screen[i2, 1] - screen[i0, 1]
    det = ax * by - bx * ay
    t = count
    for q in range(_PLANES):
        w0 = 1.0 / attributes[i0, 2]
        w1 = 1.0 / attributes[i1, 2]
        w2 = 1.0 / attributes[i2, 2]
        if q > 0:
            w0 *= attributes[i0, 2 + q]
            w1 *= attributes[i1, 2 + q]
            w2 *= attributes[i2, 2 + q]
        a = ((w1 - w0) * by - (w2 - w0) * ay) / det
        b = ((w2 - w0) * ax - (w1 - w0) * bx) / det
        planes[t, q, 0], planes[t, q, 1], planes[t, q, 2] = a, b, w0 - a * screen[i0, 0] - b * screen[i0, 1]
    plane_material[t], plane_label[t] = material, label
    wa, wb, wc = planes[t, 0, 0], planes[t, 0, 1], planes[t, 0, 2]
    px0 = lo_i * SUBPIXEL + SUBPIXEL // 2
    drew = False
    for j in range(lo_j, hi_j + 1):
        py = j * SUBPIXEL + SUBPIXEL // 2
        e0 = _edge_start(x1, y1, x2, y2, px0, py)
        e1 = _edge_start(x2, y2, x0, y0, px0, py)
        e2 = _edge_start(x0, y0, x1, y1, px0, py)
        d0, d1, d2 = -(y2 - y1) * SUBPIXEL, -(y0 - y2) * SUBPIXEL, -(y1 - y0) * SUBPIXEL
        w_row = wb * (j + 0.5) + wc
        for i in range(lo_i, hi_i + 1):
            if e0 >= 0 and e1 >= 0 and e2 >= 0:
                w = wa * (i + 0.5) + w_row
                if min_w <= w <= max_w and w > inv_z[j, i]:
                    inv_z[j, i] = w
                    triangle[j, i] = t
                    drew = True
            e0 += d0
            e1 += d1
            e2 += d2
    return count + 1 if drew else count


@numba.njit(**KEEP, inline="always")
def _channel(value):
    return int(min(max(value + 0.5, 0.0), 255.0))


@numba.njit(**KEEP)
def shade(inv_z, triangle, planes, plane_material, plane_label, texels, offsets, widths, heights, levels,
          diffuse, background, near, far, color, depth, label, empty_label):
    """Pass two: `color` (H x W x 4 uint8), `depth` (H x W float32 [m]; inf where nothing is nearer than far)
    and `label` (H x W int16) from the first pass. `texels`: the atlas's packed ones.

    A row is shaded a run of one triangle at a time, in short loops with no dependence between pixels: the
    plane arithmetic in one (vectorised), the texture sampling in the next, so that the processor overlaps
    many pixels' work instead of waiting on one pixel's long chain."""
    height, width = inv_z.shape
    z_of, u_of, v_of, lit_of = np.empty(width), np.empty(width), np.empty(width), np.empty(width)
    rho2_of = np.empty(width)
    rho2_bits = rho2_of.view(np.int64)
    r_of, g_of, b_of = np.empty(width, np.int64), np.empty(width, np.int64), np.empty(width, np.int64)
    for j in range(height):
        y = j + 0.5
        start = 0
        while start < width:
            t = triangle[j, start]
            end = start + 1
            while end < width and triangle[j, end] == t:
                end += 1
            if t < 0:
                for i in range(start, end):
                    color[j, i, 0], color[j, i, 1], color[j, i, 2], color[j, i, 3] = (background[0],
                                                                                      background[1],
                                                                                      background[2], 255)
                    depth[j, i] = np.inf
                    label[j, i] = empty_label
                start = end
                continue
            m = plane_material[t]
            wa, wb, wc = planes[t, 0, 0], planes[t, 0, 1], planes[t, 0, 2]
            ua, ub, uc = planes[t, 1, 0], planes[t, 1, 1], planes[t, 1, 2]
            va, vb, vc = planes[t, 2, 0], planes[t, 2, 1], planes[t, 2, 2]
            la, lb, lc = planes[t, 3, 0], planes[t, 3, 1], planes[t, 3, 2]
            w_row, u_row, v_row, l_row = wb * y + wc, ub * y + uc, vb * y + vc, lb * y + lc
            tw, th = float(widths[m, 0]), float(heights[m, 0])
            for i in range(start, end):
                x = i + 0.5
                z = 1.0 / (wa * x + w_row)
                u, v = (ua * x + u_row) * z, (va * x + v_row) * z
                z_of[i], u_of[i], v_of[i], lit_of[i] = z, u, v, (la * x + l_row) * z
                # d(q/w)/dx = (dq/dx - (q/w) dw/dx) / w, in texels of level 0.
                dudx, dvdx = (ua - u * wa) * z * tw, (va - v * wa) * z * th
                dudy, dvdy = (ub - u * wb) * z * tw, (vb - v * wb) * z * th
                rho2_of[i] = max(max(dudx * dudx + dvdx * dvdx, dudy * dudy + dvdy * dvdy), 1.0)
            top = levels[m] - 1.0
            for i in range(start, end):
                # Trilinear: bilinear samples of levels d and d + 1, with 8-bit weights as texture units
                # have, in integers (each channel times 2^24).
                lod = min(_half_log2(rho2_bits[i]), top)
                d = int(lod)
                a = int((lod - d) * 256.0)
                r = g = b = 0
                for k in range(2 if a > 0 else 1):
                    level = d + k
                    weight = 256 if a == 0 else (256 - a if k == 0 else a)
                    lw, lh, offset = widths[m, level], heights[m, level], offsets[m, level]
                    x, yy = u_of[i] * lw - 0.5, (1.0 - v_of[i]) * lh - 0.5  # texel coordinates, rows from the top
                    fx, fy = math.floor(x), math.floor(yy)
                    ax, ay = int((x - fx) * 256.0), int((yy - fy) * 256.0)
                    i0, j0 = int(fx), int(fy)
                    i1, j1 = min(max(i0 + 1, 0), lw - 1), min(max(j0 + 1, 0), lh - 1)
                    i0, j0 = min(max(i0, 0), lw - 1), min(max(j0, 0), lh - 1)
                    t00, t01 = texels[offset + j0 * lw + i0], texels[offset + j0 * lw + i1]
                    t10, t11 = texels[offset + j1 * lw + i0], texels[offset + j1 * lw + i1]
                    w00, w01 = weight * (256 - ax) * (256 - ay), weight * ax * (256 - ay)
                    w10, w11 = weight * (256 - ax) * ay, weight * ax * ay
                    r += w00 * (t00 & 255) + w01 * (t01 & 255) + w10 * (t10 & 255) + w11 * (t11 & 255)
                    g += (w00 * ((t00 >> 8) & 255) + w01 * ((t01 >> 8) & 255) + w10 * ((t10 >> 8) & 255)
                          + w11 * ((t11 >> 8) & 255))
                    b += (w00 * ((t00 >> 16) & 255) + w01 * ((t01 >> 16) & 255) + w10 * ((t10 >> 16) & 255)
                          + w11 * ((t11 >> 16) & 255))
                r_of[i], g_of[i], b_of[i] = r, g, b
            kr, kg, kb = diffuse[m, 0] / 16777216.0, diffuse[m, 1] / 16777216.0, diffuse[m, 2] / 16777216.0
            lab = plane_label[t]
            for i in range(start, end):
                lit = lit_of[i]
                color[j, i, 0] = _channel(r_of[i] * (kr * lit))
                color[j, i, 1] = _channel(g_of[i] * (kg * lit))
                color[j, i, 2] = _channel(b_of[i] * (kb * lit))
                color[j, i, 3] = 255
                z = z_of[i]
                depth[j, i] = np.float32(z) if z <= far else np.inf
                label[j, i] = lab
            start = end
