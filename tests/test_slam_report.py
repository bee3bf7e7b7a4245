"""ts_drake.bench.slam_report: --suite slam's table, and two engines' SLAM runs paired by template and seed
(scripts/bench_slam.py --against)."""

from ts_drake.bench import slam_report as bs


def _row(template, seed, drift, ate, lifetime):
    return {"trajectory": template, "seed": seed, "slam_drift_pct": drift, "slam_ate_cm": ate,
            "feature_lifetime_frames": lifetime, "failed": False}


def _verdicts(text):
    """{figure: 'yes' | 'no'} from the comparison's last table."""
    rows = [line.split("|")[1:-1] for line in text.splitlines() if line.startswith("| ") and "Wilcoxon" not in line]
    return {cells[0].strip(): cells[-1].strip() for cells in rows if cells[-1].strip() in ("yes", "no")}


def test_runs_pair_by_template_and_seed_and_each_check_has_its_direction():
    a = [_row("LRU", 0, 0.10, 2.0, 30.0), _row("LRU", 1, 0.20, 3.0, 31.0), _row("LLU", 0, 0.30, 4.0, 20.0)]
    # b in another order, with one run a lacks: pairs are found by (template, seed), not by position.
    b = [_row("LLU", 0, 0.40, 3.5, 25.0), _row("LST", 2, 9.0, 90.0, 1.0), _row("LRU", 1, 0.25, 3.5, 33.0),
         _row("LRU", 0, 0.15, 1.0, 35.0)]
    text = bs.comparison(a, b, "a", "b")
    assert "3 pairs" in text
    assert "| LRU | 1 | 0.20 | 0.25 | 3.00 | 3.50 | 31.00 | 33.00 |" in text
    # Drift: lower is better, a's median 0.20 < b's 0.25; ATE: a's 3.0 < b's 3.5; lifetime: a's 30 < b's 33.
    assert _verdicts(text) == {"drift %": "yes", "ATE cm": "yes", "lifetime fr": "no"}
    assert _verdicts(bs.comparison(b, a, "b", "a")) == {"drift %": "no", "ATE cm": "no", "lifetime fr": "yes"}


def test_the_slam_table_has_a_row_per_slam_trial_and_their_medians():
    rows = [{**_row("LRU", s, 0.1 * (s + 1), 2.0 + s, 30.0), "method": "slam", "status": "done", "tracking_lost": 0,
             "relocalisations": 0, "keyframes": 100, "slam_max_jump_cm": 3.0, "slam_max_jump_time_s": 1.0,
             "slam_ms_median": 20.0, "slam_detection_ms_median": 10.0, "slam_stereo_ms_median": 2.0,
             "slam_tracking_ms_median": 5.0, "slam_backend_ms_per_keyframe": 40.0, "ale_cm": 1.0, "te_cm": 2.0}
            for s in range(3)]
    rows.append({**rows[0], "method": "ts"})  # not a slam row
    text = bs.slam_table(bs.slam_rows(rows))
    assert text.count("| LRU |") == 3
    assert "| median | | 0.20 | 3.0 |" in text  # drift 0.1, 0.2, 0.3; ATE 2, 3, 4
    assert "max drift 0.30 %" in text and "failed runs: 0" in text
