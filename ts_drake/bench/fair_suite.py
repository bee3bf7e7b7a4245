"""`--suite fair`: the paper's protocol (all nine templates, the protocol's methods) with each controller at
the gain the gain choice chose by docs/analysis_plan.md's rule. `--gains-from` names the gain choice's
folder; every gain of every method there must have all its trials. `ts_plus` runs at `ts`'s lambda, `vs_plus`
(not in the gain choice) at the paper's, and `ro` at `po`'s k.

A trial whose chosen gain is the one the protocol uses on its template anyway (k = 1; lambda = 7 on the short
templates, 5 on the long) carries no gain layer: it is the reproduction's very trial, which `--reuse-from`
can take from the reproduction's folder instead of running it again.
"""

import dataclasses
from pathlib import Path

from ts_drake.bench import gain_choice
from ts_drake.bench.protocol import protocol_trials
from ts_drake.bench.store import BenchError
from ts_drake.bench.sweeps import controller_of, gain_fields, gain_in
from ts_drake.bench.trials import layered

SUITE = "fair"
GAIN_OF = {"po": "po", "ro": "po", "slam": "slam", "ts": "ts", "ts_po": "ts_po", "ts_plus": "ts"}  # whose choice


def chosen_gains(folder: Path):
    """{method: gain} the gain choice in `folder` chose; BenchError unless that choice is complete."""
    from ts_drake.bench.store import ResultStore, read_csv

    store = ResultStore(folder)
    if store.suite() != gain_choice.SUITE or not (store.dir / "results.csv").is_file():
        raise BenchError(f"--gains-from {folder} holds no results of --suite {gain_choice.SUITE} (bench.json and "
                         "results.csv)")
    rows = read_csv(store.dir / "results.csv")
    for method in gain_choice.METHODS:
        missing = gain_choice.provisional(rows, method)
        if missing:
            raise BenchError(f"--gains-from {folder}: the gain choice of {method} is not complete ({missing}): "
                             "finish it with --resume first")
    return gain_choice.chosen_gains(rows)


def protocol_gain(method, template):
    """The gain the protocol runs a method at on a template: the configs' defaults (k = 1; lambda 7 or 5)."""
    from ts_drake.control.pose_controller import PoseControllerConfig
    from ts_drake.servo.controller import ServoConfig

    return gain_in(method, PoseControllerConfig(), ServoConfig(), template)


def gain_text(method, template, gains):
    """The scenario layer of a method's chosen gain on a template; "" where it is the protocol's there."""
    if method not in GAIN_OF or GAIN_OF[method] not in gains:
        return ""
    gain = gains[GAIN_OF[method]]
    return "" if gain == protocol_gain(method, template) else f"{{{gain_fields(method, gain)}}}"


def suite_trials(config):
    """The protocol's trials on all nine templates, each with its method's chosen gain layered on."""
    if config.gains_from is None:
        raise BenchError(f"--suite {SUITE} needs --gains-from: the folder of the gain choice whose gains it runs")
    gains = chosen_gains(Path(config.gains_from))
    out = []
    for trial in protocol_trials("all", config.methods, config.trials, config.first_trial, config.templates,
                                 config.scenario_text):
        text = layered(trial.scenario_text, gain_text(trial.method, trial.trajectory, gains))
        out.append(dataclasses.replace(trial, scenario_text=text))
    return out


def gains_run(store):
    """{method: {"short" or "long": sorted gains}} its trials in the folder ran at (k for a pose controller,
    lambda for a servo one), read from each record's own scenario."""
    from ts_drake.bench.trials import Trial, trial_scenario
    from ts_drake.scenario import ScenarioError
    from ts_drake.trajectory.templates import TEMPLATES

    seen, distinct = {}, {}
    for record in store.records().values():
        if not isinstance(record.get("trial"), dict):
            continue  # a record older than the trial it holds
        held = {**record["trial"], "seed": 0}  # the seed changes no gain: one scenario per distinct trial
        if isinstance(held.get("scenario_text"), list):
            held["scenario_text"] = tuple(held["scenario_text"])
        distinct.setdefault(Trial(**held), None)
    for trial in distinct:
        if trial.method not in GAIN_OF:
            continue
        try:
            s = trial_scenario(trial)
        except ScenarioError:
            continue  # an old record whose scenario this code no longer reads: its gain is not known here
        gain = gain_in(trial.method, s.pose_controller, s.servo, trial.trajectory)
        seen.setdefault(trial.method, {}).setdefault(TEMPLATES[trial.trajectory].suite, set()).add(gain)
    return {m: {suite: sorted(g) for suite, g in sorted(by.items(), reverse=True)} for m, by in seen.items()}


def gains_line(gains):
    """One line naming each method's gains by template suite, from gains_run's mapping."""
    def one(method, by):
        name = "k" if controller_of(method) == "pose" else "lambda"
        return f"{method} {name} " + ", ".join(f"{'/'.join(f'{g:g}' for g in gs)} on {suite}"
                                               for suite, gs in by.items())

    return "Gains run: " + "; ".join(one(m, by) for m, by in gains.items()) + "."
