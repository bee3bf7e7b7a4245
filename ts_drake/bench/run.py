"""`ts-drake bench`: runs the protocol's trials that are not yet done, then writes the report."""

import signal
import sys
import threading
import time
from pathlib import Path

from tqdm import tqdm

from ts_drake.bench.executors import run_local, run_ray
from ts_drake.bench.protocol import protocol_trials
from ts_drake.bench.store import DONE, BenchError, ResultStore


def _check(args):
    from ts_drake.methods import METHODS
    from ts_drake.scenario import layer_text, load_scenario
    from ts_drake.trajectory.templates import TEMPLATES

    for m in args.methods or ():
        if m not in METHODS:
            raise BenchError(f"--methods: unknown method '{m}' (accepted: {', '.join(METHODS)})")
    for n in args.templates or ():
        if n not in TEMPLATES:
            raise BenchError(f"--templates: unknown template '{n}' (accepted: {', '.join(TEMPLATES)})")
    if args.trials < 1 or not 0 <= args.first_trial < args.trials:
        raise BenchError(f"--trials must be >= 1 and --first-trial in 0..{args.trials - 1} "
                         f"(got {args.trials}, {args.first_trial})")
    if args.jobs is not None and args.jobs < 1:
        raise BenchError(f"--jobs must be >= 1 (got {args.jobs})")
    if args.scenario_text:
        layer_text(load_scenario(), args.scenario_text)  # raises ScenarioError with the field named


def _durations(trials):
    """Each trial's simulated duration [s], the progress bar's unit of work."""
    from ts_drake.bench.trials import trial_scenario
    from ts_drake.trajectory.desired import make_trajectory

    cache = {}
    for t in trials:
        if (t.trajectory, t.scenario_text) not in cache:
            cache[t.trajectory, t.scenario_text] = make_trajectory(trial_scenario(t).trajectory).duration
    return {t.key: cache[t.trajectory, t.scenario_text] for t in trials}


def bench(args, command_line):
    """Runs what is missing in args.out and writes its report; returns the number of trials not done."""
    from ts_drake.bench.provenance import commit, provenance

    _check(args)
    header, checkout = provenance(command_line), commit()
    store = ResultStore(args.out)
    store.open(args.scenario_text, args.resume)
    trials = protocol_trials(args.suite, args.methods, args.trials, args.first_trial, args.templates,
                             args.scenario_text)
    done = store.finished()
    todo = [t for t in trials if t.key not in done]
    jobs = args.jobs or (2 if args.executor == "local" else "all")
    print(f"bench: {len(trials)} trials, {len(trials) - len(todo)} already done, {len(todo)} to run "
          f"({args.executor}, {jobs} at a time) -> {store.dir}", file=sys.stderr)
    durations = _durations(todo)
    bar = tqdm(total=sum(durations.values()), unit="sim s", desc="bench", dynamic_ncols=True,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} sim s [{elapsed}<{remaining}] "
                          "{postfix}")
    failures = []

    def on_end(trial, status, value):
        if status == DONE:
            store.record(trial, status, {**value["row"], "commit": checkout}, value["path"])
            if value["row"]["failed"]:
                failures.append(f"{trial.key}: {value['row']['failure_reason']}")
        else:
            store.failed_row(trial, status, value)
            failures.append(f"{trial.key}: {status}: {value}")
        store.write_csv(header)
        bar.update(durations[trial.key])
        bar.set_postfix_str(f"{trial.key} {status}, {len(failures)} failed")

    # Ctrl-C and SIGTERM only ask the executor to stop; it does so between polls (see executors.py).
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda signum, frame: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    started = time.time()
    try:
        if args.executor == "ray":
            run_ray(todo, args.jobs, args.ray_address, on_end, stop)
        else:
            run_local(todo, args.jobs or 2, store.logs_dir, on_end, stop)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        bar.close()
        store.write_csv(header)
        store.log_run(command_line, started, time.time() - started, len(todo), jobs)
    for line in failures:
        print(f"bench: failed {line}", file=sys.stderr)
    from ts_drake.bench.report import write_report  # imported late: a long run uses the report code of its end

    files = write_report(store, command_line)
    print(f"bench: wrote {', '.join(str(Path(f).relative_to(store.dir)) for f in files)} in {store.dir}",
          file=sys.stderr)
    finished = store.finished()
    return sum(t.key not in finished for t in todo)
