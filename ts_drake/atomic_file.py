"""A file written whole or not at all: through a temporary file beside it, renamed over it."""

import os
from pathlib import Path


def write_atomic(path, data: bytes | str):
    """Writes `path` through `.NAME.part` renamed over it; on an OSError the file is as it was (and the
    temporary file gone), and the error is raised."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.part")
    try:
        with open(tmp, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)
        raise
