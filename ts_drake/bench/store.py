"""The results folder of a bench run.

    DIR/bench.json         what the folder holds results of (the scenario text, render engine and suite);
                           checked on --resume
    DIR/trials/KEY.json    one record per trial: the trial, its status and its metrics row
    DIR/paths/KEY.npz      the trial's true and desired path at 10 Hz
    DIR/logs/KEY.log       the worker's stderr (kept for crashed trials)
    DIR/mcap/KEY.mcap      the trial's MCAP log, only when the scenario text asks for outputs.mcap
    DIR/runs.json          each invocation's command and wall time
    DIR/results.csv        one row per trial, every metric; rewritten from the records after each trial

Every file is written to a temporary name and renamed, so an interrupted run
never leaves a half-written record, and records of other trials are never touched.
"""

import csv
import io
import json
import os
import zipfile
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ts_drake import atomic_file
from ts_drake.bench.trials import Trial
from ts_drake.folder_lock import FolderInUse, lock_folder

# Record statuses: "done" ran to its end or to a failure the simulation detected (a result);
# "crashed" and "interrupted" are kept with their reason, and --resume runs them again.
DONE, CRASHED, INTERRUPTED = "done", "crashed", "interrupted"

# results.csv's leading columns; any other metric follows in sorted order.
LEADING = ("trajectory", "method", "trial", "seed", "status", "failed", "failure_reason", "ale_cm", "te_cm",
           "acs", "ance", "length_m", "sim_time_s", "wall_time_s")


# The labels every record's row has, and their types.
ROW_LABELS = {"trajectory": str, "method": str, "trial": int}

# Trial fields a record made before they existed leaves out, at the value they had then.
TRIAL_DEFAULTS = {"scenario_text": "", "condition": ""}


class BenchError(Exception):
    """A user-facing error about the results folder: one line, exit status 2."""


def write_atomic(path: Path, data: bytes | str):
    """Writes `path` whole or not at all (atomic_file.write_atomic); BenchError naming it if it cannot be written
    (a full disk, a file-size limit), with the file as it was."""
    try:
        atomic_file.write_atomic(path, data)
    except OSError as e:
        raise BenchError(f"cannot write {path} ({e.strerror or e}): it is left as it was") from None


def _manifest_renderer(manifest: Path, scenario_text: str):
    """The render engine of a folder's trials: bench.json's (None: they render nothing), or for a folder made
    before bench.json recorded it, the one its scenario text names, else 'vtk' (the default until
    2026-12-24)."""
    import yaml

    held = json.loads(manifest.read_text())
    if "renderer" in held:
        return held["renderer"]  # None: its trials render nothing
    try:
        camera = (yaml.safe_load(scenario_text) or {}).get("camera") or {}
    except (yaml.YAMLError, AttributeError):
        camera = {}
    return camera.get("renderer", "vtk") if isinstance(camera, dict) else "vtk"


def record_cpu(record):
    """The processor class a trial record ran on (its worker's), "" where it names none."""
    worker = record.get("worker")
    return (worker.get("cpu") or "") if isinstance(worker, dict) else ""


def is_commit(checkout):
    """Whether provenance.commit()'s answer names a commit, not a checkout with uncommitted changes or none."""
    return not checkout.endswith("-dirty") and checkout != "unknown"


