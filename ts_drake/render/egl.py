"""The calling thread's current EGL context, read and restored through libEGL (ctypes).

moderngl's EGL contexts and VTK's share the process's EGL display; these let the OpenGL engine see that
its context is no longer the one a call made current (the display was terminated under it), and leave
current afterwards whatever was before.
"""

import ctypes
import ctypes.util
from functools import cache


@cache
def _library():
    library = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
    for name in ("eglGetCurrentDisplay", "eglGetCurrentContext"):
        getattr(library, name).restype = ctypes.c_void_p
    library.eglGetCurrentSurface.restype = ctypes.c_void_p
    library.eglGetCurrentSurface.argtypes = [ctypes.c_int]
    library.eglMakeCurrent.restype = ctypes.c_uint
    library.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
    return library


EGL_DRAW, EGL_READ = 0x3059, 0x305A


def current():
    """(display, (draw, read) surfaces, context) current to this thread: None for none."""
    egl = _library()
    return (egl.eglGetCurrentDisplay(), (egl.eglGetCurrentSurface(EGL_DRAW), egl.eglGetCurrentSurface(EGL_READ)),
            egl.eglGetCurrentContext())


def make_current(display, surfaces, context):
    """Makes what `current()` returned current again (nothing, where it was nothing)."""
    egl = _library()
    if display is None:  # nothing was current: release ours, on the display that is current now
        display = egl.eglGetCurrentDisplay()
        if display is None:
            return
        surfaces, context = (None, None), None
    egl.eglMakeCurrent(display, surfaces[0], surfaces[1], context)
