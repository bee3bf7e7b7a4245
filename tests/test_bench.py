"""ts-drake bench: a tiny suite end to end, resume after a kill, identical seeds, the statistics, Ray."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as scipy_stats

from ts_drake.bench import stats
from ts_drake.bench.protocol import protocol_trials
from ts_drake.bench.provenance import cpu_model, rewritten_provenance, vector_isa
from ts_drake.bench.report import suite_average, template_mean
from ts_drake.bench.store import read_csv
from ts_drake.bench.trials import Trial, trial_scenario
from ts_drake.scenario import layer_text, load_scenario
from ts_drake.simulation import run
from ts_drake.trajectory.desired import make_trajectory

# One worker runs this file: its tests share the tiny suite's bench.
pytestmark = pytest.mark.xdist_group("bench")
ROOT = Path(__file__).resolve().parents[1]
# Low resolution and rate keep the camera method cheap; the harness does not care.
LOW_RES = "{camera: {width: 320, height: 240, rate_hz: 15}}"
TINY = ["--suite", "short", "--templates", "SS", "SWT", "--methods", "po", "slam", "--trials", "2",
        "--scenario-text", LOW_RES]


def is_timing(key):
    """Measured computer time, which differs between identical runs."""
    return key == "wall_time_s" or "_ms_" in key or key.endswith(("_ms", "_s_total"))



def bench(*args, check=True):
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "bench", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=900)
    if check:
        assert done.returncode == 0, done.stderr[-2000:]
    return done


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "tiny"
    bench(*TINY, "--out", str(out))
    return out


def _cell(markdown, row_name, column):
    """The cell of a markdown table row (first table whose header has `column`)."""
    lines = markdown.splitlines()
    for i, line in enumerate(lines):
        header = [c.strip() for c in line.strip("|").split("|")]
        if column in header:
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                cells = [c.strip() for c in row.strip("|").split("|")]
                if cells[0] == row_name:
                    return cells[header.index(column)]
    raise KeyError((row_name, column))


@pytest.mark.slow
def test_tiny_suite_writes_every_report_file(tiny):
    for name in ("results.csv", "summary.md", "stats.md", "ci_short.png", "paths_SS.png", "paths_SWT.png"):
        assert (tiny / name).stat().st_size > 0, name
    rows = read_csv(tiny / "results.csv")
    assert len(rows) == 2 * 2 * 2 and all(r["status"] == "done" for r in rows)
    # Trial k ran with seed k for every method: the seed is the one the run reports, and a direct run
    # of the trial's scenario gives the row's numbers.
    assert all(r["seed"] == r["trial"] for r in rows)
    direct = run(trial_scenario(Trial("po", "SS", 1, LOW_RES)), progress=False).metrics
    row = next(r for r in rows if (r["trajectory"], r["method"], r["trial"]) == ("SS", "po", 1.0))
    assert row["ale_cm"] == direct["ale_cm"] and row["seed"] == direct["seed"] == 1
    other = next(r for r in rows if (r["trajectory"], r["method"], r["trial"]) == ("SS", "po", 0.0))
    assert other["ale_cm"] != row["ale_cm"]
    assert {(r["trajectory"], r["method"], r["trial"]) for r in rows} == {
        (n, m, k) for n in ("SS", "SWT") for m in ("po", "slam") for k in (0.0, 1.0)}
    for name in ("results.csv", "summary.md", "stats.md"):
        head = (tiny / name).read_text()[:1000]
        assert "command: `ts-drake bench" in head and "commit: " in head and "machine: " in head, name
    # Each record names the processor that ran it: wall times are comparable only on one.
    workers = [json.loads(p.read_text())["worker"] for p in (tiny / "trials").glob("*.json")]
    assert len(workers) == 8 and {w["cpu"] for w in workers} == {cpu_model()}


def test_a_processor_is_named_with_its_widest_vector_extension():
    # Two hosts that both call themselves 'AMD EPYC', one with AVX-512, render differently with VTK.
    assert vector_isa({"sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl"}) == "AVX-512"
    assert vector_isa({"sse4_2", "avx", "avx2", "fma"}) == "AVX2"
    assert vector_isa({"neon", "asimd"}) is None
    isa = vector_isa(set(next(line for line in open("/proc/cpuinfo") if line.startswith("flags")).split()))
    assert cpu_model().endswith(f", {isa}")


@pytest.mark.slow
def test_report_numbers_equal_those_recomputed_from_results_csv(tiny):
    rows = read_csv(tiny / "results.csv")
    summary, stats_text = (tiny / "summary.md").read_text(), (tiny / "stats.md").read_text()
    for name in ("SS", "SWT"):
        for m in ("po", "slam"):
            mine = [r for r in rows if r["trajectory"] == name and r["method"] == m]
            for key, label in (("ale_cm", "ALE"), ("te_cm", "TE")):
                expected = np.mean([r[key] for r in mine])
                assert _cell(summary, name, f"{m.upper()} {label}") == f"{expected:.2f}"
                assert template_mean(rows, m, name, key)[0] == pytest.approx(expected)
    average = np.mean([np.mean([r["ale_cm"] for r in rows if r["trajectory"] == n and r["method"] == "slam"])
                       for n in ("SS", "SWT")])
    assert _cell(summary, "avg", "SLAM ALE") == f"{average:.2f}"
    assert suite_average(rows, "slam", ["SS", "SWT"], "ale_cm") == pytest.approx(average)
    assert _cell(summary, "SS", "paper PO ALE") == "0.70"  # the paper's own column, as in Table I
    # stats.md: the pooled interval and the Welch p-value, recomputed.
    ale = {m: [r["ale_cm"] for r in rows if r["method"] == m] for m in ("po", "slam")}
    mean, lo, hi = stats.mean_ci(ale["slam"])
    assert _cell(stats_text, "slam", "95 % CI") == f"[{lo:.2f}, {hi:.2f}]"
    p = scipy_stats.ttest_ind(ale["po"], ale["slam"], equal_var=False).pvalue
    assert _cell(stats_text, "po vs slam", "p") == f"{p:.2g}"


@pytest.mark.slow
def test_identical_seeds_give_identical_rows(tiny, tmp_path):
    again = tmp_path / "again"
    bench("--suite", "short", "--templates", "SWT", "--methods", "po", "slam", "--trials", "2", "--first-trial", "1",
          "--scenario-text", LOW_RES, "--out", str(again))
    first = {(r["method"], r["trial"]): r for r in read_csv(tiny / "results.csv") if r["trajectory"] == "SWT"}
    for r in read_csv(again / "results.csv"):
        before = first[(r["method"], r["trial"])]
        for key, value in r.items():
            if not is_timing(key):
                assert value == before[key], (r["method"], key)


@pytest.mark.slow
def test_resume_after_a_killed_run_finishes_the_rest_and_loses_nothing(tmp_path):
    out = tmp_path / "killed"
    args = ["--suite", "short", "--methods", "po", "--trials", "2", "--jobs", "1", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "ts_drake.cli", "bench", *args], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while len(list((out / "trials").glob("*.json"))) < 2 and time.time() < deadline:
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) != 0
    records = {p.name: p.read_bytes() for p in (out / "trials").glob("*.json")}
    statuses = [json.loads(b)["status"] for b in records.values()]
    assert 2 <= statuses.count("done") < 10 and set(statuses) <= {"done", "interrupted"}
    assert len(read_csv(out / "results.csv")) == len(records)

    refused = bench(*args, check=False)  # without --resume the folder is not touched
    assert refused.returncode == 2 and "--resume" in refused.stderr and "Traceback" not in refused.stderr
    done_before = {k: v for k, v in records.items() if json.loads(v)["status"] == "done"}
    assert {p.name: p.read_bytes() for p in (out / "trials").glob("*.json")} == records

    resumed = bench(*args, "--resume")
    # The progress bar counts only the simulated seconds still to run, so it ends full.
    left = [t for t in protocol_trials("short", ["po"], 2) if t.key + ".json" not in done_before]
    expected = sum(make_trajectory(trial_scenario(t).trajectory).duration for t in left)
    shown, total = re.findall(r"(\d+)/(\d+) sim s", resumed.stderr)[-1]
    assert shown == total == f"{expected:.0f}"
    rows = read_csv(out / "results.csv")
    assert len(rows) == 5 * 2 and all(r["status"] == "done" and not r["failed"] for r in rows)
    for name, data in done_before.items():  # finished trials were kept, byte for byte
        assert (out / "trials" / name).read_bytes() == data


def test_a_resumed_commands_runs_are_named_once_with_their_count():
    first, resumed = "ts-drake bench --trials 5", "ts-drake bench --trials 5 --resume"
    header = rewritten_provenance("ts-drake bench --report-only", [first, resumed, resumed, resumed, first],
                                  ["abc1234"])
    assert header[0] == f"command: `{first}`; then `{resumed}` (3 runs); then `{first}`"
    assert rewritten_provenance("x", [], [])[:2] == ["command: unknown", "commit: unknown"]


@pytest.mark.slow
def test_a_run_killed_outright_is_still_logged_with_its_command(tmp_path):
    # SIGKILL (or the machine going away) gives the bench no chance to clean up: runs.json must already hold
    # the invocation, with its wall time up to its last trial, so that --report-only names what ran.
    out = tmp_path / "killed"
    args = ["--suite", "short", "--methods", "po", "--trials", "2", "--jobs", "1", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "ts_drake.cli", "bench", *args], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    def logged_after_a_trial():
        try:
            runs = json.loads((out / "runs.json").read_text())
        except (OSError, ValueError):  # not written yet
            return False
        return runs[0]["elapsed_s"] > 0

    deadline = time.time() + 300
    while not logged_after_a_trial() and time.time() < deadline:
        time.sleep(0.1)
    assert len(list((out / "trials").glob("*.json"))) >= 1
    proc.kill()
    proc.wait(timeout=60)
    (run,) = json.loads((out / "runs.json").read_text())
    assert not run["ended"] and run["elapsed_s"] > 0 and run["trials"] == 10 and "--trials 2" in run["command"]
    bench("--report-only", "--out", str(out))
    assert (out / "results.csv").read_text().splitlines()[0] == f"# command: `{run['command']}`"
    bench(*args, "--resume")  # the resumed run is logged beside it, ended
    first, second = json.loads((out / "runs.json").read_text())
    assert first == run and second["ended"] and second["trials"] < 10


@pytest.mark.slow
def test_bad_arguments_give_one_line_errors(tmp_path):
    for args, message in ((["--methods", "pose"], "--methods: unknown method 'pose' (accepted: po, ro, slam"),
                          (["--templates", "XX"], "--templates: unknown template 'XX'"),
                          (["--trials", "2", "--first-trial", "2"], "--first-trial must be in 0..1"),
                          (["--scenario-text", "{camera: {widht: 3}}"], "widht"),
                          (["--conditions", "walkers"],
                           "--conditions: --suite short has no conditions (the suites with conditions: disturbances, "
                           "ablation, gains, gain_choice, replenishment)"),
                          (["--suite", "disturbances", "--conditions", "snow"],
                           "--conditions: unknown condition 'snow' of --suite disturbances (accepted: none, "
                           "frame_drops"),
                          (["--suite", "fair"], "--suite fair needs --gains-from"),
                          (["--suite", "fair", "--gains-from", str(tmp_path)],
                           f"--gains-from {tmp_path} holds no results of --suite gain_choice"),
                          (["--gains-from", str(tmp_path)], "--gains-from is for --suite fair"),
                          (["--reuse-from", str(tmp_path)], f"--reuse-from {tmp_path} holds no bench results"),
                          (["--rerun-mixed"], "--rerun-mixed is for --resume"),
                          (["--suite", "fair", "--scenario-text", "{servo: {gain: 3}}"],
                           "--scenario-text may not set servo.gain with --suite fair")):
        done = bench(*args, "--out", str(tmp_path / "bad"), check=False)
        assert done.returncode == 2 and message in done.stderr, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "bad").exists()


@pytest.mark.slow
def test_a_sensor_disturbance_in_the_scenario_text_is_checked_on_each_trials_method(tmp_path):
    """A frame drop is valid for `ts` (it has an estimator), not for `po`: the bench checks the text on each
    trial's scenario, so it accepts the first and names the method in a one-line error for the second."""
    from ts_drake.bench.config import BenchConfig
    from ts_drake.bench.run import _check, _durations, suite_trials
    from ts_drake.cli import _parser

    text = ["--scenario-text", "{disturbances: {frame_drop_prob: 0.1}}"]
    ok = _parser().parse_args(["bench", "--suite", "short", "--templates", "SS", "--methods", "ts", "--trials", "1",
                               *text])
    ok = BenchConfig.from_options(ok)
    _check(ok)
    assert [t.method for t in suite_trials(ok)] == ["ts"] and all(d > 0 for d in _durations(suite_trials(ok)).values())
    done = bench("--suite", "short", "--templates", "SS", "--methods", "po", "--trials", "1", *text,
                 "--out", str(tmp_path / "po"), check=False)
    assert done.returncode == 2 and "frame_drop_prob acts between the cameras and an estimator, and method po has " \
        "none" in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and not (tmp_path / "po").exists()


