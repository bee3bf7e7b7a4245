"""scripts/bench_slam.py --against: two engines' SLAM runs paired by template and seed."""

import importlib.util
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "bench_slam.py"


def load_script():
    spec = importlib.util.spec_from_file_location("bench_slam", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("bench_slam", module)
    spec.loader.exec_module(module)
    return module


def _row(template, seed, drift, ate, lifetime):
    return {"trajectory": template, "seed": seed, "slam_drift_pct": drift, "slam_ate_cm": ate,
            "feature_lifetime_frames": lifetime, "failed": False}


def _verdicts(text):
    """{figure: 'yes' | 'no'} from the comparison's last table."""
    rows = [line.split("|")[1:-1] for line in text.splitlines() if line.startswith("| ") and "Wilcoxon" not in line]
    return {cells[0].strip(): cells[-1].strip() for cells in rows if cells[-1].strip() in ("yes", "no")}


def test_runs_pair_by_template_and_seed_and_each_check_has_its_direction():
    bs = load_script()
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
