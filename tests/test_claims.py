"""The analysis plan's claims table (ts_drake/bench/claims.py) on rows whose answers are known: the paired
difference and its interval, Holm's correction, failures in the Wilcoxon test and in the verdict."""

import zlib

import numpy as np
import pytest
from scipy import stats

from ts_drake.bench.claims import (
    CLAIMS,
    DISTURBANCE_CLAIMS,
    both_ways_lines,
    claims_md,
    disturbance_claims_lines,
    evaluate_claim,
    evaluate_family,
    holm,
)
from ts_drake.bench.disturbance_suite import COMBINED, ORDER, TEMPLATES, UNDISTURBED
from ts_drake.trajectory.templates import LONG, SHORT


def _rows(ale, failed=()):
    """Rows of every method on every template and seeds 0-4: ale(method, template, seed) -> ALE cm."""
    return [{"method": m, "trajectory": t, "seed": s, "status": "done", "condition": "",
             "failed": (m, t, s) in failed, "ale_cm": ale(m, t, s), "servo_distance_m": 0.4}
            for m in ("po", "slam", "ts", "ts_po", "ts_plus") for t in SHORT + LONG for s in range(5)]


def noise(m, t, s):
    """A fixed small error of each trial (seeded by its name: Python's hash of text differs between runs)."""
    return np.random.default_rng(zlib.crc32(f"{m}-{t}-{s}".encode())).normal(0.0, 0.05)


def test_holm_is_the_step_down_correction():
    assert np.allclose(holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02])
    adjusted = holm([0.2, np.nan, 0.01])
    assert np.isnan(adjusted[1]) and np.allclose(adjusted[[0, 2]], [0.4, 0.03])  # an untested claim still counts


def test_a_known_difference_is_found_with_its_interval_and_the_papers_sign():
    # ts 0.5 cm below slam everywhere, plus noise; every other method equal to ts.
    rows = _rows(lambda m, t, s: 1.0 + (0.5 if m == "slam" else 0.0) + noise(m, t, s))
    results = {r.claim.name: r for r in evaluate_family(rows)}
    c1 = results["C1"]
    d = [next(r["ale_cm"] for r in rows if (r["method"], r["trajectory"], r["seed"]) == ("ts", t, s))
         - next(r["ale_cm"] for r in rows if (r["method"], r["trajectory"], r["seed"]) == ("slam", t, s))
         for t in SHORT for s in range(5)]
    assert c1.pairs == 25 and c1.mean == pytest.approx(np.mean(d)) and c1.low < -0.5 < c1.high
    assert c1.p == pytest.approx(stats.ttest_1samp(d, 0).pvalue)
    assert c1.verdict == results["C2"].verdict == "as in the paper"
    assert results["C5"].verdict == "not resolved"  # ts and po equal
    raw = [r.p for r in results.values()]
    assert [r.holm_p for r in results.values()] == pytest.approx(list(holm(raw)), nan_ok=True)


def test_the_opposite_sign_is_unlike_the_paper_and_a_claim_without_a_direction_says_lower():
    rows = _rows(lambda m, t, s: 1.0 + (0.5 if m == "ts" else 0.0) + noise(m, t, s))  # ts above all
    results = {r.claim.name: r for r in evaluate_family(rows)}
    assert results["C1"].verdict == "unlike the paper"  # the paper has ts below slam
    assert results["C3"].verdict == "lower"  # ts_po - ts: no direction in the paper


def test_failures_drop_their_pairs_count_against_their_method_and_can_undo_a_claim():
    failed = {("ts", t, s) for t in SHORT for s in (0, 1, 2)}  # ts fails 15 of its 25 short trials
    rows = _rows(lambda m, t, s: 1.0 + (0.5 if m == "slam" else 0.0) + noise(m, t, s), failed)
    c1 = evaluate_claim(CLAIMS[0], rows)
    assert (c1.pairs, c1.dropped, c1.failures) == (10, 15, (15, 0))
    # Over the completed pairs ts is lower; in the Wilcoxon test its 15 failures are its pairs' worst outcomes,
    # which outweigh the 10 pairs it wins (signed ranks 11-25 against 1-10): significant the other way.
    same_ranks = [*-np.arange(1.0, 11.0), *[30.0] * 15]
    assert c1.p < 1e-6 and c1.mean < 0 and c1.wilcoxon_p == pytest.approx(stats.wilcoxon(same_ranks).pvalue)
    c1_verdict = {r.claim.name: r.verdict for r in evaluate_family(rows)}["C1"]
    assert c1_verdict == "not resolved"  # ts would be lower, but it fails more than slam


