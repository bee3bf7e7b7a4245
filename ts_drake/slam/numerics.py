"""Arithmetic for the SLAM's compiled loops (numba): the fused multiply-add, so that a compiled product of
small matrices rounds as numpy's does with OpenBLAS on these machines (its kernels accumulate each dot
product as a chain of fused multiply-adds, fma(a2, b2, fma(a1, b1, a0 * b0)), measured on AMD EPYC). A
fused multiply-add is rounded once and exactly, so a compiled loop gives the same bits on every processor,
where numpy's products follow the processor's BLAS kernel."""

import numba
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
