"""Arithmetic for the SLAM's compiled loops (numba): the fused multiply-add, so that a compiled product of
small matrices rounds as numpy's does with OpenBLAS on these machines (its kernels accumulate each dot
product as a chain of fused multiply-adds, fma(a2, b2, fma(a1, b1, a0 * b0)), measured on AMD EPYC). A
fused multiply-add is rounded once and exactly, so a compiled loop gives the same bits on every processor,
where numpy's products follow the processor's BLAS kernel."""

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic


@intrinsic
def fma(typingctx, a, b, c):
    """a * b + c, rounded once (LLVM's llvm.fma: the processor's instruction, or an exact software one)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        return builder.fma(*args)

    return sig, codegen


@numba.njit(cache=True, nogil=True)
def dot3(a0, a1, a2, b0, b1, b2):
    """a . b for 3-vectors, as OpenBLAS's kernels compute an element of a matrix product."""
    return fma(a2, b2, fma(a1, b1, a0 * b0))


@numba.njit(cache=True, nogil=True)
def point_grid(points, cell):
    """Points (N x 2, N > 0) bucketed in square cells `cell` wide from their lowest corner: (x0, y0, nx, ny, start,
    members), where cell c (row-major) holds members[start[c]:start[c + 1]], in increasing index. Every point
    within `cell` of a position is in the 3 x 3 cells around it (cells_around)."""
    n = points.shape[0]
    x0, y0 = points[0, 0], points[0, 1]
    x1, y1 = x0, y0
    for i in range(n):
        x0, y0 = min(x0, points[i, 0]), min(y0, points[i, 1])
        x1, y1 = max(x1, points[i, 0]), max(y1, points[i, 1])
    nx, ny = int((x1 - x0) / cell) + 1, int((y1 - y0) / cell) + 1
    start = np.zeros(nx * ny + 1, np.int64)
    of = np.empty(n, np.int64)
    for i in range(n):
        c = int((points[i, 1] - y0) / cell) * nx + int((points[i, 0] - x0) / cell)
        of[i] = c
        start[c + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    members = np.empty(n, np.int64)
    for i in range(n):
        members[fill[of[i]]] = i
        fill[of[i]] += 1
    return x0, y0, nx, ny, start, members


@numba.njit(cache=True, nogil=True)
def cells_around(x, y, x0, y0, cell, nx, ny):
    """The grid's columns and rows (first and last, inclusive) of the 3 x 3 cells around position (x, y)."""
    cx, cy = int(np.floor((x - x0) / cell)), int(np.floor((y - y0) / cell))
    return max(cx - 1, 0), min(cx + 1, nx - 1), max(cy - 1, 0), min(cy + 1, ny - 1)
