"""--suite fair: the protocol at the gains a finished gain choice chose (the protocol's own trial where a gain
is the one it runs anyway); --reuse-from, which takes the records of those very trials from another folder
instead of running them again; and --rerun-mixed, which keeps each (template, seed)'s trials on one processor
class."""

import csv
import json

import pytest

from ts_drake.bench.config import BenchConfig
from ts_drake.bench.fair_suite import chosen_gains, gain_text, gains_line, gains_run, suite_trials
from ts_drake.bench.gain_choice import GRIDS, METHODS, SEEDS
from ts_drake.bench.protocol import protocol_trials
from ts_drake.bench.store import LEADING, BenchError, ResultStore
from ts_drake.bench.sweeps import controller_of
from ts_drake.bench.trials import Trial, trial_scenario
from ts_drake.trajectory.templates import LONG, SHORT

CHOSEN = {"po": 2.0, "slam": 1.0, "ts": 7.0, "ts_po": 4.0}


def write_gain_choice(folder, seeds=SEEDS, skip=None, chosen=CHOSEN):
    """A gain choice folder whose rule picks `chosen` (the lowest ALE at the chosen gain, ACS the same everywhere);
    `skip`: a (method, gain) left out."""
    folder.mkdir()
    (folder / "bench.json").write_text(json.dumps({"scenario_text": "", "renderer": "moderngl",
                                                   "suite": "gain_choice"}))
    rows = [{"trajectory": t, "method": m, "trial": s, "seed": s, "status": "done", "failed": False,
             "ale_cm": 1.0 if g == chosen[m] else 2.0 + g / 10, "te_cm": 1.0, "acs": 0.1, "condition": f"k{g:g}"}
            for m in METHODS for g in GRIDS[controller_of(m)] for t in SHORT + LONG for s in seeds
            if (m, g) != skip]
    with open(folder / "results.csv", "w", newline="") as f:
        f.write("# command: a test\n")
        writer = csv.DictWriter(f, [*LEADING, "condition"], extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    return folder


def test_the_fair_suite_runs_each_method_at_its_chosen_gain_and_else_the_protocols_very_trial(tmp_path):
    folder = write_gain_choice(tmp_path / "choice")
    assert chosen_gains(folder) == CHOSEN
    trials = suite_trials(BenchConfig(suite="fair", trials=2, gains_from=folder))
    protocol = protocol_trials("all", trials=2)
    assert [(t.method, t.trajectory, t.seed) for t in trials] == [(t.method, t.trajectory, t.seed) for t in protocol]
    by = {(t.method, t.trajectory, t.seed): t for t in trials}
    same = {t for t in protocol}
    for (method, template, _), trial in by.items():
        s = trial_scenario(trial)
        if method in ("po", "slam"):
            assert s.pose_controller.k_y == s.pose_controller.k_theta == CHOSEN[method]
        elif method in ("ts", "ts_po", "ts_plus"):
            assert s.servo.gain in (None, CHOSEN["ts" if method == "ts_plus" else method])
        # The gain the protocol runs anyway: no layer, the protocol's own trial.
        unchanged = method in ("slam", "vs_plus") or (method in ("ts", "ts_plus") and template in SHORT)
        assert (trial in same) == unchanged, (method, template)
    assert trial_scenario(by[("ts", "LRU", 0)]).servo.gain == 7.0  # the protocol's 5 there
    assert trial_scenario(by[("ts_po", "SS", 1)]).servo.gain == 4.0
    assert gain_text("po", "SS", CHOSEN) == "{pose_controller: {k_y: 2, k_theta: 2}}"
    assert gain_text("ts", "LZZ", {**CHOSEN, "ts": 5.0}) == ""  # the authors' long-path lambda


def test_the_fair_suite_refuses_a_gain_choice_that_is_not_complete(tmp_path):
    with pytest.raises(BenchError, match="needs --gains-from"):
        suite_trials(BenchConfig(suite="fair", trials=1))
    folder = write_gain_choice(tmp_path / "choice", skip=("ts_po", 10.0))
    with pytest.raises(BenchError, match=r"the gain choice of ts_po is not complete \(27 of 27 trials a gain, not "
                                         r"every gain run\)"):
        suite_trials(BenchConfig(suite="fair", trials=1, gains_from=folder))
    one_seed = write_gain_choice(tmp_path / "one_seed", seeds=(100,))  # trial index outermost: seed 100 whole
    with pytest.raises(BenchError, match=r"the gain choice of po is not complete \(9 of 27 trials a gain\)"):
        suite_trials(BenchConfig(suite="fair", trials=1, gains_from=one_seed))
    protocol_seeds = write_gain_choice(tmp_path / "protocol_seeds", seeds=(0, 1, 2))
    with pytest.raises(BenchError, match=r"\(seeds 0, 1, 2 are not the plan's 100-102\)"):
        suite_trials(BenchConfig(suite="fair", trials=1, gains_from=protocol_seeds))
    (tmp_path / "other").mkdir()
    with pytest.raises(BenchError, match="holds no results of --suite gain_choice"):
        chosen_gains(tmp_path / "other")


def _record(store, trial, commit, cpu):
    store.record(trial, "done", {"failed": False, "ale_cm": 1.0, "commit": commit},
                 worker={"node": "test", "cpu": cpu, "code": "/x"})


def test_reuse_takes_only_the_very_trial_run_at_this_commit_on_this_processor_class(tmp_path):
    source, out = ResultStore(tmp_path / "reproduction"), ResultStore(tmp_path / "fair")
    for store in (source, out):
        for d in (store.trials_dir, store.paths_dir):
            d.mkdir(parents=True)
    same, other_commit, other_cpu, other_text = (Trial("ts", "SS", k) for k in range(4))
    for trial, commit, cpu in ((same, "abc1234", "AMD"), (other_commit, "fff0000", "AMD"),
                               (other_cpu, "abc1234", "Intel"), (other_text, "abc1234", "AMD")):
        _record(source, trial, commit, cpu)
    wanted = [same, other_commit, other_cpu, Trial("ts", "SS", 3, "{servo: {gain: 4}}")]
    assert out.take_from(source, wanted, "abc1234-dirty", "AMD") == 0  # a dirty checkout is not that commit
    assert out.take_from(source, wanted, "abc1234", "AMD") == 1
    assert out.finished() == {same.key}
    assert json.loads((out.trials_dir / f"{same.key}.json").read_text()) == \
        json.loads((source.trials_dir / f"{same.key}.json").read_text())
    assert out.take_from(source, wanted, "abc1234", "AMD") == 0  # done here already


def test_the_claims_name_the_gains_each_method_ran_at(tmp_path):
    folder = write_gain_choice(tmp_path / "choice")
    store = ResultStore(tmp_path / "fair")
    store.trials_dir.mkdir(parents=True)
    for trial in suite_trials(BenchConfig(suite="fair", trials=1, gains_from=folder, templates=("SS", "LRU"),
                                          methods=("po", "ts"))):
        _record(store, trial, "abc1234", "AMD")
    assert gains_line(gains_run(store)) == "Gains run: po k 2 on short, 2 on long; ts lambda 7 on short, 7 on long."


def test_a_template_and_seed_on_two_processor_classes_has_its_other_class_trials_set_aside_to_run_again(tmp_path):
    store = ResultStore(tmp_path / "protocol")
    for d in (store.trials_dir, store.paths_dir):
        d.mkdir(parents=True)
    trials = [Trial(m, "SS", k) for k in (0, 1) for m in ("po", "ts")]
    store.logs_dir.mkdir()
    for trial in trials:
        _record(store, trial, "abc1234", "Intel" if trial.key == "SS-ts-1" else "AMD")
    (store.paths_dir / "SS-ts-1.npz").write_bytes(b"the Intel run's path")
    (store.logs_dir / "SS-ts-1.log").write_text("the Intel run's log")
    assert store.set_aside_mixed(trials, "AMD") == 1  # seed 1 mixed: its Intel trial runs again here
    assert store.finished() == {"SS-po-0", "SS-ts-0", "SS-po-1"}
    aside = store.trials_dir / "other_processor"
    assert (aside / "SS-ts-1.json").is_file() and (aside / "SS-ts-1.npz").read_bytes() == b"the Intel run's path"
    assert (aside / "SS-ts-1.log").read_text() == "the Intel run's log"
    assert not (store.paths_dir / "SS-ts-1.npz").exists()
    assert store.set_aside_mixed(trials, "AMD") == 0
    # On a third class every trial of a mixed seed runs again, and a record set aside before is kept beside.
    _record(store, trials[3], "abc1234", "Intel")
    assert store.set_aside_mixed(trials, "ARM") == 2
    assert sorted(p.name for p in aside.iterdir()) == \
        ["SS-po-1.json", "SS-ts-1.1.json", "SS-ts-1.json", "SS-ts-1.log", "SS-ts-1.npz"]


@pytest.mark.slow
def test_the_fair_suite_end_to_end_takes_the_reproductions_trial_and_runs_the_changed_gain(tmp_path):
    """po at the chosen k = 2 runs; at the protocol's k = 1 (ro follows po) it is the reproduction's trial,
    taken from its folder when the checkout is clean (a dirty one is no commit: nothing is taken)."""
    from test_bench import bench

    from ts_drake.bench.provenance import commit

    reproduction, fair = tmp_path / "reproduction", tmp_path / "fair"
    bench("--suite", "all", "--methods", "po", "--templates", "SS", "--trials", "1", "--out", str(reproduction))
    choice = write_gain_choice(tmp_path / "choice")
    done = bench("--suite", "fair", "--gains-from", str(choice), "--methods", "po", "--templates", "SS", "--trials",
                 "1", "--reuse-from", str(reproduction), "--out", str(fair))
    assert "took 0 trials" in done.stderr and "1 to run" in done.stderr  # po's k changed: its trial is another
    claims = (fair / "claims.md").read_text()
    assert "Gains run: po k 2 on short." in claims
    at_one = write_gain_choice(tmp_path / "choice_k1", chosen={**CHOSEN, "po": 1.0})
    again = tmp_path / "again"
    done = bench("--suite", "fair", "--gains-from", str(at_one), "--methods", "po", "--templates", "SS", "--trials",
                 "1", "--reuse-from", str(reproduction), "--out", str(again))
    clean = not commit().endswith("-dirty") and commit() != "unknown"
    assert f"took {int(clean)} trials" in done.stderr and f"{1 - int(clean)} to run" in done.stderr, done.stderr
