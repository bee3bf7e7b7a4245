"""One writer per output folder: an OS lock on FOLDER/.lock, held while the process lives.

A run and a bench take the same lock, so two runs into one folder, or a run into a live bench's folder,
are refused instead of overwriting each other. The lock file says who holds it ("PID what").
"""

import fcntl
import os
from pathlib import Path

LOCK_NAME = ".lock"


class FolderInUse(OSError):
    """The folder is locked by another process; `holder` is its "pid what" line."""

    def __init__(self, folder, holder):
        super().__init__(f"{folder} is in use by {holder}")
        self.folder, self.holder = folder, holder


def lock_folder(folder, what):
    """Takes the lock of an existing folder for this process (`what`: 'bench driver' or 'run'); returns the
    lock's file descriptor (the lock goes with it, or with the process). FolderInUse if another holds it."""
    path = Path(folder) / LOCK_NAME
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        text = os.read(fd, 64).decode(errors="replace").strip()
        os.close(fd)
        pid, _, holder_what = text.partition(" ")
        raise FolderInUse(folder, f"another {holder_what or 'bench driver'} (pid {pid or 'unknown'})") from None
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()} {what}\n".encode())
    return fd


def release_folder(folder, fd, remove=False):
    """Releases a lock taken by lock_folder; `remove`: also removes the lock file (a run's folder keeps only
    the run's outputs)."""
    if remove:
        (Path(folder) / LOCK_NAME).unlink(missing_ok=True)
    os.close(fd)
