"""A private X display for RenderEngineGl, which renders through GLX and so needs one.

Started once per process when DISPLAY is unset (a headless machine, a CI job, a
bench worker); processes started afterwards inherit DISPLAY and share it.
"""

import atexit
import ctypes
import os
import shutil
import signal
import subprocess


class NoXDisplay(RuntimeError):
    pass


def _die_with_parent():
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def _stop(server):
    server.terminate()
    try:
        server.wait(5)
    except subprocess.TimeoutExpired:
        server.kill()


def x_display_available():
    return bool(os.environ.get("DISPLAY")) or shutil.which("Xvfb") is not None


def ensure_x_display():
    """DISPLAY, after starting Xvfb on a free display number if it was unset."""
    if os.environ.get("DISPLAY"):
        return os.environ["DISPLAY"]
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        raise NoXDisplay("camera.renderer 'gl' needs an X display: DISPLAY is unset and Xvfb is not installed "
                         "(apt-get install xvfb), or use renderer 'vtk'")
    read, write = os.pipe()
    # -displayfd: Xvfb picks a free display number and writes it once it accepts clients.
    server = subprocess.Popen([xvfb, "-displayfd", str(write), "-screen", "0", "640x480x24", "-nolisten", "tcp"],
                              pass_fds=(write,), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, preexec_fn=_die_with_parent)
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    if not number:
        server.kill()
        raise NoXDisplay(f"camera.renderer 'gl': Xvfb exited with status {server.wait()} before it was ready")
    atexit.register(_stop, server)
    os.environ["DISPLAY"] = f":{number}"
    return os.environ["DISPLAY"]
