"""A private X display for RenderEngineGl, which renders through GLX and so needs one.

Started once per process when DISPLAY is unset (a headless machine, a CI job, a
bench worker); processes started afterwards inherit DISPLAY and share it. The
server ends with the thread that started it (PR_SET_PDEATHSIG; here the main
thread, so with the process), not at interpreter exit: GL contexts destroyed late
in shutdown still need their display.
"""

import os
import select
import shutil
import signal
import subprocess
import tempfile
import time

from ts_drake.child_process import die_with_parent

NO_DISPLAY = ("camera.renderer 'gl' needs an X display: DISPLAY is unset and Xvfb is not installed "
              "(apt-get install xvfb), or use renderer 'vtk'")
START_TIMEOUT_S = 10.0


class NoXDisplay(RuntimeError):
    pass


def x_display_problem():
    """Why renderer 'gl' could not have an X display here, or "": DISPLAY names a server that answers, or
    it is unset and Xvfb is installed."""
    display = os.environ.get("DISPLAY")
    if display:
        return "" if x_server_answers(display) else (
            f"camera.renderer 'gl' needs an X display, and DISPLAY={display} names no X server that answers: "
            "unset DISPLAY (ts_drake then starts Xvfb), or use renderer 'moderngl'")
    return "" if shutil.which("Xvfb") is not None else NO_DISPLAY


def x_display_available():
    return not x_display_problem()


def x_server_answers(display, timeout_s=1.0):
    """Whether an X server accepts connections at `display` ('[host]:N[.screen]')."""
    import socket

    host, _, rest = display.rpartition(":")
    number = rest.split(".")[0]
    if not number.isdigit():
        return False
    if host in ("", "unix"):
        addresses = [(socket.AF_UNIX, f"/tmp/.X11-unix/X{number}"), (socket.AF_UNIX, f"\0/tmp/.X11-unix/X{number}")]
    else:
        addresses = [(socket.AF_INET, (host, 6000 + int(number)))]
    for family, address in addresses:
        try:
            with socket.socket(family, socket.SOCK_STREAM) as s:
                s.settimeout(timeout_s)
                s.connect(address)
                return True
        except OSError:
            continue
    return False


def ensure_x_display():
    """DISPLAY, after starting Xvfb if it was unset (NoXDisplay if it cannot, or if DISPLAY names no server)."""
    if os.environ.get("DISPLAY"):
        if why := x_display_problem():
            raise NoXDisplay(why)
        return os.environ["DISPLAY"]
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        raise NoXDisplay(NO_DISPLAY)
    # Display numbers from the pid, not the lowest free one, so that sibling processes starting
    # and stopping servers in quick succession (tests, bench workers) do not reuse each other's.
    first = 100 + os.getpid() % 20000
    reason = ""
    for number in range(first, first + 20):
        ready, reason = _start_xvfb(xvfb, number)
        if ready:
            os.environ["DISPLAY"] = f":{number}"
            return os.environ["DISPLAY"]
    raise NoXDisplay(f"camera.renderer 'gl': Xvfb did not start on displays :{first}-:{first + 19} ({reason})")


def _read_line(fd, timeout_s):
    """The first line written to fd within timeout_s, without its newline ("" on timeout or EOF).

    Xvfb writes the number and the newline separately, and dies if the second write finds
    the pipe closed, so the reader waits for the newline.
    """
    deadline = time.monotonic() + timeout_s
    data = b""
    while not data.endswith(b"\n"):
        ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        chunk = os.read(fd, 64) if ready else b""
        if not chunk:
            break
        data += chunk
    return data.decode(errors="replace").strip() if data.endswith(b"\n") else ""


def _start_xvfb(xvfb, number):
    """(True, "") once Xvfb accepts clients on :number, else (False, why)."""
    read, write = os.pipe()
    log = tempfile.TemporaryFile()
    try:
        # With -displayfd Xvfb writes the display number once it accepts clients.
        server = subprocess.Popen([xvfb, f":{number}", "-displayfd", str(write), "-screen", "0", "640x480x24",
                                   "-nolisten", "tcp"], pass_fds=(write,), stdin=subprocess.DEVNULL,
                                  stdout=subprocess.DEVNULL, stderr=log, preexec_fn=die_with_parent(signal.SIGTERM))
        os.close(write)
        write = None
        written = _read_line(read, START_TIMEOUT_S)
    finally:
        os.close(read)
        if write is not None:
            os.close(write)
    if written == str(number):
        log.close()
        return True, ""
    server.kill()
    server.wait()
    log.seek(0)
    lines = [line.strip() for line in log.read().decode(errors="replace").splitlines() if line.strip()]
    log.close()
    return False, lines[-1] if lines else f"exit status {server.returncode}"