def test_mean_ci_against_hand_computed_values():
    mean, lo, hi = stats.mean_ci([1.0, 2.0, 3.0, 4.0, 5.0])
    # s = sqrt(2.5), t(0.975, 4) = 2.776445105: half width 2.776445105 * 1.58113883 / sqrt(5) = 1.963243
    assert mean == 3.0 and lo == pytest.approx(3 - 1.963243, abs=1e-6) and hi == pytest.approx(3 + 1.963243, abs=1e-6)
    assert np.isnan(stats.mean_ci([2.0])[1]) and np.isnan(stats.mean_ci([])[0])


def test_welch_against_hand_computed_values():
    a, b = [1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0, 10.0]
    # mean 2.5, var 5/3, n 4; mean 6, var 10, n 5: se^2 = 5/12 + 2 = 29/12, t = -3.5 / sqrt(29/12) = -2.251436
    # Welch-Satterthwaite df = (29/12)^2 / ((5/12)^2 / 3 + 2^2 / 4) = 5.5208; two-sided p = 0.0691
    t, p = stats.welch(a, b)
    assert t == pytest.approx(-2.251436, abs=1e-6)
    df = (29 / 12) ** 2 / ((5 / 12) ** 2 / 3 + 4 / 4)
    assert df == pytest.approx(5.5208, abs=1e-4)
    assert p == pytest.approx(2 * scipy_stats.t.sf(2.251436, df), abs=1e-6)
    assert p == pytest.approx(0.0691, abs=5e-4)
    assert np.isnan(stats.welch([1.0], b)[1])


def test_paired_t_against_hand_computed_values():
    # d = 0.5, 1, 0.5, 1: mean 0.75, sd sqrt(0.25 / 3), se 0.144338, t = 5.196152 on 3 df, p = 0.01385;
    # the interval 0.75 +- 3.182446 se. A pair with a missing value is left out.
    mean, lo, hi, t, p = stats.paired_t([1.0, 2.0, 3.0, 4.0, 9.0], [0.5, 1.0, 2.5, 3.0, None])
    assert mean == pytest.approx(0.75) and t == pytest.approx(5.196152, abs=1e-6)
    assert p == pytest.approx(2 * scipy_stats.t.sf(5.196152, 3), abs=1e-7) and p == pytest.approx(0.01385, abs=1e-4)
    assert (lo, hi) == pytest.approx((0.75 - 0.459350, 0.75 + 0.459350), abs=1e-5)
    assert np.isnan(stats.paired_t([1.0], [2.0])[3])


def test_spearman_against_hand_computed_values():
    # Ranks 1-5 against 2 1 4 3 5: d^2 sums to 4, rho = 1 - 6 * 4 / (5 * 24) = 0.8; p from t = rho sqrt(3 / (1 -
    # rho^2)) = 2.309401 on 3 df. A pair with a missing value is left out; a constant side has no rank order.
    rho, p = stats.spearman([10.0, 20.0, 30.0, 40.0, 50.0, 7.0], [2.0, 1.0, 4.0, 3.0, 5.0, None])
    assert rho == pytest.approx(0.8) and p == pytest.approx(2 * scipy_stats.t.sf(2.309401, 3), abs=1e-6)
    assert np.isnan(stats.spearman([1.0, 2.0, 3.0], [1.0, 1.0, 1.0])[0])
    assert np.isnan(stats.spearman([1.0, 2.0], [1.0, 2.0])[0])


