"""`ts-drake bench`: runs the protocol's trials that are not yet done, then writes the report."""

import json
import signal
import sys
import threading
import time
from pathlib import Path

from tqdm import tqdm

from ts_drake.bench.config import RUN_OPTIONS, BenchConfig
from ts_drake.bench.executors import connect_ray, run_local, run_ray
from ts_drake.bench.store import DONE, BenchError, ResultStore, is_commit
from ts_drake.bench.suites import SUITES, write_report
from ts_drake.ending import ENDING_SIGNALS, Ended, end_if_received

# Fields every trial sets from its own labels; --scenario-text may not set them.
BENCH_FIELDS = {"method": "--methods", "random_seed": "--trials and --first-trial", "trajectory.name": "--templates"}
# The gains --suite fair sets from its gain choice.
FAIR_GAIN_FIELDS = ("servo.gain", "pose_controller.k_y", "pose_controller.k_theta")


def _check(args: BenchConfig):
    from ts_drake import yaml_schema
    from ts_drake.methods import METHODS
    from ts_drake.scenario import Scenario
    from ts_drake.trajectory.templates import TEMPLATES

    if args.suite not in SUITES:
        raise BenchError(f"--suite: unknown suite '{args.suite}' (accepted: {', '.join(SUITES)})")
    suite = SUITES[args.suite]
    for option, names in (("--methods", args.methods), ("--templates", args.templates),
                          ("--conditions", args.conditions)):
        twice = sorted({n for n in names or () if list(names).count(n) > 1})
        if twice:  # two trials of one name would share one record
            raise BenchError(f"{option}: {', '.join(twice)} given more than once")
    for m in args.methods or ():
        if m not in METHODS:
            raise BenchError(f"--methods: unknown method '{m}' (accepted: {', '.join(METHODS)})")
    for n in args.templates or ():
        if n not in TEMPLATES:
            raise BenchError(f"--templates: unknown template '{n}' (accepted: {', '.join(TEMPLATES)})")
        if n not in suite.templates:
            raise BenchError(f"--templates: {n} is not in --suite {args.suite} (its templates: "
                             f"{', '.join(suite.templates)}; --suite all has every template)")
    if args.conditions:
        if not suite.conditions:
            with_conditions = [s.name for s in SUITES.values() if s.conditions]
            raise BenchError(f"--conditions: --suite {args.suite} has no conditions (the suites with conditions: "
                             f"{', '.join(with_conditions)})")
        names = suite.conditions
        for c in args.conditions:
            if c not in names:
                raise BenchError(f"--conditions: unknown condition '{c}' of --suite {args.suite} "
                                 f"(accepted: {', '.join(names)})")
    if args.gains_from is not None and args.suite != "fair":
        raise BenchError(f"--gains-from is for --suite fair (the gains it runs); --suite {args.suite} would "
                         "ignore it")
    if args.reuse_from is not None:
        if not (Path(args.reuse_from) / "bench.json").is_file():
            raise BenchError(f"--reuse-from {args.reuse_from} holds no bench results (no bench.json)")
        if Path(args.reuse_from).resolve() == Path(args.out).resolve():
            raise BenchError("--reuse-from is --out itself: name the folder to take trials from")
    if args.rerun_mixed and not args.resume:
        raise BenchError("--rerun-mixed is for --resume: it runs again trials a folder already holds")
    if args.executor == "local" and args.ray_address is not None:
        raise BenchError("--ray-address is for --executor ray; the local executor would ignore it")
    if args.trials < 1:
        raise BenchError(f"--trials must be at least 1, got {args.trials}")
    if not 0 <= args.first_trial < args.trials:
        raise BenchError(f"--first-trial must be in 0..{args.trials - 1} for --trials {args.trials} "
                         f"(got {args.first_trial})")
    if args.jobs is not None and args.jobs < 1:
        raise BenchError(f"--jobs must be >= 1 (got {args.jobs})")
    if args.scenario_text:
        try:
            fields = yaml_schema.check(yaml_schema.parse(args.scenario_text), Scenario)
        except yaml_schema.SchemaError as e:
            raise BenchError(f"--scenario-text: {e}") from None
        for name, option in BENCH_FIELDS.items():
            if name in fields:
                raise BenchError(f"--scenario-text may not set {name}: the bench sets it for each trial "
                                 f"(use {option})")
        gains = sorted(set(fields) & set(FAIR_GAIN_FIELDS))
        if args.suite == "fair" and gains:
            raise BenchError(f"--scenario-text may not set {gains[0]} with --suite fair: it runs the gains "
                             "--gains-from chose")
        # Its values are checked on each trial's scenario (_durations), not on the default one: a sensor
        # disturbance is valid for the trials' methods with an estimator, not for the default's `po`.


