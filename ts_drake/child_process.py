"""Child processes that end with their parent (Linux PR_SET_PDEATHSIG)."""

import ctypes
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