def test_the_table_prints_every_claim_and_vs_plus():
    rows = _rows(lambda m, t, s: 1.0 + noise(m, t, s))
    rows += [{"method": "vs_plus", "trajectory": t, "seed": 0, "status": "done", "condition": "", "failed": True,
              "ale_cm": 3.0, "servo_distance_m": d} for t, d in zip(SHORT, (0.2, 0.3, 0.4, 0.5, 1.6))]
    text = claims_md(rows, ["command: test"])
    assert all(f"| {c.name} | {c.suite} | {c.first} - {c.second} |" in text for c in CLAIMS)
    assert sum(line.startswith("| C") for line in text.splitlines()) == len(CLAIMS)
    assert "failed 5 of 5 trials; servoed median 0.40 m (range 0.20-1.60)" in text


def test_a_pair_on_two_processor_classes_is_dropped_and_counted_and_the_classes_are_named():
    rows = _rows(lambda m, t, s: 1.0 + (0.5 if m == "slam" else 0.0) + noise(m, t, s))
    for r in rows:
        r["cpu"] = "Intel Xeon, AVX2" if (r["method"], r["seed"]) == ("slam", 4) else "AMD EPYC, AVX-512"
    c1 = evaluate_claim(CLAIMS[0], rows)
    assert (c1.pairs, c1.dropped, c1.mixed, c1.processors) == (20, 5, 5, ("AMD EPYC, AVX-512",))
    assert "| 20 (5) | AMD EPYC, AVX-512; 5 on two, dropped |" in claims_md(rows, [])


def _disturbance_rows(ale, failed=()):
    """Rows of ts and slam on the suite's templates, seeds 0-2, under every condition:
    ale(method, template, seed, condition) -> ALE cm."""
    return [{"method": m, "trajectory": t, "seed": s, "status": "done", "condition": c, "cpu": "AMD EPYC, AVX-512",
             "failed": (m, t, s, c) in failed, "ale_cm": ale(m, t, s, c)}
            for m in ("ts", "slam") for t in TEMPLATES for s in range(3)
            for c in (UNDISTURBED, *ORDER, COMBINED)]


def test_a_disturbance_claim_tests_the_difference_of_log_ale_ratios_and_says_which_degrades_less():
    # Undisturbed ALE differs by seed; a blackout doubles slam's ALE and multiplies ts's by 1.2 (with noise).
    def ale(m, t, s, c):
        factor = {"ts": 1.2, "slam": 2.0}[m] if c == "blackout" else 1.0
        return (1.0 + s) * factor * np.exp(noise(m, t, f"{s}{c}"))

    rows = _disturbance_rows(ale)
    results = {r.claim.condition: r for r in evaluate_family(rows, DISTURBANCE_CLAIMS)}
    assert len(results) == 11 and set(results) == {*ORDER, COMBINED}
    blackout = results["blackout"]
    d = [np.log(ale("ts", t, s, "blackout") / ale("ts", t, s, UNDISTURBED))
         - np.log(ale("slam", t, s, "blackout") / ale("slam", t, s, UNDISTURBED)) for t in TEMPLATES for s in range(3)]
    assert blackout.pairs == 6 and blackout.mean == pytest.approx(np.mean(d))
    assert np.exp(blackout.mean) == pytest.approx(0.6, rel=0.1)
    # Six pairs: the Wilcoxon p is at least 2/64, never below 0.05 after Holm over eleven.
    assert blackout.verdict == "ts degrades less (Wilcoxon disagrees)" and blackout.wilcoxon_holm_p >= 0.05
    assert results["walkers"].verdict == "not resolved"
    assert blackout.holm_p == pytest.approx(min(1.0, 11 * blackout.p))  # the smallest p of the eleven
    assert f"| D9 | blackout | {np.exp(blackout.mean):.2f} [" in "\n".join(disturbance_claims_lines(rows))