def resolved_paths(scenario_text):
    """The scenario text with a relative world path made absolute, against the folder the bench starts in:
    every trial, a resume from another folder and a worker on another node then read the same file (and
    a resume whose path resolves to another file is refused as another scenario text). Text that names no
    relative path is returned as it is."""
    from ts_drake import yaml_schema

    data = yaml_schema.parse(scenario_text) if scenario_text else None
    world = data.get("world") if isinstance(data, dict) else None
    if not (isinstance(world, str) and world.endswith(".sdf") and not Path(world).is_absolute()):
        return scenario_text

    def typed(value):  # YAML 1.1 reads 1e-4 as text; written back as JSON it must stay a number
        if isinstance(value, dict):
            return {k: typed(v) for k, v in value.items()}
        if isinstance(value, list):
            return [typed(v) for v in value]
        return float(value) if isinstance(value, str) and yaml_schema.is_number(value) else value

    return json.dumps(typed({**data, "world": str(Path(world).resolve())}))


def suite_trials(config: BenchConfig):
    """The trials of the suite the configuration asks for."""
    return SUITES[config.suite].trials(config)


def _durations(trials):
    """Each trial's simulated duration [s], the progress bar's unit of work; making every trial's scenario
    checks it before anything is written (ScenarioError names the field)."""
    from ts_drake.bench.trials import trial_scenario
    from ts_drake.trajectory.desired import make_trajectory

    return {t.key: make_trajectory(trial_scenario(t).trajectory).duration for t in trials}


def _check_report_only(args: BenchConfig):
    given = [name for name, default in RUN_OPTIONS.items() if getattr(args, name) != default]
    if given:
        raise BenchError(f"--report-only runs nothing and rewrites --out's report from its records: "
                         f"{', '.join('--' + n.replace('_', '-') for n in given)} would be ignored; leave "
                         f"{'it' if len(given) == 1 else 'them'} out")


def rewrite_report(args: BenchConfig, command_line):
    """--report-only: results.csv and the report of args.out from its trial records, by this code; runs nothing."""
    from ts_drake.bench.provenance import rewritten_provenance

    store = ResultStore(args.out)
    store.open_existing()
    commits = list(dict.fromkeys(str(r["commit"]) for r in store.rows() if r.get("commit")))
    header = rewritten_provenance(command_line, [run["command"] for run in store.runs()], commits)
    store.write_csv(header)
    files = write_report(store, command_line, header)
    print(f"bench: wrote results.csv, {', '.join(str(Path(f).relative_to(store.dir)) for f in files)} in "
          f"{store.dir}", file=sys.stderr)
    return 0


def renderer_of(trials):
    """The render engine of the first trial that renders (bench.json records it: one for a folder), or None."""
    from ts_drake.bench.trials import trial_scenario
    from ts_drake.scenario import uses_camera

    for trial in trials:
        scenario = trial_scenario(trial)
        if uses_camera(scenario):
            return scenario.camera.renderer
    return None


