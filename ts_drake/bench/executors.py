"""Where the trials run: local worker processes, or Ray tasks.

Both executors call `on_end(trial, status, value)` once per trial as it ends, in the
driver's process: value is the worker's result for "done", else the reason.
Both stop when `stop` (a threading.Event, set by the driver's SIGINT/SIGTERM
handler) is set: they check it between polls, so a signal never lands in the
middle of recording a trial.
"""

import json
import os
import pickle
import signal
import socket
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

from ts_drake.bench.store import CRASHED, DONE, INTERRUPTED, BenchError
from ts_drake.child_process import die_with_parent

POLL_S = 0.2


def _last_line(log: Path):
    lines = [line for line in log.read_text(errors="replace").splitlines() if line.strip()] if log.exists() else []
    return lines[-1].strip()[:300] if lines else "no output"


def run_local(trials, jobs, work_dir: Path, on_end, stop):
    """Runs each trial as `python -m ts_drake.bench.worker`, `jobs` at a time; its result and log go to
    `work_dir`, named by the trial's key.

    When `stop` is set the running workers are killed and recorded as interrupted, the
    others stay unrecorded, and KeyboardInterrupt is raised.
    """
    pending, running = list(trials), {}
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    try:
        while pending or running:
            while pending and len(running) < jobs:
                trial = pending.pop(0)
                result = work_dir / f"{trial.key}.pkl"
                result.unlink(missing_ok=True)
                log = open(work_dir / f"{trial.key}.log", "w")
                proc = subprocess.Popen([sys.executable, "-m", "ts_drake.bench.worker", json.dumps(asdict(trial)),
                                         str(result)], stdout=log, stderr=subprocess.STDOUT, env=env,
                                        preexec_fn=die_with_parent(signal.SIGKILL, ignore_sigint=True))
                running[proc] = (trial, result, log)
            if stop.wait(POLL_S):
                raise KeyboardInterrupt
            for proc in [p for p in running if p.poll() is not None]:
                trial, result, log = running.pop(proc)
                log.close()
                if proc.returncode == 0 and result.exists():
                    with open(result, "rb") as f:
                        value = pickle.load(f)
                    result.unlink()
                    Path(log.name).unlink()  # a finished trial's log is of no further use
                    on_end(trial, DONE, value)
                else:
                    code = proc.returncode
                    how = f"killed by signal {-code}" if code < 0 else f"exit status {code}"
                    on_end(trial, CRASHED, f"worker crashed ({how}): {_last_line(Path(log.name))}")
    except KeyboardInterrupt:
        for proc, (trial, _, log) in running.items():
            proc.kill()
            proc.wait()
            log.close()
            on_end(trial, INTERRUPTED, "interrupted before it ended")
        raise


RAY_CONNECT_TIMEOUT_S = 10.0


def check_ray_address(address):
    """BenchError unless Ray is installed and `address` (None: a local instance; "auto"; or HOST:PORT of a
    cluster's head) can be reached, within RAY_CONNECT_TIMEOUT_S."""
    try:
        import ray  # noqa: F401
    except ImportError:
        raise BenchError("--executor ray needs Ray: pip install 'ts-drake[ray]'") from None
    if address in (None, "auto", "local"):
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise BenchError(f"--ray-address must be HOST:PORT (or auto), got {address[:80]!r}")
    try:
        socket.create_connection((host, int(port)), timeout=RAY_CONNECT_TIMEOUT_S).close()
    except OSError as e:
        raise BenchError(f"--ray-address {address}: no Ray cluster answers there "
                         f"({e.strerror or type(e).__name__})") from None


REPOSITORY = Path(__file__).resolve().parents[2]
# What the workers need of the repository is the package, models/ and diagrams/; the rest stays here.
SHIPPED_EXCLUDES = [".venv", ".git", "out", "runs", "build", "docs", "tests", "**/__pycache__", "*.egg-info",
                    ".pytest_cache", ".ci"]


def code_runtime_env():
    """Ray's runtime environment that ships this checkout to every node (`working_dir`): the nodes need
    the Python dependencies only, not the code at the same path."""
    return {"working_dir": str(REPOSITORY), "excludes": SHIPPED_EXCLUDES}


def connect_ray(address):
    """Connects this process to Ray at `address` (None: a local instance), unless it is connected; returns
    whether it connected here. BenchError if Ray cannot connect: the bench connects before it writes anything,
    so a refusal leaves no folder behind."""
    check_ray_address(address)
    import ray

    if ray.is_initialized():
        return False
    try:
        ray.init(address=address, include_dashboard=False, log_to_driver=False, runtime_env=code_runtime_env())
    except Exception as e:  # Ray raises many kinds (ConnectionError, RuntimeError, ValueError, ...)
        reason = str(e).strip().splitlines()[0][:200] if str(e).strip() else type(e).__name__
        raise BenchError(f"--ray-address {address}: Ray could not connect ({reason})") from None
    return True


def run_ray(trials, jobs, address, on_end, stop):
    """Runs each trial as a Ray task on the cluster at `address` (None: a local Ray instance).

    Each task gets a fresh worker process (max_calls=1), for the same reason as the local
    workers; `jobs` caps the tasks in flight (None: as many as the cluster has CPUs). The code is
    shipped with the job (code_runtime_env).
    """
    import ray

    from ts_drake.bench.worker import execute

    started_here = connect_ray(address)
    task = ray.remote(num_cpus=1, max_calls=1)(execute)
    pending, running = list(trials), {}
    limit = jobs or max(1, int(ray.cluster_resources().get("CPU", 1)))
    try:
        while pending or running:
            while pending and len(running) < limit:
                trial = pending.pop(0)
                running[task.remote(trial)] = trial
            if stop.is_set():
                raise KeyboardInterrupt
            ready, _ = ray.wait(list(running), num_returns=1, timeout=POLL_S)
            for ref in ready:
                trial = running.pop(ref)
                try:
                    on_end(trial, DONE, ray.get(ref))
                except ray.exceptions.RayError as e:
                    reason = str(e).strip().splitlines()[-1][:300] if str(e).strip() else type(e).__name__
                    on_end(trial, CRASHED, f"Ray task failed: {reason}")
    except KeyboardInterrupt:
        for ref, trial in running.items():
            ray.cancel(ref, force=True)
            on_end(trial, INTERRUPTED, "interrupted before it ended")
        raise
    finally:
        if started_here:
            ray.shutdown()