def test_the_within_template_correlation_against_an_exact_permutation_count():
    # Centred ranks: A's x -1 0 1 against y -1 1 0, B's x -1 0 1 against y -1 0 1: rho = (1 + 2) / 4 = 0.75.
    # Each group's 6 orders give x . y in {2, 1, 1, -2, -1, -1}; |sum| >= 3 in 10 of the 36 pairs of them.
    rho, p, groups = stats.within_group_spearman([1, 2, 3, 100, 200, 300], [10, 30, 20, 5, 6, 7], "AAABBB")
    assert rho == pytest.approx(0.75) and p == pytest.approx(10 / 36, abs=0.015) and groups == 2
    again = stats.within_group_spearman([1, 2, 3, 100, 200, 300], [10, 30, 20, 5, 6, 7], "AAABBB")
    assert again == (rho, p, groups)  # seeded
    # Two templates' levels make a pooled correlation that is not there within either of them.
    rng = np.random.default_rng(3)
    level = np.repeat([0.0, 10.0, 20.0], 10)
    x, y = level + rng.normal(size=30), level + rng.normal(size=30)
    assert stats.spearman(x, y)[0] > 0.8 and stats.within_group_spearman(x, y, level)[1] > 0.05
    assert np.isnan(stats.within_group_spearman([1, 2], [1, 1], "AA")[0])  # one side constant
    # x varies only in A and y only in B: no template has an order of both to correlate.
    assert stats.within_group_spearman([1, 2, 5, 5], [3, 3, 1, 2], "AABB")[2] == 0


def test_stats_correlate_each_methods_tracking_error_with_its_slam_error():
    from ts_drake.bench.report import stats_md

    def row(method, seed, ale, ate):
        return {"trajectory": "LRU", "method": method, "trial": float(seed), "seed": float(seed), "status": "done",
                "failed": False, "failure_reason": "", "ale_cm": ale, "te_cm": ale, "acs": 0.1, "slam_ate_cm": ate}

    ates = [1.0, 2.0, 3.0, 4.0, 5.0]
    rows = [row("ts", k, ale, a) for k, (ale, a) in enumerate(zip([0.5, 1.5, 1.0, 2.0, 2.5], ates))]  # follows it
    rows += [row("ts_po", k, ale, a) for k, (ale, a) in enumerate(zip([3.0, 1.0, 5.0, 2.0, 4.0], ates))]
    rows += [row("po", k, 1.0 + 0.1 * k, None) for k in range(5)]  # no SLAM: no row
    text = stats_md(rows, ["command: test"])
    section = text[text.index("### Against the SLAM's error"):]
    p = 2 * scipy_stats.t.sf(0.9 * np.sqrt(3 / (1 - 0.81)), 3)  # d^2 sums to 2: rho = 1 - 12 / 120
    assert f"| ts | 5 | 3.00 | 0.90 | {p:.2g} | 0.90 | {p:.2g} |" in section
    p = 2 * scipy_stats.t.sf(0.3 * np.sqrt(3 / (1 - 0.09)), 3)  # d^2 sums to 14: rho = 1 - 84 / 120
    assert f"| ts_po | 5 | 3.00 | 0.30 | {p:.2g} | 0.30 | {p:.2g} |" in section
    assert "| po |" not in section
    assert "| ts | 5 | 1 | 0.90 |" in section  # one template: the same rho within it


def test_stats_pair_the_methods_by_template_and_seed():
    from ts_drake.bench.report import stats_md

    def row(method, seed, ale, failed=False):
        return {"trajectory": "SS", "method": method, "trial": float(seed), "seed": float(seed), "status": "done",
                "failed": failed, "failure_reason": "", "ale_cm": ale, "te_cm": ale}

    # Seeds differ far more than the methods do, and ts is always 0.10-0.16 cm above po: Welch sees nothing, the
    # pairs see it. Seed 4 failed for b: that pair is left out.
    base = [1.0, 5.0, 2.0, 8.0, 3.0]
    rows = [row("po", k, v) for k, v in enumerate(base)]
    rows += [row("ts", k, v + 0.1 + 0.02 * k, failed=k == 4) for k, v in enumerate(base)]
    text = stats_md(rows, ["command: test"])
    welch_p = float(text.split("| po vs ts |")[1].split("|")[2])
    assert welch_p > 0.5
    line = text.split("| po - ts |")[1].split("\n")[0]
    assert line.startswith(" 4 | -0.13 [") and float(line.split("|")[-2]) < 0.01
    # The same difference on every pair: no spread to test against, but the difference is still reported.
    rows = [row("po", k, v) for k, v in enumerate(base)] + [row("ts", k, v + 0.25) for k, v in enumerate(base)]
    assert "| po - ts | 5 | -0.25 [-0.25, -0.25] | — | — |" in stats_md(rows, ["command: test"])


@pytest.mark.slow
def test_ray_executor_runs_the_same_trials(tiny, tmp_path):
    out = tmp_path / "ray"
    bench("--suite", "short", "--templates", "SS", "--methods", "po", "--trials", "2", "--executor", "ray",
          "--jobs", "2", "--scenario-text", LOW_RES, "--out", str(out))
    local = {r["trial"]: r for r in read_csv(tiny / "results.csv") if r["trajectory"] == "SS" and r["method"] == "po"}
    rows = read_csv(out / "results.csv")
    assert len(rows) == 2
    for r in rows:
        assert r["ale_cm"] == local[r["trial"]]["ale_cm"] and r["te_cm"] == local[r["trial"]]["te_cm"]
    assert re.search(r"executor ray", (out / "summary.md").read_text())


@pytest.mark.slow
def test_profile_accounts_for_every_frame_and_the_wall_time():
    from ts_drake.bench.perf import growth, measure, stage_medians_ms

    p = measure(ROOT / "diagrams" / "ts_short.yaml", "{camera: {width: 160, height: 120, rate_hz: 10}, "
                "trajectory: {name: SS}}", "tiny")
    frames = len(p.frame_stage["render"])
    assert abs(frames - p.metrics["sim_time_s"] * 10) <= 1
    assert p.chunk_frames.sum() == frames == len(p.frame_stage["rest"])
    assert len(p.frame_stage["slam_frontend"]) == frames and len(p.frame_stage["ts_law"]) > 0.9 * frames
    timed = sum(p.chunk_stage[k] for k in ("render", "slam_frontend", "slam_tracking", "slam_backend", "ts_law",
                                           "mcap_record"))
    assert np.allclose(timed + p.chunk_stage["rest"], p.chunk_wall)
    # The MCAP log (on by default): one JPEG per frame, and its writing timed after the run.
    assert len(p.frame_stage["mcap_record"]) == frames
    assert p.metrics["mcap_write_s"] > 0 and p.metrics["mcap_mb"] > 0.1
    assert np.sum(p.chunk_stage["rest"]) > 0 and np.all(p.chunk_rss_mb > 100)
    # Live allocations (touched, so resident) are less than the resident set; the map is part of them.
    assert np.all((p.chunk_heap_mb > 10) & (p.chunk_heap_mb < p.chunk_rss_mb))
    assert 0 < p.metrics["slam_map_mb"] < p.chunk_heap_mb[-1]
    assert p.chunk_distance_m[-1] == pytest.approx(p.metrics["length_m"], rel=0.02)
    medians = stage_medians_ms(p)
    assert 0 < medians["render"] < medians["total"]
    g = growth(p)
    assert g["cost_ratio"] == pytest.approx(g["cost_last_ms"] / g["cost_first_ms"])


def test_growth_compares_the_same_stretch_of_a_revisited_path():
    from ts_drake.bench.perf import Profile, growth

    # Three laps of a 10 m circle; a frame's cost depends only on where the robot is (what it sees).
    n, laps, radius = 600, 3, 10.0 / (2 * np.pi)
    angle = np.linspace(0, laps * 2 * np.pi, n)
    pose = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), angle + np.pi / 2])
    cost = 0.08 + 0.02 * np.sin(angle)  # s per frame, the same on every lap
    frames = np.full(n, 15)
    p = Profile("loop", {}, np.arange(n) * 0.5, cost * frames, frames, {}, np.full(n, 500.0), np.full(n, 300.0),
                radius * angle, pose, {})
    g = growth(p)
    assert g["cost_ratio"] != pytest.approx(1.0, abs=0.05)  # the first and last 10 % see different views
    assert g["cost_same_place_ratio"] == pytest.approx(1.0, abs=0.01)
    # Now each frame also costs more the farther along the path: x1.475 in the last 10 % (27-30 m),
    # x1.142 where lap 1 drove the same stretch (7-10 m).
    p.chunk_wall = p.chunk_wall * np.linspace(1.0, 1.5, n)
    assert growth(p)["cost_same_place_ratio"] == pytest.approx(1.475 / 1.142, abs=0.02)
    straight = Profile("line", {}, p.chunk_end, p.chunk_wall, frames, {}, p.chunk_rss_mb, p.chunk_heap_mb,
                       np.linspace(0, 30, n), np.column_stack([np.linspace(0, 30, n), np.zeros((n, 2))]), {})
    assert "cost_same_place_ratio" not in growth(straight)  # never returns: nothing to compare


