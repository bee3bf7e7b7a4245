"""The analysis plan's claims table (ts_drake/bench/claims.py) on rows whose answers are known: the paired
difference and its interval, Holm's correction, failures in the Wilcoxon test and in the verdict."""

import zlib

import numpy as np
import pytest
from scipy import stats

from ts_drake.bench.claims import CLAIMS, claims_md, evaluate_claim, evaluate_family, holm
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
    assert np.isnan(adjusted[1]) and np.allclose(adjusted[[0, 2]], [0.2, 0.02])  # NaN is not in the family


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
    assert all(f"| {c.name} | {c.suite} | {c.first} - {c.second} |" for c in CLAIMS)
    assert sum(line.startswith("| C") for line in text.splitlines()) == len(CLAIMS)
    assert "failed 5 of 5 trials; servoed median 0.40 m (range 0.20-1.60)" in text