def bench(args: BenchConfig, command_line):
    """Runs what is missing in args.out and writes its report; returns the number of trials not done."""
    import dataclasses

    from ts_drake.bench.provenance import commit, cpu_model, provenance

    if args.report_only:
        _check_report_only(args)
        return rewrite_report(args, command_line)

    _check(args)
    args = dataclasses.replace(args, scenario_text=resolved_paths(args.scenario_text))
    trials = suite_trials(args)
    durations = _durations(trials)
    end_if_received()  # before anything is written
    if args.executor == "ray":
        connect_ray(args.ray_address)  # before anything is written: a cluster that does not answer changes nothing
    header, checkout = provenance(command_line), commit()
    store = ResultStore(args.out)
    store.open(args.scenario_text, args.resume, renderer_of(trials), args.suite, trials)
    if args.reuse_from is not None:
        taken = store.take_from(ResultStore(args.reuse_from), trials, checkout, cpu_model())
        why = "" if is_commit(checkout) else " (this checkout is no commit: with uncommitted changes every trial runs)"
        print(f"bench: took {taken} trials from {args.reuse_from} (the same trials, run at {checkout} on this "
              f"processor class){why}", file=sys.stderr)
    if args.rerun_mixed:
        moved = store.set_aside_mixed(trials, cpu_model())
        print(f"bench: {moved} trials of a (template, seed) that ran on two processor classes set aside in "
              f"{store.trials_dir / 'other_processor'}, to run again here ({cpu_model()})", file=sys.stderr)
    done = store.finished()
    for path, reason in store.broken:
        print(f"bench: {path.relative_to(store.dir)} is unreadable ({reason}): its trial runs again", file=sys.stderr)
    todo = [t for t in trials if t.key not in done]
    jobs = args.jobs or (2 if args.executor == "local" else "all")
    print(f"bench: {len(trials)} trials, {len(trials) - len(todo)} already done, {len(todo)} to run "
          f"({args.executor}, {jobs} at a time) -> {store.dir}", file=sys.stderr)
    bar = tqdm(total=sum(durations[t.key] for t in todo), unit="sim s", desc="bench", dynamic_ncols=True,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} sim s [{elapsed}<{remaining}] "
                          "{postfix}")
    failures = []
    started = time.time()
    store.log_run(command_line, started, 0.0, len(todo), jobs, ended=False)

    def on_end(trial, status, value):
        if status == DONE:
            store.record(trial, status, {**value["row"], "commit": checkout}, value["path"], value.get("worker"),
                         value.get("mcap"))
            if value["row"]["failed"]:
                failures.append(f"{trial.key}: {value['row']['failure_reason']}")
        else:
            store.failed_row(trial, status, value)
            failures.append(f"{trial.key}: {status}: {value}")
        store.write_csv(header)
        bar.update(durations[trial.key])
        bar.set_postfix_str(f"{trial.key} {status}, {len(failures)} failed")
        store.log_run(command_line, started, time.time() - started, len(todo), jobs, ended=False)

    # Ctrl-C and SIGTERM only ask the executor to stop; it does so between polls (see executors.py).
    stop, signals = threading.Event(), []

    def ask_to_stop(signum, frame):
        signals.append(signum)
        stop.set()

    previous = {sig: signal.signal(sig, ask_to_stop) for sig in ENDING_SIGNALS}
    try:
        if args.executor == "ray":
            run_ray(todo, args.jobs, args.ray_address, on_end, stop)
        else:
            run_local(todo, args.jobs or 2, store.logs_dir, on_end, stop)
    except KeyboardInterrupt:
        if signals and signals[0] != signal.SIGINT:
            raise Ended(signals[0]) from None  # the exit status names the signal that stopped it
        raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        bar.close()
        store.write_csv(header)
        store.log_run(command_line, started, time.time() - started, len(todo), jobs)
    for line in failures:
        print(f"bench: failed {line}", file=sys.stderr)
    files = write_report(store, command_line)
    print(f"bench: wrote {', '.join(str(Path(f).relative_to(store.dir)) for f in files)} in {store.dir}",
          file=sys.stderr)
    finished = store.finished()
    return sum(t.key not in finished for t in todo)