@pytest.mark.slow
def test_bench_perf_refuses_a_scenario_without_images(tmp_path):
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "bench-perf", "--main", "diagrams/po_short.yaml",
                           "--out", str(tmp_path / "perf")], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 2 and "must run the SLAM on images" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "perf").exists()


def command_lines():
    """{pid: command line} of every process of this machine that can be read."""
    lines = {}
    for process in Path("/proc").glob("[0-9]*"):
        try:
            lines[int(process.name)] = (process / "cmdline").read_bytes().decode(errors="replace")
        except OSError:  # it ended while we looked
            pass
    return lines


def stop_own_ray(temp_dirs, grace_s=20.0):
    """Ends the process groups of the Ray nodes that use `temp_dirs`, and no other Ray.

    `ray stop` (1.x-2.x) stops every Ray process of the machine, a user's own cluster too. Each node
    here was started in a session of its own, so its processes, those Ray renames (ray::...)
    included, share a process group: SIGTERM, then SIGKILL after the grace period, as `ray stop` does.
    """
    groups = set()
    for pid, line in command_lines().items():
        if any(d in line for d in temp_dirs):
            try:
                groups.add(os.getpgid(pid))
            except ProcessLookupError:
                pass
    groups.discard(os.getpgrp())  # never this test's own group
    for sig in (signal.SIGTERM, signal.SIGKILL):
        deadline = time.monotonic() + grace_s
        for group in list(groups):
            try:
                os.killpg(group, sig)
            except ProcessLookupError:
                groups.discard(group)
        while groups and time.monotonic() < deadline:
            time.sleep(0.2)
            for group in list(groups):
                try:
                    os.killpg(group, 0)
                except ProcessLookupError:
                    groups.discard(group)
        if not groups:
            return


@pytest.fixture
def two_node_cluster():
    """A real Ray cluster of two nodes on this machine, one CPU each, stopped afterwards."""
    import shutil
    import socket
    import tempfile

    ray = str(Path(sys.executable).with_name("ray"))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    # Token authentication is off, as on a private lab network; each node has its own temp dir (short:
    # Ray's socket paths must fit in 107 characters).
    env = {**os.environ, "RAY_AUTH_MODE": "disabled", "RAY_USAGE_STATS_ENABLED": "0"}
    head, second = tempfile.mkdtemp(prefix="rayh", dir="/tmp"), tempfile.mkdtemp(prefix="rays", dir="/tmp")
    try:
        for args in (["--head", "--port", str(port), "--resources", '{"head_node": 1}', "--temp-dir", head,
                      "--include-dashboard", "false"],
                     ["--address", f"127.0.0.1:{port}", "--resources", '{"second_node": 1}', "--temp-dir", second]):
            done = subprocess.run([ray, "start", "--num-cpus", "1", *args], env=env, capture_output=True, text=True,
                                  timeout=180, start_new_session=True)
            assert done.returncode == 0, done.stderr[-2000:]
        yield f"127.0.0.1:{port}", env
    finally:
        stop_own_ray((head, second))
        for d in (head, second):
            shutil.rmtree(d, ignore_errors=True)
    left = [line for line in command_lines().values()
            if f"--gcs_server_port={port}" in line or head in line or second in line]
    assert not left, f"the cluster is stopped afterwards: {left[:1]}"


@pytest.mark.slow
def test_a_two_node_ray_cluster_runs_the_bench_with_the_code_shipped(tiny, tmp_path, two_node_cluster):
    address, env = two_node_cluster
    out = tmp_path / "cluster"
    elsewhere = tmp_path / "elsewhere"  # the driver runs from another folder; the nodes get the code from Ray
    elsewhere.mkdir()
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "bench", "--suite", "short", "--templates", "SS",
                           "--methods", "po", "--trials", "2", "--executor", "ray", "--ray-address", address,
                           "--jobs", "2", "--scenario-text", LOW_RES, "--out", str(out)], cwd=elsewhere, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    records = [json.loads(p.read_text()) for p in sorted((out / "trials").glob("*.json"))]
    assert len(records) == 2 and len({r["worker"]["node"] for r in records}) == 2  # one trial on each node
    for r in records:
        assert not Path(r["worker"]["code"]).is_relative_to(ROOT)  # the shipped copy, not this checkout
    local = {r["trial"]: r for r in read_csv(tiny / "results.csv") if r["trajectory"] == "SS" and r["method"] == "po"}
    for r in read_csv(out / "results.csv"):
        for key, value in r.items():
            if not is_timing(key) and key not in ("node", "commit"):
                assert value == local[r["trial"]][key], key


def test_bench_perf_targets_table_compares_each_figure_in_its_direction():
    from ts_drake.bench.perf_report import target_lines

    rows = {line.split(" | ")[0].strip("| "): line for line in target_lines(
        {"main job real-time factor": 0.6, "render, stereo pair [ms]": 11.0, "protocol wall [min]": 91.0})}
    assert rows["main job real-time factor"].endswith("| no |")  # >= 1.0
    assert rows["render, stereo pair [ms]"].endswith("| yes |")  # <= 12
    assert rows["protocol wall [min]"].endswith("| no |")  # <= 90
    assert not any("SLAM" in name for name in rows)  # figures not measured are left out


PARENT_OF_A_FRESH_PROCESS = """
import os, sys, time
sys.path.insert(0, {root!r})
from ts_drake.child_process import in_fresh_process

def sleeper(path):
    with open(path, "w") as f:
        f.write(str(os.getpid()))
    time.sleep(600)

if __name__ == "__main__":
    in_fresh_process(sleeper, sys.argv[1])
"""


