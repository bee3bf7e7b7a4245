"""Child processes: ones that end with their parent (Linux PR_SET_PDEATHSIG), and a call in a fresh one."""

import ctypes
import multiprocessing
import os
import signal

PR_SET_PDEATHSIG = 1

try:
    # Looked up here, in the parent: a forked child may only make async-signal-safe calls.
    _prctl = ctypes.CDLL("libc.so.6", use_errno=True).prctl
except (OSError, AttributeError):
    _prctl = None


def die_with_parent(signum=signal.SIGKILL, ignore_sigint=False):
    """A `preexec_fn`: the kernel sends `signum` to the child when the thread that started it ends,
    however the parent ends (even by SIGKILL); `ignore_sigint` leaves Ctrl-C to the parent."""

    def preexec():
        if _prctl is not None:
            _prctl(PR_SET_PDEATHSIG, signum)
        if ignore_sigint:
            signal.signal(signal.SIGINT, signal.SIG_IGN)

    return preexec


def _end_with_parent(parent_pid):
    """Pool initializer: the spawned worker is killed when the thread that started it ends, so
    that killing a benchmark does not leave its child simulating on."""
    if _prctl is not None:
        _prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent_pid:  # the parent ended before the line above
        os._exit(1)


def in_fresh_process(fn, *args):
    """fn(*args) in a freshly spawned Python process, its result (or its exception) returned here.

    For what must not share a process: Drake's Python systems are never freed in-process, and
    GLX (RenderEngineGl) and EGL (RenderEngineVtk) contexts do not mix in one. The child ends
    with the calling thread, however that ends.
    """
    with multiprocessing.get_context("spawn").Pool(1, initializer=_end_with_parent, initargs=(os.getpid(),),
                                                   maxtasksperchild=1) as pool:
        return pool.apply(fn, args)
