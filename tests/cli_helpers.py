"""The command line as the hostile-input tests drive it: `ts-drake ARGS` in a fresh process, and the check that
it refused with one line."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

FLAT_WORLD = """<?xml version="1.0"?>
<sdf version="1.9"><model name="flat"><static>true</static><link name="l">
  <visual name="floor"><pose>0 0 -0.05 0 0 0</pose><geometry><box><size>40 40 0.1</size></box></geometry></visual>
</link></model></sdf>
"""


def cli(*args, cwd=ROOT, timeout=300):
    return subprocess.run([sys.executable, "-m", "ts_drake.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


def refused(done, message):
    """Exit status 2 with one line on stderr that holds `message`, and no traceback."""
    lines = [line for line in done.stderr.splitlines() if not line.startswith("INFO:drake")]
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr[-2000:]
    assert message in lines[0], lines[0]
    return lines[0]
