"""Results that cannot lie: a run that sees nothing fails, a bench row says what ran, and hostile input ends in
a one-line error (exit 2), never a traceback, a hang or a crash. One test (at least) per defect found by trying
inputs as a new user would; docs/testing.md has the battery."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NO_OUTPUT = "outputs: {replay: false, plots: false, mcap: false}"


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


# A blind run: the loss timers excuse a blackout's time so that a method may recover once the light is back;
# a blackout to the end of the run leaves it no chance, and the run is judged by its whole loss.
@pytest.mark.parametrize("method, blackout, reason", [
    ("vs_plus", "[0, 1e9]", "lost the features: fewer than 2 matched for the last 13.00 s of the run"),
    ("slam", "[0, 1e9]", "no tracked pose for the last 13.00 s of the run (it never initialised its map)"),
    ("slam", "[1.5, 1e9]", "the SLAM had no tracked pose for the last 11."),
    ("ts", "[1.5, 1e9]", "for the last "),
])
def test_a_run_blind_to_its_end_fails_exit_3(tmp_path, method, blackout, reason):
    out = tmp_path / "out"
    done = cli("run", "--quiet", "--scenario-text", f"{{method: {method}, trajectory: {{name: SS}}, camera: "
               f"{{width: 160, height: 120}}, disturbances: {{blackouts: [{blackout}]}}, {NO_OUTPUT}}}",
               "--out", str(out))
    assert done.returncode == 3 and "FAILED" in done.stdout, (done.returncode, done.stdout, done.stderr[-2000:])
    m = json.loads((out / "metrics.json").read_text())
    assert m["failed"] and reason in m["failure_reason"], m["failure_reason"]
    assert "which ended before it could recover from the blackout" in m["failure_reason"]
