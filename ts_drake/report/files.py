"""Run outputs: metrics.json, TUM trajectories, tracking.png (and features.png), replay.html, run.mcap;
written atomically.

Everything is first written into a staging folder beside the output folder and
moved in only when the whole set is ready, so a failed or interrupted run never
leaves an output folder with a mixture of old and new results.
"""

import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np


class OutputError(OSError):
    """The output folder cannot be written; the message is one line."""


def check_writable(out_dir):
    """Creates `out_dir` if needed and proves it is writable, before any simulation time is spent."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output folder {out_dir} is a file, not a folder")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out_dir, prefix=".write-test-"):
            pass
    except OSError as e:
        raise OutputError(f"output folder {out_dir} is not writable ({e.strerror or e})") from None


def tum_lines(times, poses, z=0.0):
    """TUM trajectory lines: 'timestamp tx ty tz qx qy qz qw' (planar pose, yaw about z)."""
    half = 0.5 * np.asarray(poses)[:, 2]
    rows = [f"{t:.6f} {x:.6f} {y:.6f} {z:.6f} 0.000000 0.000000 {np.sin(h):.9f} {np.cos(h):.9f}"
            for t, (x, y, _), h in zip(times, poses, half)]
    return "\n".join(rows) + "\n"


def read_tum(path):
    """(times, poses N x 3) from a TUM file written by `tum_lines`."""
    data = np.loadtxt(path, ndmin=2)
    yaw = 2.0 * np.arctan2(data[:, 6], data[:, 7])
    return data[:, 0], np.column_stack([data[:, 1], data[:, 2], yaw])


# Every file a run may write; a new run into a folder removes the ones it does not write again.
RUN_OUTPUTS = ("metrics.json", "scenario.yaml", "desired.tum", "actual.tum", "estimate.tum", "tracking.png",
               "features.png", "replay.html", "run.mcap")


def write_run_outputs(out_dir, result, scenario_yaml, plots=True):
    """Writes every output of a run into `out_dir`, which then holds exactly this run's outputs (other
    files are left alone); returns the names written."""
    out_dir = Path(out_dir)
    staging = Path(tempfile.mkdtemp(prefix=".staging-", dir=out_dir))
    try:
        (staging / "metrics.json").write_text(json.dumps(result.metrics, indent=2) + "\n")
        (staging / "scenario.yaml").write_text(scenario_yaml)
        trajectory = result.trajectory
        (staging / "desired.tum").write_text(tum_lines(trajectory.times, trajectory.poses))
        (staging / "actual.tum").write_text(tum_lines(result.times, result.actual))
        if result.estimate is not None:
            (staging / "estimate.tum").write_text(tum_lines(result.times, result.estimate))
        if plots:
            from ts_drake.report.plots import plot_tracking
            plot_tracking(result, staging / "tracking.png")
            if result.log.loop.method.controller == "servo":
                from ts_drake.report.servo_plots import plot_features
                plot_features(result, staging / "features.png")
        if result.replay_html is not None:
            (staging / "replay.html").write_text(result.replay_html)
        if result.log.recording is not None:
            from ts_drake.report.mcap_log import write_mcap
            write_mcap(result.log, result.log.recording, staging / "run.mcap")
        written = sorted(item.name for item in staging.iterdir())
        for name in written:
            os.replace(staging / name, out_dir / name)
        for name in set(RUN_OUTPUTS) - set(written):
            (out_dir / name).unlink(missing_ok=True)  # an earlier run's, which this one does not replace
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return written
