"""Run outputs: metrics.json, TUM trajectories, tracking.png (and features.png), replay.html, run.mcap;
written atomically.

Everything is first written into a staging folder beside the output folder and
moved in only when the whole set is ready, so a failed or interrupted run never
leaves an output folder with a mixture of old and new results.
"""

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ts_drake.report import strict_json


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


def hold_output_folder(out_dir):
    """The folder's lock for this run (folder_lock.py; OutputError if a run or a bench holds it), then the
    staging folders of writers that were killed while they wrote (a live one would hold the lock) removed.
    Returns (the lock's file descriptor, whether this run made the lock file)."""
    from ts_drake.folder_lock import LOCK_NAME, FolderInUse, lock_folder

    out_dir = Path(out_dir)
    made = not (out_dir / LOCK_NAME).exists()  # a bench's folder keeps its own lock file
    try:
        fd = lock_folder(out_dir, "run")
    except FolderInUse as e:
        raise OutputError(f"output folder {out_dir} is in use by {e.holder}: wait for it to end, or choose another "
                          "--out") from None
    for stale in out_dir.glob(".staging-*"):
        shutil.rmtree(stale, ignore_errors=True)
    return fd, made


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
    files are left alone); returns the names written. OutputError (one line naming the file) if one cannot be
    written (a full disk, a file-size limit): the folder then keeps what it held."""
    out_dir = Path(out_dir)
    try:
        staging = Path(tempfile.mkdtemp(prefix=".staging-", dir=out_dir))
    except OSError as e:
        raise OutputError(f"cannot write into output folder {out_dir} ({e.strerror or e})") from None
    name = None
    try:
        for name, write in _run_files(result, scenario_yaml, plots):
            write(staging / name)
        name = None
        written = sorted(item.name for item in staging.iterdir())
        for name in written:
            os.replace(staging / name, out_dir / name)
        for name in set(RUN_OUTPUTS) - set(written):
            (out_dir / name).unlink(missing_ok=True)  # an earlier run's, which this one does not replace
    except OSError as e:
        what = f"{name} into " if name else ""
        raise OutputError(f"cannot write {what}output folder {out_dir} ({e.strerror or e}); it keeps the files "
                          "it held") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return written


def _run_files(result, scenario_yaml, plots):
    """(name, write(path)) of each output of the run, in the order they are written."""
    def text(content):
        return lambda path: path.write_text(content)

    trajectory = result.trajectory
    yield "metrics.json", text(strict_json.dumps(result.metrics, indent=2) + "\n")
    yield "scenario.yaml", text(scenario_yaml)
    yield "desired.tum", text(tum_lines(trajectory.times, trajectory.poses))
    yield "actual.tum", text(tum_lines(result.times, result.actual))
    if result.estimate is not None:
        yield "estimate.tum", text(tum_lines(result.times, result.estimate))
    if plots:
        from ts_drake.report.plots import plot_tracking

        yield "tracking.png", lambda path: plot_tracking(result, path)
        if result.log.loop.method.controller == "servo":
            from ts_drake.report.servo_plots import plot_features

            yield "features.png", lambda path: plot_features(result, path)
    if result.replay_html is not None:
        yield "replay.html", text(result.replay_html)
    if result.log.recording is not None:
        from ts_drake.report.mcap_log import write_mcap

        yield "run.mcap", lambda path: write_mcap(result.log, result.log.recording, path)
