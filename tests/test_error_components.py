"""analysis/error_components.py: the split of a run's errors along and across the desired path."""

import importlib.util
from pathlib import Path

import numpy as np

SCRIPT = Path(__file__).resolve().parents[1] / "analysis" / "error_components.py"


def load_script():
    spec = importlib.util.spec_from_file_location("error_components", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_offsets_split_along_the_desired_heading_and_to_its_left():
    ec = load_script()
    # Heading north (+y): a robot 3 cm north of its desired pose is ahead, 2 cm west is to the left.
    desired = np.array([[1.0, 2.0, np.pi / 2], [0.0, 0.0, np.pi]])
    actual = desired.copy()
    actual[0, :2] += [-0.02, 0.03]
    actual[1, :2] += [-0.05, 0.04]  # heading west: 5 cm west is ahead, 4 cm north is to the right
    estimate = actual.copy()
    estimate[:, :2] += [0.01, 0.0]  # the estimate lies 1 cm east of the robot
    parts = ec.error_components(desired, actual, estimate)
    along, across = parts["tracking error"]
    np.testing.assert_allclose(along, [0.03, 0.05], atol=1e-12)
    np.testing.assert_allclose(across, [0.02, -0.04], atol=1e-12)
    along, across = parts["minus the estimator's error"]
    np.testing.assert_allclose(along, [0.0, 0.01], atol=1e-12)  # 1 cm west: ahead when heading west
    np.testing.assert_allclose(across, [0.01, 0.0], atol=1e-12)  # to the left when heading north


def test_heading_error_is_estimate_minus_actual_wrapped_across_pi():
    ec = load_script()
    # Facing west (yaw pi): an estimate at -179 deg is 1 deg to the left of the robot, not 359 deg.
    actual = np.array([[0.0, 0.0, np.pi], [0.0, 0.0, 0.1]])
    estimate = np.array([[0.0, 0.0, np.radians(-179.0)], [0.0, 0.0, 0.08]])
    np.testing.assert_allclose(np.degrees(ec.heading_error(actual, estimate)), [1.0, np.degrees(-0.02)],
                               atol=1e-9)


def test_terminal_split_of_a_bench_gives_the_last_poses_error_along_and_across():
    spec = importlib.util.spec_from_file_location("terminal_error_split", SCRIPT.with_name("terminal_error_split.py"))
    split = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(split)
    # Only the last pose counts. Heading west: 5 cm west is ahead, 4 cm north is to the right.
    desired = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, np.pi]])
    actual = desired + [[0.3, 0.3, 0.0], [-0.05, 0.04, 0.0]]
    along, across = split.terminal_split(desired, actual)
    assert abs(along - 0.05) < 1e-12
    assert abs(across + 0.04) < 1e-12


def test_terminal_split_gives_each_condition_of_a_suite_its_own_row(tmp_path):
    spec = importlib.util.spec_from_file_location("terminal_error_split", SCRIPT.with_name("terminal_error_split.py"))
    split = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(split)
    # The ablation's rows: method ts, one row per variant, each path in TEMPLATE-METHOD-SEED-CONDITION.npz.
    desired = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    rows = []
    for condition, error in (("ts", [0.03, 0.0]), ("ts_plus", [0.0, -0.02])):
        row = {"trajectory": "SS", "method": "ts", "trial": 100.0, "condition": condition, "status": "done",
               "failed": False, "te_cm": 100 * float(np.hypot(*error))}
        np.savez(tmp_path / f"{split.trial_key(row)}.npz", desired=desired, actual=desired + [[0, 0, 0], [*error, 0]])
        rows.append(row)
    lines, mismatch = split.split_table(rows, tmp_path)
    assert split.trial_key(rows[1]) == "SS-ts-100-ts_plus" and mismatch < 1e-9
    assert lines[2] == "| short | ts (ts) | 1 | 3.00 | 3.00 | +3.00 | 0.00 | 1.00 |"
    assert lines[3] == "| short | ts (ts_plus) | 1 | 2.00 | 0.00 | +0.00 | 2.00 | 0.00 |"