class ResultStore:
    def __init__(self, out_dir: Path):
        self.dir = Path(out_dir)
        self.trials_dir, self.paths_dir, self.logs_dir = (self.dir / n for n in ("trials", "paths", "logs"))

    def open(self, scenario_text: str, resume: bool, renderer: str | None = None, suite: str | None = None,
             trials=()):
        """Prepares the folder and takes its lock (one driver per folder); refuses to mix results of another
        scenario text, render engine (`renderer`: the trials' camera.renderer), --suite or trial configuration
        (a done record of one of `trials` must be of that very trial), or to overwrite without --resume. A
        refusal creates and changes nothing."""
        manifest = self.dir / "bench.json"
        if self.dir.exists() and not self.dir.is_dir():
            raise BenchError(f"--out {self.dir} is a file, not a folder")
        if manifest.exists():
            self._check_manifest(manifest, scenario_text, resume, renderer, suite)
            self._check_records(trials)
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise BenchError(f"cannot create --out {self.dir} ({e.strerror})") from None
        self._lock()
        if manifest.exists():  # again, under the lock: another driver may have made it meanwhile
            self._check_manifest(manifest, scenario_text, resume, renderer, suite)
            self._check_records(trials)
        try:
            for d in (self.trials_dir, self.paths_dir, self.logs_dir):
                d.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise BenchError(f"cannot create --out {self.dir} ({e.strerror})") from None
        if not manifest.exists():
            write_atomic(manifest, json.dumps({"scenario_text": scenario_text, "renderer": renderer,
                                               **({"suite": suite} if suite else {})}) + "\n")

    def _check_manifest(self, manifest, scenario_text, resume, renderer, suite):
        try:
            held = json.loads(manifest.read_text())
            held_text = held["scenario_text"]
        except (ValueError, KeyError, TypeError, UnicodeDecodeError) as e:
            raise BenchError(f"{manifest} is unreadable ({type(e).__name__}): it records the folder's "
                             "--scenario-text; restore it, or choose another --out") from None
        if not resume:
            raise BenchError(f"--out {self.dir} already holds bench results: pass --resume to add to them, "
                             "or choose another --out")
        if held_text != scenario_text:
            raise BenchError(f"--out {self.dir} holds results for --scenario-text {held_text!r}, not "
                             f"{scenario_text!r}: choose another --out")
        rendered = _manifest_renderer(manifest, held_text)
        if None not in (renderer, rendered) and rendered != renderer:
            raise BenchError(f"--out {self.dir} holds trials rendered by camera.renderer '{rendered}', and "
                             f"these would be rendered by '{renderer}' (the default since 2026-12-24 is "
                             "'moderngl'): choose another --out")
        if suite and held.get("suite", suite) != suite:  # a folder made before bench.json named its suite: any
            raise BenchError(f"--out {self.dir} holds results of --suite {held['suite']}, not --suite {suite}: "
                             "choose another --out")

    def suite(self):
        """The suite bench.json names, or None (a folder made before it named its suite, or no bench.json)."""
        try:
            return json.loads((self.dir / "bench.json").read_text()).get("suite")
        except (OSError, ValueError, AttributeError):
            return None

    def open_existing(self):
        """Takes the lock of a folder that already holds bench results (to rewrite its report from them)."""
        if not (self.dir / "bench.json").is_file():
            raise BenchError(f"--out {self.dir} holds no bench results (no bench.json)")
        self._lock()

    def _lock(self):
        """The folder's lock (folder_lock.py), held while this process lives; BenchError naming the holder if
        taken."""
        try:
            self._lock_fd = lock_folder(self.dir, "bench driver")  # closed, and so released, when the process ends
        except FolderInUse as e:
            raise BenchError(f"--out {self.dir} is in use by {e.holder}: wait for it to end, or choose another "
                             "--out") from None

    def records(self):
        """{key: record} of every readable trial record in the folder; `broken` lists the others as
        (file, reason): their trials count as not done, and the next run rewrites them."""
        out, self.broken = {}, []
        for path in sorted(self.trials_dir.glob("*.json")):
            try:
                record = json.loads(path.read_text())
                if not (isinstance(record, dict) and record.get("status") in (DONE, CRASHED, INTERRUPTED)
                        and isinstance(record.get("row"), dict)):
                    raise ValueError("no status and row")
                if not all(isinstance(record["row"].get(k), t) for k, t in ROW_LABELS.items()):
                    raise ValueError(f"its row lacks one of {', '.join(ROW_LABELS)}")
            except (ValueError, UnicodeDecodeError) as e:
                self.broken.append((path, str(e).splitlines()[0][:80] or type(e).__name__))
                continue
            out[path.stem] = record
        return out

    def _check_records(self, trials):
        """BenchError naming the first done record of one of `trials` that holds another trial (method,
        template, seed, scenario text or condition)."""
        records = self.records() if self.trials_dir.is_dir() else {}
        for trial in trials:
            record = records.get(trial.key)
            if record is None or record["status"] != DONE or "trial" not in record:
                continue
            expected = json.loads(json.dumps(asdict(trial)))
            held = {**TRIAL_DEFAULTS, **record["trial"]} if isinstance(record["trial"], dict) else record["trial"]
            if held != expected:
                raise BenchError(f"{self.trials_dir / (trial.key + '.json')} is a trial of {json.dumps(held)}, and "
                                 f"this run's {trial.key} is {json.dumps(expected)}: the folder mixes "
                                 "configurations; move the record away, or choose another --out")

    def take_from(self, other: "ResultStore", trials, commit: str, cpu: str):
        """Copies from `other` the done records (and driven paths) of those `trials` not done here whose record
        holds that very trial, run at `commit` on the processor class `cpu`: the records this run would write
        (a run is the same bits on one processor class and commit). Nothing is taken for a checkout with
        uncommitted changes. Returns how many were taken."""
        if not is_commit(commit) or not other.trials_dir.is_dir():
            return 0
        held, done, taken = other.records(), self.finished(), 0
        for trial in trials:
            record = held.get(trial.key)
            if trial.key in done or record is None or record["status"] != DONE or "trial" not in record:
                continue
            same_trial = {**TRIAL_DEFAULTS, **record["trial"]} == json.loads(json.dumps(asdict(trial)))
            if not (same_trial and record["row"].get("commit") == commit and record_cpu(record) == cpu):
                continue
            path = other.paths_dir / f"{trial.key}.npz"
            if not path.is_file() and (self.paths_dir / path.name).is_file():
                continue  # a path here from an attempt of its own, which a copy without one would leave stale
            if path.is_file():
                write_atomic(self.paths_dir / path.name, path.read_bytes())
            write_atomic(self.trials_dir / f"{trial.key}.json", json.dumps(record, indent=1) + "\n")
            taken += 1
        return taken

    def set_aside_mixed(self, trials, cpu: str):
        """For each (template, seed) whose done records of `trials` ran on more than one processor class, moves
        those not run on `cpu` to trials/other_processor/ (kept, not lost), with their driven path, log and
        MCAP log beside them, so that they run again here and every pair of that (template, seed) is of one
        class. Returns how many were moved."""
        records = self.records()
        groups = {}
        for trial in trials:
            record = records.get(trial.key)
            if record is not None and record["status"] == DONE:
                groups.setdefault((trial.trajectory, trial.seed), []).append((trial.key, record_cpu(record)))
        aside = self.trials_dir / "other_processor"
        moved = 0
        for members in groups.values():
            if len({c for _, c in members}) < 2:
                continue
            for key, c in members:
                if c != cpu:
                    aside.mkdir(exist_ok=True)
                    stem, n = key, 1
                    while (aside / f"{stem}.json").exists():  # set aside before: both kept
                        stem, n = f"{key}.{n}", n + 1
                    for source, suffix in ((self.paths_dir, ".npz"), (self.logs_dir, ".log"),
                                           (self.dir / "mcap", ".mcap"), (self.trials_dir, ".json")):
                        if (source / f"{key}{suffix}").is_file():  # the record last: a cut leaves it in place
                            os.replace(source / f"{key}{suffix}", aside / f"{stem}{suffix}")
                    moved += 1
        return moved

    def finished(self):
        return {k for k, r in self.records().items() if r["status"] == DONE}

    def record(self, trial: Trial, status: str, row: dict, path: dict | None = None, worker: dict | None = None,
               mcap: bytes | None = None):
        if mcap is not None:
            (self.dir / "mcap").mkdir(exist_ok=True)
            write_atomic(self.dir / "mcap" / f"{trial.key}.mcap", mcap)
        if path is not None:
            buffer = io.BytesIO()
            np.savez_compressed(buffer, **path)
            write_atomic(self.paths_dir / f"{trial.key}.npz", buffer.getvalue())
        # The labels are those of the run's own metrics (what actually ran), the trial's when it has none
        # (a crash); trial k is meant to run with seed k.
        labels = {"trajectory": trial.trajectory, "method": trial.method, "seed": trial.seed,
                  **({"condition": trial.condition} if trial.condition else {})}
        record = {"trial": asdict(trial), "status": status,
                  "row": {**labels, **row, "trial": trial.seed, "status": status}}
        if worker is not None:
            record["worker"] = worker  # where it ran: node id, processor and the code's path there
        write_atomic(self.trials_dir / f"{trial.key}.json", json.dumps(record, indent=1) + "\n")

    def failed_row(self, trial: Trial, status: str, reason: str):
        self.record(trial, status, {"failed": True, "failure_reason": reason})

    def runs(self):
        """The invocations logged in DIR/runs.json ([] when it is missing or unreadable)."""
        try:
            runs = json.loads((self.dir / "runs.json").read_text())
        except (OSError, ValueError, UnicodeDecodeError):
            return []
        return [r for r in runs if isinstance(r, dict) and "command" in r] if isinstance(runs, list) else []

    def log_run(self, command_line, started, elapsed_s, trials, jobs, ended=True):
        """Logs this invocation in DIR/runs.json (its command, for the reports; its wall time, for the protocol's).
        Called when it starts, as each trial ends and when it ends, it rewrites its own entry (the one with its
        `started`), so a run killed without a chance to clean up (SIGKILL, the machine going away) is still
        logged, with its wall time up to its last trial and `ended` false."""
        runs_file = self.dir / "runs.json"
        try:
            runs = json.loads(runs_file.read_text()) if runs_file.exists() else []
        except (ValueError, UnicodeDecodeError):
            aside = runs_file.with_name(f"runs.unreadable-{int(started)}.json")
            os.replace(runs_file, aside)  # kept as it was, beside the new log
            runs = []
        entry = {"command": command_line, "started": started, "elapsed_s": elapsed_s, "trials": trials,
                 "jobs": jobs, "ended": ended}
        mine = [i for i, r in enumerate(runs) if isinstance(r, dict) and r.get("started") == started
                and r.get("command") == command_line]
        if mine:
            runs[mine[0]] = entry
        else:
            runs.append(entry)
        write_atomic(runs_file, json.dumps(runs, indent=1) + "\n")

    def path(self, key):
        """The recorded path of a trial: {"t", "actual", "desired"}, or None."""
        file = self.paths_dir / f"{key}.npz"
        if not file.exists():
            return None
        try:
            with np.load(file) as data:
                return {k: data[k] for k in data.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile):
            return None  # unreadable: the plots leave this trial's path out

    def rows(self):
        """Every recorded trial's row, in protocol order (template, method, trial)."""
        from ts_drake.trajectory.templates import TEMPLATES

        order = list(TEMPLATES)
        # The processor joins the row (results.csv's `cpu`): a trial that renders gives another run on another.
        rows = [{**r["row"], **({"cpu": cpu} if (cpu := record_cpu(r)) else {})} for r in self.records().values()]
        return sorted(rows, key=lambda r: (order.index(r["trajectory"]) if r["trajectory"] in order else 99,
                                           r["method"], r["trial"]))

    def write_csv(self, header=()):
        """results.csv: `# ` header lines (command, commit, machine), then one row per recorded trial."""
        rows = self.rows()
        keys = sorted({k for r in rows for k in r} - set(LEADING))
        buffer = io.StringIO()
        buffer.writelines(f"# {h}\n" for h in header)
        writer = csv.DictWriter(buffer, [*LEADING, *keys], extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        write_atomic(self.dir / "results.csv", buffer.getvalue())


def read_csv(path: Path):
    """results.csv back as typed rows (numbers as float, failed as bool, empty as None)."""
    rows = []
    with open(path, newline="") as f:
        for raw in csv.DictReader(line for line in f if not line.startswith("#")):
            row = {}
            for k, v in raw.items():
                if v == "":
                    row[k] = None
                elif k == "failed":
                    row[k] = v == "True"
                elif k in ("trajectory", "method", "status", "failure_reason", "commit", "node", "cpu"):
                    row[k] = v
                else:
                    try:
                        row[k] = float(v)
                    except ValueError:
                        row[k] = v
            rows.append(row)
    return rows