def _running(pid):
    """Whether pid is a live process (not gone, not a zombie)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] != "Z"
    except (FileNotFoundError, IndexError):
        return False


def test_a_fresh_process_ends_with_its_parent(tmp_path):
    # A benchmark killed with SIGKILL must not leave its child simulating on (and skewing the next timing).
    script, pid_file = tmp_path / "parent.py", tmp_path / "child.pid"
    script.write_text(PARENT_OF_A_FRESH_PROCESS.format(root=str(ROOT)))
    parent = subprocess.Popen([sys.executable, str(script), str(pid_file)])
    deadline = time.monotonic() + 60
    while not (pid_file.exists() and pid_file.read_text()) and time.monotonic() < deadline:
        time.sleep(0.1)
    child = int(pid_file.read_text())
    assert _running(child)
    parent.kill()
    parent.wait()
    deadline = time.monotonic() + 10
    while _running(child) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _running(child)


def test_the_disturbance_suite_runs_every_condition_on_the_same_seeds():
    from ts_drake.bench.config import BenchConfig
    from ts_drake.bench.disturbance_suite import COMBINED, ORDER, UNDISTURBED, conditions, suite_trials

    trials = suite_trials(BenchConfig(trials=3))
    assert len(trials) == 3 * 2 * 12 * 4 and len({t.key for t in trials}) == len(trials)
    assert {t.condition for t in trials} == {UNDISTURBED, *ORDER, COMBINED}
    walkers = suite_trials(BenchConfig(trials=3, conditions=("walkers",)))  # the same trials, only those
    assert walkers == [t for t in trials if t.condition == "walkers"] and len(walkers) == 3 * 2 * 4
    assert {t.method for t in trials} == {"slam", "ts", "ts_po", "ts_plus"}
    assert {t.trajectory for t in trials} == {"STT", "LRU"}
    # A method without an estimator (po) runs only the conditions that act on the world and the plant.
    po = suite_trials(BenchConfig(methods=("po",), trials=1))
    assert {t.condition for t in po} == {UNDISTURBED, "walkers", "slippery", "textureless"} and len(po) == 2 * 4
    for template in ("STT", "LRU"):
        texts = conditions(template)
        base = load_scenario(None, f"{{method: ts, trajectory: {{name: {template}}}}}")
        for text in filter(None, texts.values()):
            layer_text(base, text)  # every condition is a valid scenario on its template
        combined = layer_text(base, texts[COMBINED]).disturbances
        assert combined.frame_drop_prob == 0.1 and combined.motion_blur and combined.slip_patches
        assert not combined.walkers and not combined.blackouts and not combined.textureless  # the severe ones
        blackout = layer_text(base, texts["blackout"]).disturbances.blackouts[0]
        assert blackout[1] - blackout[0] == pytest.approx(2.0)


def test_the_robustness_report_gives_ratios_to_the_undisturbed_seeds(tmp_path):
    from ts_drake.bench.robustness import ratio, robustness_chart, robustness_md

    def row(method, seed, condition, ale, failed=False):
        return {"trajectory": "STT", "method": method, "seed": float(seed), "condition": condition,
                "status": "done", "failed": failed, "failure_reason": "lost" if failed else "", "ale_cm": ale,
                "te_cm": 2 * ale, "time_lost_s": 0.5, "relocalisations": 1.0}

    rows = [row("ts", 0, "none", 1.0), row("ts", 1, "none", 3.0), row("ts", 0, "walkers", 4.0),
            row("ts", 1, "walkers", 9.0, failed=True), row("ts", 2, "walkers", 5.0)]
    # Only seed 0 completed in both: 4 / 1. Seed 1 failed disturbed; seed 2 has no undisturbed run.
    assert ratio(rows, "ts", "STT", "walkers", "ale_cm") == pytest.approx(4.0)
    assert ratio(rows, "ts", "STT", "none", "ale_cm") == pytest.approx(1.0)
    assert np.isnan(ratio(rows, "slam", "STT", "walkers", "ale_cm"))
    text = robustness_md(rows, ["command: test"])
    assert "| walkers | 4.00 |" in text and "| walkers | 1/3 |" in text and "seed 1 `walkers`: lost" in text
    assert "| walkers | 4.50 |" in text.split("## ALE [cm] (completed trials)")[1]  # not the failed seed's 9
    interrupted = {**row("ts", 3, "walkers", 1.0, failed=True), "status": "interrupted"}
    text_ = robustness_md(rows + [interrupted], ["command: test"])
    assert "| walkers | 1/3 |" in text_ and "seed 3 " not in text_  # still to run: no failure
    # Per seed: one pair (seed 0, 4 / 1; the TE ratio is 4 too), then a second seed with its own ratio (2 / 3).
    assert "## ALE ratio per seed (lowest-highest)" in text and text.count("| walkers | 4.00 |") == 3  # and TE
    assert "| walkers | 0.67-4.00 |" in robustness_md(rows + [row("ts", 1, "walkers", 2.0)], ["command: test"])
    assert "points made on walkers" not in text  # rows without the walker figures: no walker table
    assert "## Time lost beyond the blackouts [s] (largest)" in text
    blackout = [{**row("ts", seed, "blackout", 1.0), "time_lost_s": lost, "blackout_s": 2.0}
                for seed, lost in ((0, 2.0), (1, 2.4))]
    assert "| blackout | 0.40 |" in robustness_md(rows + blackout, ["command: test"])
    for r, made in zip(rows[2:], (300, 100, 200)):
        r.update(walker_points=made, walker_outliers_rejected=4, walker_points_left=0)
    text = robustness_md(rows, ["command: test"])
    assert "| points made on walkers | 200.00 |" in text and "| left in the map at the end | 0.00 |" in text
    assert "## SLAM ATE [cm] (mean)" in text and "off the ground" not in text  # rows without the check's count
    for r, off in zip(rows, (10, 20, 30, 40, 60)):
        r.update(off_ground_poses=off, slam_ate_cm=off / 10)
    text = robustness_md(rows, ["command: test"])
    assert "| walkers | 4.33 |" in text and "| walkers | 43.33 |" in text  # failed trials counted too
    (chart,) = robustness_chart(rows, tmp_path, ["command: test"])
    assert chart.stat().st_size > 10_000


def test_the_robustness_report_checks_the_targets():
    from ts_drake.bench.disturbance_suite import COMBINED, MILD
    from ts_drake.bench.robustness import robustness_md

    def row(method, condition, ale, seed=0, status="done", failed=False, lost=0.0, blackout=0.0):
        return {"trajectory": "LRU", "method": method, "seed": float(seed), "condition": condition, "status": status,
                "failed": failed, "failure_reason": "lost" if failed else "", "ale_cm": ale, "te_cm": ale,
                "time_lost_s": lost, "blackout_s": blackout}

    def targets(rows):
        return robustness_md(rows, ["command: test"]).split("## Targets")[1]

    rows = [row("ts", "none", 1.0), *(row("ts", c, 1.5) for c in MILD[:-1])]
    assert "| ts | LRU | 1.50 | frame_drops | 6 of 8 | 0 | <= 2 | so far |" in targets(rows)
    rows.append(row("ts", COMBINED, 1.9))
    assert "| ts | LRU | 1.90 | mild_combined | 7 of 8 | 0 | <= 2 | so far |" in targets(rows)
    rows.append(row("ts", MILD[-1], 1.2))
    assert "| ts | LRU | 1.90 | mild_combined | 8 of 8 | 0 | <= 2 | yes |" in targets(rows)
    # Another seed in the folder that these conditions have not run yet: open again.
    assert "| 8 of 8 | 0 | <= 2 | so far |" in targets(rows + [row("ts", "none", 1.0, seed=1)])
    rows[-1] = row("ts", MILD[-1], 2.5)  # the slippery floor: above the target
    assert "| ts | LRU | 2.50 | slippery | 8 of 8 | 0 | <= 2 | no |" in targets(rows)
    # Above it with a seed still to run, whose trials can bring the mean back: not final.
    assert "| 2.50 | slippery | 8 of 8 | 0 | <= 2 | no so far |" in targets(rows + [row("ts", "none", 1.0, seed=1)])
    rows[-1] = row("ts", MILD[-1], 1.0, status="interrupted", failed=True)  # still to run: open
    assert "| ts | LRU | 1.90 | mild_combined | 7 of 8 | 0 | <= 2 | so far |" in targets(rows)
    rows[-1] = row("ts", MILD[-1], 1.0, failed=True)  # a failed trial misses it whatever the ratios
    assert "| ts | LRU | 1.90 | mild_combined | 7 of 8 | 1 | <= 2 | no |" in targets(rows)
    # Without a single ratio (its undisturbed run failed), the row still says so.
    lone = [row("ts", "none", 1.0, failed=True), row("ts", COMBINED, 1.0)]
    assert "| ts | LRU | — | — | 0 of 8 | 1 | <= 2 | no |" in targets(lone)
    # slam has no mild target; ts_plus has 1.5 (issue 17).
    rows += [row("slam", "none", 1.0), row("slam", COMBINED, 9.0), row("ts_plus", "none", 1.0),
             row("ts_plus", COMBINED, 1.6)]
    text = targets(rows)
    assert "| slam | LRU | 9.00" not in text
    assert "| ts_plus | LRU | 1.60 | mild_combined | 1 of 8 | 0 | <= 1.5 | no so far |" in text
    # The hard ones: recovered within 1 s of light (2.6 s lost in a 2 s blackout) or not (3.5 s), and a crash.
    rows += [row("ts", "blackout", 1.0, lost=2.6, blackout=2.0),
             row("slam", "blackout", 1.0, lost=3.5, blackout=2.0),
             row("ts_po", "textureless", 1.0, status="crashed", failed=True)]
    text = targets(rows)
    assert "| ts | LRU | blackout | 1 of 1 | 0.60 | yes |" in text
    assert "| slam | LRU | blackout | 1 of 1 | 1.50 | no |" in text
    assert "| ts_po | LRU | textureless | 0 of 1 | 0.00 | no |" in text
    assert "Crashed trials: 1 of 16. LRU ts_po seed 0 `textureless`: lost. Interrupted, to run again" in text
    # A method without a SLAM reports no time lost: no verdict on the recovery, unless it failed.
    po = [{**row("po", "blackout", 1.0), "time_lost_s": None}, {**row("po", "textureless", 1.0, failed=True),
                                                                 "time_lost_s": None}]
    text = targets(rows + po)
    assert "| po | LRU | blackout | 1 of 1 | — | — |" in text and "| po | LRU | textureless | 0 of 1 | — | no |" in text


def test_the_ablation_runs_each_option_alone_on_development_seeds_only():
    from ts_drake.bench.ablation_suite import DEV_SEED, ONLY_ON, REFERENCE, VARIANTS, suite_trials
    from ts_drake.bench.config import BenchConfig
    from ts_drake.bench.trials import trial_scenario

    trials = suite_trials(BenchConfig(trials=5))  # each variant, then the registered ts_plus on all nine templates
    assert len(trials) == 5 * (9 * (len(VARIANTS) - len(ONLY_ON)) + 2 * len(ONLY_ON)) + 5 * 9
    assert len({t.key for t in trials}) == len(trials)
    assert {t.seed for t in trials} == set(range(DEV_SEED, DEV_SEED + 5)) and min(t.seed for t in trials) >= 100
    assert {t.method for t in trials} == {"ts"} and {t.condition for t in trials} == {*VARIANTS, "ts_plus"}
    assert suite_trials(BenchConfig(trials=5, conditions=("ts", "frame_drops"))) == [t for t in trials
                                                                if t.condition in ("ts", "frame_drops")]
    by_variant = {t.condition: trial_scenario(t) for t in trials if t.trajectory == "STT" and t.seed == DEV_SEED}
    paper = by_variant[REFERENCE]
    assert not paper.servo.linear_velocity and paper.servo.weighting == "none" and paper.slam.motion_prior == \
        "constant_velocity"
    assert by_variant["linear_velocity"].servo.linear_velocity
    assert by_variant["weighting_tukey"].servo.weighting == "tukey"
    assert by_variant["frame_drops_commanded"].slam.motion_prior == "commanded"
    assert by_variant["frame_drops_commanded"].disturbances.frame_drop_prob == 0.1


def test_the_ablation_report_gives_ratios_to_ts_on_the_same_seeds(tmp_path):
    from ts_drake.bench.ablation_suite import (
        ONLY_ON,
        VARIANTS,
        ablation_chart,
        ablation_md,
        templates,
        trials_missing_for_the_choice,
    )

    def row(template, seed, condition, ale, failed=False):
        return {"trajectory": template, "method": "ts", "seed": float(seed), "condition": condition, "status": "done",
                "failed": failed, "failure_reason": "lost" if failed else "", "ale_cm": ale, "te_cm": 2 * ale,
                "acs": 0.2, "slam_ate_cm": 3 * ale, "slam_drift_pct": 0.1, "time_lost_s": 0.0}

    rows = [row("STT", 100, "ts", 1.0), row("STT", 101, "ts", 3.0), row("LRU", 100, "ts", 2.0),
            row("STT", 100, "linear_velocity", 0.5), row("STT", 101, "linear_velocity", 1.5),
            row("LRU", 100, "linear_velocity", 3.0, failed=True),
            row("STT", 100, "frame_drops", 2.0), row("STT", 100, "frame_drops_commanded", 1.0)]
    text = ablation_md(rows, ["command: test"])
    # Short suite: (0.5 + 1.5) / (1 + 3); long: LRU failed, no pair. The commanded prior is compared with
    # the same drops under the constant-velocity one.
    assert "| linear_velocity | 0.50 | — | 0.50 | — |" in text and "| frame_drops | 2.00 |" in text
    assert "| frame_drops_commanded | 0.50 |" in text and "`linear_velocity`: lost" in text
    # Means of the completed runs: linear_velocity's short ALE 1.0, TE 2.0, ACS 0.2, one of three failed, no
    # weights or prediction, SLAM ATE 3.0, drift 0.1 %, no time lost.
    assert "| linear_velocity | 1.00 | 2.00 | 0.20 | — | — | — | 1/3 | — | — | 3.00 | 0.10 | 0.00 |" in text
    # Part of the ablation: the rule waits for all of it (seeds 100-104, every variant and template).
    assert "Not made yet: " in text and "`ts_plus` = `ts` with" not in text
    full = [row(name, 100 + k, v, 1.0 if v == "ts" else 0.9) for k in range(5) for name in templates()
            for v in VARIANTS if name in ONLY_ON.get(v, (name,))]
    assert trials_missing_for_the_choice(full) == []
    text = ablation_md(full, ["command: test"])
    assert "Not made yet" not in text and "`ts_plus` = `ts` with" in text
    assert "1. linear_velocity: TE ratios (short, long) 0.900, 0.900" in text
    interrupted = [dict(full[0], status="interrupted")] + full[1:]
    assert trials_missing_for_the_choice(interrupted) == [(full[0]["trajectory"], 100, full[0]["condition"])]
    (chart,) = ablation_chart(rows, tmp_path, ["command: test"])
    assert chart.stat().st_size > 10_000


@pytest.mark.slow
def test_a_bench_writes_no_mcap_log_unless_its_scenario_text_asks(tiny, tmp_path):
    assert not (tiny / "mcap").exists()
    out = tmp_path / "asked"
    bench("--suite", "short", "--templates", "SS", "--methods", "po", "--trials", "1", "--scenario-text",
          "{outputs: {mcap: true}}", "--out", str(out))
    from mcap.reader import make_reader

    with open(out / "mcap" / "SS-po-0.mcap", "rb") as f:
        counts = make_reader(f).get_summary().statistics.channel_message_counts
    row = read_csv(out / "results.csv")[0]
    assert sum(counts.values()) > 3 * round(float(row["sim_time_s"]) / 0.01)  # the poses, at least


@pytest.mark.slow
def test_report_only_rewrites_a_disturbance_folders_report_from_its_records(tmp_path):
    # A disturbance folder's conditions include frame_drops, also an ablation variant's name: its report is
    # still the robustness one. --report-only runs nothing and needs a bench folder.
    from ts_drake.bench.store import ResultStore
    from ts_drake.bench.trials import Trial

    store = ResultStore(tmp_path / "dist")
    store.open("", resume=False)
    for condition, ale in (("none", 1.0), ("frame_drops", 1.5)):
        store.record(Trial("ts", "STT", 0, "", condition), "done",
                     {"failed": False, "failure_reason": "", "ale_cm": ale, "te_cm": 2 * ale})
    os.close(store._lock_fd)  # the lock is held until its process ends; the CLI below is another process
    done = bench("--report-only", "--out", str(tmp_path / "dist"))
    assert (tmp_path / "dist" / "robustness.md").exists() and not (tmp_path / "dist" / "ablation.md").exists()
    assert "| frame_drops | 1.50 |" in (tmp_path / "dist" / "robustness.md").read_text()
    assert "ts,STT" not in done.stderr and (tmp_path / "dist" / "results.csv").exists()
    # Its header names what ran the trials (no runs.json here: unknown) and what rewrote the report.
    head = (tmp_path / "dist" / "results.csv").read_text().splitlines()[:3]
    assert head[0] == "# command: unknown"
    assert head[2].startswith("# report: rewritten by `ts-drake bench --report-only")
    refused = bench("--report-only", "--out", str(tmp_path / "empty"), check=False)
    assert refused.returncode == 2 and "holds no bench results" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1 and not (tmp_path / "empty").exists()


def test_the_rule_chooses_ts_plus_from_the_suite_ratios():
    # Synthetic ablation rows, one seed per template; each variant's effect is a factor on ts's figures.
    from ts_drake.bench.ablation_suite import ONLY_ON, choose_ts_plus, templates
    from ts_drake.bench.protocol import templates_of

    effects = {  # variant: (ALE, TE, ACS, SLAM prediction) factors, on the (short, long) suites
        "ts": ((1, 1, 1, 1), (1, 1, 1, 1)),
        "linear_velocity": ((1.04, 0.5, 1, 1), (0.9, 0.6, 1, 1)),  # in: TE lower, ALE within 5 %
        "weighting_depth": ((0.95, 1, 1, 1), (1.06, 1, 1, 1)),  # mean 1.005, and 1.06 > 1.05
        "weighting_huber": ((0.97, 1, 1, 1), (0.99, 1, 1, 1)),  # the lowest mean, 0.98: in
        "weighting_tukey": ((0.90, 1, 1, 1), (1.10, 1, 1, 1)),  # mean 1.0
        "smoothing_0.1": ((1.0, 1, 0.5, 1), (1.1, 1, 0.5, 1)),  # out: ALE 10 % up on the long suite
        "latency_compensation": ((0.99, 1, 1, 1), (1.0, 1, 1, 1)),  # in: mean 0.995
        "motion_prior_commanded": ((1, 1, 1, 0.8), (1, 1, 1, 0.8)),  # out below: no gain under drops
        "frame_drops": ((1, 1, 1, 1), (1, 1, 1, 1)),
        "frame_drops_commanded": ((1, 1, 1, 1.2), (1, 1, 1, 1.2)),
    }
    short = set(templates_of("short"))
    rows = []
    for variant, (on_short, on_long) in effects.items():
        for template in ONLY_ON.get(variant, templates()):
            f = on_short if template in short else on_long
            rows.append({"trajectory": template, "method": "ts", "seed": 100.0, "condition": variant,
                         "status": "done", "failed": False, "ale_cm": 1.0 * f[0], "te_cm": 2.0 * f[1],
                         "acs": 0.2 * f[2], "slam_prediction_cm_median": 0.5 * f[3]})
    overrides, reasons = choose_ts_plus(rows)
    assert overrides == {"servo": {"linear_velocity": True, "weighting": "huber", "latency_compensation": True}}
    assert len(reasons) == 5 and reasons[2].endswith("out (ACS below 1 on both, ALE at most 1.05 on both)")
    # With the commanded prior better under drops as well, it enters the SLAM's section.
    for r in rows:
        if r["condition"] == "frame_drops_commanded":
            r["slam_prediction_cm_median"] = 0.4
    assert choose_ts_plus(rows)[0]["slam"] == {"motion_prior": "commanded"}
    # An option that fails a run ts completes never enters, whatever its ratios over the other runs; among the
    # weightings, the next lowest that fails nothing then has to meet the rule (Tukey's mean 1.0 does not).
    for r in rows:
        if r["condition"] in ("linear_velocity", "weighting_huber") and r["trajectory"] == "LRU":
            r["failed"] = True
    overrides, reasons = choose_ts_plus(rows)
    assert overrides == {"servo": {"latency_compensation": True}, "slam": {"motion_prior": "commanded"}}
    assert reasons[0].endswith("it failed 1 runs that ts completed: out") and "(huber; it failed 1 runs" in reasons[1]


def test_the_ablation_runs_the_registered_ts_plus_as_a_variant_of_ts():
    from ts_drake.bench.ablation_suite import DEV_SEED, VARIANTS, suite_trials
    from ts_drake.bench.config import BenchConfig
    from ts_drake.bench.trials import trial_scenario

    trials = [t for t in suite_trials(BenchConfig(trials=2)) if t.condition == "ts_plus"]
    assert len(trials) == 2 * 9 and {t.method for t in trials} == {"ts"} and {t.seed for t in trials} == {
        DEV_SEED, DEV_SEED + 1}
    scenario = trial_scenario(trials[0])
    assert (scenario.servo.weighting, scenario.servo.smoothing_s, scenario.slam.motion_prior) == ("depth", 0.1,
                                                                                                  "commanded")
    assert not scenario.servo.linear_velocity and not scenario.servo.latency_compensation
    assert "ts_plus" not in VARIANTS


def test_the_protocol_runs_every_method_where_it_can_and_ts_plus_everywhere():
    from ts_drake.bench import disturbance_suite
    from ts_drake.bench.config import BenchConfig
    from ts_drake.bench.protocol import protocol_trials

    def methods_on(trials, template):
        return sorted({t.method for t in trials if t.trajectory == template})

    trials = protocol_trials("all", trials=1)
    assert methods_on(trials, "SS") == ["po", "slam", "ts", "ts_plus", "ts_po", "vs_plus"]
    assert methods_on(trials, "LZZ") == ["po", "slam", "ts", "ts_plus", "ts_po"]  # VS+ only where the paper ran it
    disturbed = disturbance_suite.suite_trials(BenchConfig(trials=3))
    assert len([t for t in disturbed if t.method == "ts_plus"]) == 3 * 2 * 12


def test_the_summary_headline_gives_suite_averages_beside_the_papers():
    from ts_drake.bench.protocol import templates_of
    from ts_drake.bench.report import summary_md

    def row(method, template, ale, failed=False, distance=4.6):
        return {"trajectory": template, "method": method, "trial": 0.0, "seed": 0.0, "status": "done",
                "failed": failed, "failure_reason": "", "ale_cm": ale, "te_cm": 2 * ale, "acs": 0.1,
                "servo_distance_m": distance}

    names = templates_of("short")
    rows = [row("po", n, 1.0 + i) for i, n in enumerate(names)]  # template means 1-5: average 3
    rows += [row("vs_plus", n, 0.5, failed=True, distance=0.2 + 0.1 * i) for i, n in enumerate(names)]
    rows += [row("ts_plus", n, 0.5) for n in names[1:]]  # SS missing: no suite average
    text = summary_md(rows, ["command: test"])
    # The paper's PO short averages: ALE 0.714, TE 2.136, ACS 0.174.
    assert "| short | ALE cm | 3.00 / 0.71 | failed 5 of 5, after 0.40 m | — |" in text
    assert "|  | TE cm | 6.00 / 2.14 | failed 5 of 5, after 0.40 m | — |" in text
    assert "|  | ACS | 0.100 / 0.174 | failed 5 of 5, after 0.40 m | — |" in text
    assert "| long |" not in text


def test_the_reports_name_the_processors_when_the_trials_ran_on_several(tmp_path):
    from ts_drake.bench.report import stats_md, summary_md
    from ts_drake.bench.store import ResultStore

    store = ResultStore(tmp_path / "bench")
    store.open("", resume=False)
    metrics = {"failed": False, "failure_reason": "", "ale_cm": 1.0, "te_cm": 2.0, "acs": 0.1}
    for seed, cpu in ((0, "Intel Xeon"), (1, "AMD EPYC"), (2, "AMD EPYC")):
        store.record(Trial("po", "SS", seed), "done", metrics, worker={"node": "vm", "cpu": cpu, "code": "x"})
    store.record(Trial("po", "SWT", 0), "done", metrics)  # an old record without its worker
    rows = store.rows()
    assert [r.get("cpu") for r in rows] == ["Intel Xeon", "AMD EPYC", "AMD EPYC", None]
    store.write_csv(["command: test"])
    assert [r["cpu"] for r in read_csv(store.dir / "results.csv")] == ["Intel Xeon", "AMD EPYC", "AMD EPYC", None]
    line = "more than one processor: AMD EPYC (2 trials), Intel Xeon (1 trial)"
    assert line in summary_md(rows, ["command: test"]) and line in stats_md(rows, ["command: test"])
    one = [r for r in rows if r.get("cpu") != "Intel Xeon"]
    assert "processor" not in summary_md(one, ["command: test"])


def test_the_paired_scatter_draws_only_the_runs_both_methods_completed(tmp_path):
    from ts_drake.bench.plots import paired_scatter

    def row(method, template, seed, ale, status="done"):
        return {"trajectory": template, "method": method, "trial": float(seed), "seed": float(seed), "status": status,
                "failed": False, "failure_reason": "", "ale_cm": ale, "te_cm": 2 * ale, "acs": 0.1}

    rows = [row("ts", "SS", 0, 1.0), row("ts_plus", "SS", 1, 0.5), row("ts_plus", "LRU", 0, 0.5, "interrupted"),
            row("ts", "LRU", 0, 2.0)]
    assert paired_scatter(rows, tmp_path, ["command: test"]) == []  # no (template, seed) pairs up
    rows.append(row("ts_plus", "SS", 0, 0.8))
    (chart,) = paired_scatter(rows, tmp_path, ["command: test"], bounds={"ale_cm": (0.8, ("short", "long"))})
    assert chart.name == "ts_plus_vs_ts.png" and chart.stat().st_size > 10_000


def test_the_summary_checks_ts_plus_targets_against_ts_and_po():
    from ts_drake.bench.protocol import templates_of
    from ts_drake.bench.report import summary_md

    def row(method, template, ale, te, acs, failed=False):
        return {"trajectory": template, "method": method, "trial": 0.0, "seed": 0.0, "status": "done",
                "failed": failed, "failure_reason": "", "ale_cm": ale, "te_cm": te, "acs": acs}

    rows = []
    for n in templates_of("long"):
        rows += [row("po", n, 1.0, 2.0, 0.10), row("ts", n, 2.0, 5.0, 0.20), row("ts_plus", n, 1.5, 2.5, 0.16)]
    text = summary_md(rows, ["command: test"])
    # ALE 1.5 / 2 = 0.75 (<= 0.8), TE 2.5 / 5 = 0.5 (<= 0.6), ACS 0.16 / 0.10 = 1.6 (> 1.5).
    assert "| ALE | 1.500 | ts 2.000 | 0.75 | <= 0.8 | 0 | yes |" in text
    assert "| TE | 2.500 | ts 5.000 | 0.50 | <= 0.6 | 0 | yes |" in text
    assert "| ACS | 0.160 | po 0.100 | 1.60 | <= 1.5 | 0 | no |" in text
    # A seed that ts ran and ts_plus has not: open.
    more = rows + [{**row("ts", "LRU", 2.0, 5.0, 0.20), "seed": 1.0}]
    assert "| ALE | 1.500 | ts 2.000 | 0.75 | <= 0.8 | 0 | so far |" in summary_md(more, ["command: test"])
    # A failed ts_plus trial misses every target, whatever the completed ones give.
    failing = rows + [{**row("ts_plus", "LRU", 9.0, 9.0, 0.2, failed=True), "seed": 1.0}]
    assert "| ALE | 1.500 | ts 2.000 | 0.75 | <= 0.8 | 1 | no |" in summary_md(failing, ["command: test"])
    # One template's ts_plus all failed: no suite average, and the target is missed.
    rows = [r for r in rows if not (r["method"] == "ts_plus" and r["trajectory"] == "LZZ")]
    rows.append(row("ts_plus", "LZZ", 9.0, 9.0, 0.2, failed=True))
    assert "| ALE | — | ts 2.000 | — | <= 0.8 | 1 | no |" in summary_md(rows, ["command: test"])
    # No verdict on a folder that holds only some of the suite's templates (--templates LRU).
    some = [r for r in rows if r["trajectory"] == "LRU"]
    assert "| ALE | — | ts — | — | <= 0.8 | 0 | — |" in summary_md(some, ["command: test"])
    # The short suite has no TE target; without ts_plus rows there is no targets section.
    short = [row(m, n, 1.0, 1.0, 0.1) for n in templates_of("short") for m in ("po", "ts", "ts_plus")]
    text = summary_md(short, ["command: test"])
    assert "| ALE | 1.000 | ts 1.000 | 1.00 | <= 0.8 | 0 | no |" in text and "| TE |" not in text
    assert "TS+'s targets" not in summary_md([r for r in short if r["method"] != "ts_plus"], ["command: test"])


def test_every_suite_is_a_record_of_the_one_registry_and_its_trials_are_valid_scenarios(tmp_path):
    """Suites are data: each names its templates and conditions, makes its trials from a BenchConfig, and every
    trial's scenario loads (a condition's layer is a valid scenario on its template, for each method)."""
    from test_fair_suite import write_gain_choice

    from ts_drake.bench.config import BenchConfig
    from ts_drake.bench.suites import SUITES
    from ts_drake.bench.sweeps import gain_of, replenishment_of

    assert set(SUITES) == {"short", "long", "all", "fair", "disturbances", "ablation", "gains", "gain_choice",
                           "replenishment", "slam"}
    choice = write_gain_choice(tmp_path / "gain_choice")
    for name, suite in SUITES.items():
        trials = suite.trials(BenchConfig(suite=name, trials=1, gains_from=choice if name == "fair" else None))
        assert trials and len({t.key for t in trials}) == len(trials), name
        assert {t.trajectory for t in trials} <= set(suite.templates), name
        assert {t.condition for t in trials} == (set(suite.conditions) or {""}), name
    gains = SUITES["gains"].trials(BenchConfig(suite="gains", trials=1, methods=("po", "ts"), templates=("SS",)))
    by = {(t.method, t.condition): trial_scenario(t) for t in gains}
    assert by[("po", "k4")].pose_controller.k_y == by[("po", "k4")].pose_controller.k_theta == 4.0
    assert by[("ts", "k4")].servo.gain == 4.0 and by[("ts", "k4")].pose_controller.k_y == 1.0
    assert by[("po", "k4_no_slip")].plant.slip_std == 0.0 and by[("po", "k4")].plant.slip_std == 0.015
    assert gain_of("k0.5_no_slip") == (0.5, False) and gain_of("k7") == (7.0, True)
    replenish = {t.condition: trial_scenario(t) for t in SUITES["replenishment"].trials(
        BenchConfig(suite="replenishment", trials=1, templates=("LRU",)))}
    assert (replenish["tau5"].replenishment.threshold, replenish["tau5"].replenishment.horizon_s) == (5, None)
    assert (replenish["tau20_h2"].replenishment.threshold, replenish["tau20_h2"].replenishment.horizon_s) == (20, 2.0)
    assert replenishment_of("tau10_h2") == (10, 2.0)
    slam = SUITES["slam"].trials(BenchConfig(suite="slam", trials=2))
    assert {t.method for t in slam} == {"slam"} and len(slam) == 2 * 4
    # The gain choice: each method over its own controller's grid, on the seeds asked for.
    choice = SUITES["gain_choice"].trials(BenchConfig(suite="gain_choice", first_trial=100, trials=101))
    grids = {m: sorted(float(t.condition[1:]) for t in choice if t.method == m and t.trajectory == "SS")
             for m in ("po", "slam", "ts", "ts_po")}
    assert grids["po"] == grids["slam"] == [0.5, 1, 2, 4, 7] and grids["ts"] == grids["ts_po"] == [1, 2, 4, 7, 10]
    assert {t.seed for t in choice} == {100} and len(choice) == 9 * 4 * 5
    by = {(t.method, t.trajectory, t.condition): t for t in choice}
    assert trial_scenario(by[("slam", "LRU", "k0.5")]).pose_controller.k_y == 0.5
    ts_po, ts = (trial_scenario(by[(m, "SS", "k10")]) for m in ("ts_po", "ts"))
    assert ts_po.servo.gain == 10.0 and ts.plant.slip_std == 0.015  # with the slip


def test_the_gain_rule_takes_the_lowest_ale_without_failures_within_the_acs_limit():
    from ts_drake.bench.gain_choice import choose

    # {gain: (ALE, TE, ACS, failed, trials)}; the paper's gain is 1 (its ACS 0.1: the limit is 0.2).
    figures = {0.5: (0.90, 1, 0.05, 0, 27), 1.0: (0.80, 1, 0.10, 0, 27), 2.0: (0.60, 1, 0.15, 0, 27),
               4.0: (0.40, 1, 0.25, 0, 27), 7.0: (0.30, 1, 0.12, 2, 27)}
    assert choose(figures, 1.0)[0] == 2.0  # 4: ACS over the limit; 7: a failure
    tie = {**figures, 0.5: (0.605, 1, 0.05, 0, 27)}
    assert choose(tie, 1.0)[0] == 0.5 and "tied" in choose(tie, 1.0)[1]  # within 0.01 cm: nearer the paper's
    nothing = {g: (a, t, c, 1, n) for g, (a, t, c, _, n) in figures.items()}
    assert choose(nothing, 1.0) == (1.0, "no gain without failures and within the ACS limit: the paper's kept")
    assert choose({2.0: figures[2.0]}, 1.0)[0] == 1.0  # no trials at the paper's gain: kept
    # The report reads the figures from the rows and marks the choice.
    from ts_drake.bench.gain_choice import chosen_gains, gain_choice_md

    rows = [{"method": "po", "condition": f"k{g:g}", "status": "done", "failed": f[3] > 0 and seed < f[3],
             "ale_cm": f[0], "te_cm": f[1], "acs": f[2], "seed": 100 + seed, "trajectory": "SS"}
            for g, f in figures.items() for seed in range(3)]
    assert chosen_gains(rows) == {"po": 2.0}
    text = gain_choice_md(rows, ["command: test"])
    assert "## po: 2 (paper: 1), provisional: 3 of 27 trials a gain" in text and "| 2 **chosen** | 0.600 |" in text
    assert "| 7 | 0.300 | 1.00 | 0.120 | 2 of 3 |" in text


@pytest.mark.slow
def test_a_sweep_runs_as_a_suite_with_its_records_resume_and_report(tmp_path):
    """--suite gains: each gain a condition with its own record; bench.json names the suite, so --report-only
    writes the gain table (not the protocol's), and its figures are the trials' means."""
    out = tmp_path / "gains"
    args = ["--suite", "gains", "--templates", "SS", "--conditions", "k1", "k4", "k4_no_slip", "--trials", "1"]
    bench(*args, "--out", str(out))
    assert json.loads((out / "bench.json").read_text())["suite"] == "gains"
    rows = {r["condition"]: r for r in read_csv(out / "results.csv")}
    assert set(rows) == {"k1", "k4", "k4_no_slip"} and all(r["method"] == "po" for r in rows.values())
    assert rows["k4"]["ale_cm"] < rows["k1"]["ale_cm"]  # the stiffer loop rejects more of the slip
    assert rows["k4_no_slip"]["ale_cm"] < rows["k4"]["ale_cm"]
    table = (out / "gains.md").read_text()
    assert f"| 4 | on | {rows['k4']['ale_cm']:.3f} |" in table and (out / "ale_vs_gain.png").stat().st_size > 1000
    assert not (out / "summary.md").exists()
    (out / "gains.md").unlink()
    bench("--report-only", "--out", str(out))
    def body(text):  # the header comments say which command wrote the file
        return [line for line in text.splitlines() if not line.startswith("<!--")]

    assert body((out / "gains.md").read_text()) == body(table)
    done = bench(*args, "--out", str(out), "--resume")
    assert "3 already done, 0 to run" in done.stderr
    refused = bench("--suite", "short", "--templates", "SS", "--methods", "po", "--trials", "1", "--out", str(out),
                    "--resume", check=False)
    assert refused.returncode == 2 and "holds results of --suite gains" in refused.stderr