def test_a_failed_disturbed_trial_is_its_methods_failure_and_a_failed_undisturbed_one_drops_its_pair():
    def ale(m, t, s, c):
        return 1.0 + noise(m, t, f"{s}{c}")

    rows = _disturbance_rows(ale,
                             failed={("slam", "STT", 0, "textureless"), ("slam", "STT", 1, "textureless"),
                                     ("ts", "LRU", 2, UNDISTURBED), ("slam", "LRU", 2, UNDISTURBED)})
    textureless = next(r for r in evaluate_family(rows, DISTURBANCE_CLAIMS) if r.claim.condition == "textureless")
    assert (textureless.pairs, textureless.dropped, textureless.failures) == (3, 3, (0, 2))
    # The Wilcoxon test ranks slam's two failures as ts's largest wins.
    frame_drops = next(r for r in evaluate_family(rows, DISTURBANCE_CLAIMS) if r.claim.condition == "frame_drops")
    assert (frame_drops.pairs, frame_drops.dropped, frame_drops.failures) == (5, 1, (0, 0))  # both references failed
    d = [np.log(ale(m, "LRU", s, "textureless") / ale(m, "LRU", s, UNDISTURBED)) * (1 if m == "ts" else -1)
         for s in range(2) for m in ("ts", "slam")]  # LRU seed 2 dropped (its undisturbed trials failed)
    d = [d[0] + d[1], d[2] + d[3], np.log(ale("ts", "STT", 2, "textureless") / ale("ts", "STT", 2, UNDISTURBED))
         - np.log(ale("slam", "STT", 2, "textureless") / ale("slam", "STT", 2, UNDISTURBED))]
    worst = max(abs(x) for x in d) + 1.0
    assert textureless.wilcoxon_p == pytest.approx(stats.wilcoxon([*d, -worst, -worst]).pvalue)
    assert textureless.mean == pytest.approx(np.mean(d))


def test_the_claims_both_ways_put_each_runs_answer_side_by_side():
    # At the paper's gains ts is 0.5 cm below slam; at the chosen gains the two are equal.
    reproduction = _rows(lambda m, t, s: 1.0 + (0.5 if m == "slam" else 0.0) + noise(m, t, s))
    fair = _rows(lambda m, t, s: 1.0 + noise(m, t, s))
    lines = both_ways_lines(reproduction, fair)
    c1 = next(line for line in lines if line.startswith("| C1 |")).split(" | ")
    assert c1[6] == "as in the paper" and c1[9].rstrip(" |") == "not resolved"
    assert len(lines) == 2 + len(CLAIMS)


def test_a_completed_trial_without_an_ale_drops_its_pair():
    rows = _rows(lambda m, t, s: 1.0 + noise(m, t, s))
    for r in rows:
        if (r["method"], r["trajectory"], r["seed"]) == ("ts", "SS", 0):
            r["ale_cm"] = None
    c1 = evaluate_claim(CLAIMS[0], rows)
    assert (c1.pairs, c1.dropped, c1.failures) == (24, 1, (0, 0)) and np.isfinite(c1.p)
    disturbed = _disturbance_rows(lambda m, t, s, c: 1.0 + noise(m, t, f"{s}{c}"))
    for r in disturbed:
        if (r["method"], r["trajectory"], r["seed"], r["condition"]) == ("slam", "STT", 0, "walkers"):
            r["ale_cm"] = None
    walkers = next(r for r in evaluate_family(disturbed, DISTURBANCE_CLAIMS) if r.claim.condition == "walkers")
    assert (walkers.pairs, walkers.dropped) == (5, 1) and np.isfinite(walkers.p)
