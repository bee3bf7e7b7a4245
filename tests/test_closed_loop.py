"""Closed-loop runs: PO tracks SS, RO drifts, runs are deterministic, the CLI writes every output."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from ts_drake.report.files import read_tum
from ts_drake.scenario import load_scenario
from ts_drake.simulation import run

NO_OUTPUT = "outputs: {replay: false, plots: false, mcap: false}"


def metrics_of(text, seed=0):
    result = run(load_scenario(None, "{" + text + ", " + NO_OUTPUT + "}", seed), progress=False)
    m = dict(result.metrics)
    m.pop("wall_time_s")
    return m, result


def test_po_tracks_the_short_straight():
    m, result = metrics_of("method: po, trajectory: {name: SS}")
    assert not m["failed"]
    assert m["ale_cm"] < 2.0 and m["te_cm"] < 5.0
    assert m["ale_cm"] > 0.05  # the plant's slip is really there
    assert m["sim_time_s"] == pytest.approx(result.trajectory.duration, abs=0.01)
    assert m["length_m"] == pytest.approx(3.9, abs=0.1)


def test_same_seed_same_result_other_seed_other_result():
    a, ra = metrics_of("method: po, trajectory: {name: SWT}", seed=3)
    b, rb = metrics_of("method: po, trajectory: {name: SWT}", seed=3)
    c, _ = metrics_of("method: po, trajectory: {name: SWT}", seed=4)
    assert a == b
    np.testing.assert_array_equal(ra.actual, rb.actual)
    assert a["ale_cm"] != c["ale_cm"]


def test_ro_odometry_drifts_and_po_sensor_does_not():
    _, ro = metrics_of("method: ro, trajectory: {name: STT}")
    _, po = metrics_of("method: po, trajectory: {name: STT}")
    ro_error = np.linalg.norm(ro.estimate[:, :2] - ro.actual[:, :2], axis=1)
    po_error = np.linalg.norm(po.estimate[:, :2] - po.actual[:, :2], axis=1)
    assert ro_error[0] < 1e-9  # odometry starts at the known start pose
    assert ro_error[-1] > 3 * np.median(po_error)  # it drifts ...
    assert ro_error[-len(ro_error) // 4:].mean() > ro_error[: len(ro_error) // 4].mean()  # ... more and more
    # PO reads the exact pose (as Gazebo's p3d); its only error is the hold between 100 Hz samples.
    speed = np.linalg.norm(np.diff(po.actual[:, :2], axis=0), axis=1).max() / np.diff(po.times).min()
    assert po_error.max() <= speed * 0.01 + 1e-9 and np.median(po_error) > 0
    _, noisy = metrics_of("method: po, trajectory: {name: STT}, ground_truth: {position_noise_m: 0.01}")
    noisy_error = np.linalg.norm(noisy.estimate[:, :2] - noisy.actual[:, :2], axis=1)
    assert np.median(noisy_error) == pytest.approx(0.01 * np.sqrt(np.pi / 2), rel=0.2)  # 2D norm of 1 cm noise


def test_failure_is_detected_and_reported():
    m, _ = metrics_of("method: po, trajectory: {name: SS}, failure: {max_position_error_m: 0.002}")
    assert m["failed"] and "position error" in m["failure_reason"]
    assert m["sim_time_s"] < 13.0


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "run", "diagrams/po_short.yaml", "--out", str(out),
                           "--quiet"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return out, done


@pytest.mark.slow
def test_cli_writes_every_output(cli_run):
    out, done = cli_run
    assert "ALE" in done.stdout
    names = {p.name for p in out.iterdir()}
    assert {"metrics.json", "desired.tum", "actual.tum", "replay.html", "tracking.png", "scenario.yaml"} <= names
    m = json.loads((out / "metrics.json").read_text())
    for key in ("method", "trajectory", "seed", "ale_cm", "te_cm", "acs", "ance", "length_m", "sim_time_s",
                "wall_time_s", "failed", "failure_reason"):
        assert key in m
    times, poses = read_tum(out / "actual.tum")
    assert np.all(np.diff(times) > 0) and poses.shape[1] == 3
    _, desired = read_tum(out / "desired.tum")
    assert np.linalg.norm(poses[-1, :2] - desired[-1, :2]) * 100 == pytest.approx(m["te_cm"], abs=0.5)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium is installed by ./scripts/test")
def test_replay_shows_a_scene_in_headless_chromium(cli_run, tmp_path):
    import cv2

    out, _ = cli_run
    shot = tmp_path / "shot.png"
    subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                    "--enable-unsafe-swiftshader", "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
                    "--window-size=800,600", "--virtual-time-budget=8000", f"--screenshot={shot}",
                    (out / "replay.html").resolve().as_uri()], capture_output=True, timeout=180)
    image = cv2.imread(str(shot))
    assert image is not None and image.shape[:2] == (600, 800)
    # A blank page or an empty viewer is one flat colour; the textured world is not.
    assert image.std() > 20
    hues = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    assert (hues[..., 1] > 80).mean() > 0.1  # colourful textures cover a good part of the view
    assert len(np.unique(image.reshape(-1, 3) // 16, axis=0)) > 200


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz is installed by ./scripts/test")
def test_diagram_svg(tmp_path):
    out = tmp_path / "diagram.svg"
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "diagram", "diagrams/po_short.yaml", "--out",
                           str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    svg = out.read_text()
    for system in ("trajectory_source", "unicycle_plant", "ground_truth_pose", "pose_controller"):
        assert system in svg


@pytest.mark.slow
def test_slam_closes_the_loop_on_the_short_straight():
    m, result = metrics_of("method: slam, trajectory: {name: SS}")
    assert not m["failed"] and m["tracking_lost"] == 0
    assert m["slam_ate_cm"] < 2.0 and m["slam_drift_pct"] < 1.0
    assert m["ale_cm"] < 3.0 and m["te_cm"] < 5.0
    assert m["feature_lifetime_frames"] > 5 and m["keyframes"] > 3
    # The controller saw the published estimate, which differs from the truth but not by much.
    error = np.linalg.norm(result.estimate[:, :2] - result.actual[:, :2], axis=1)
    assert 0 < np.median(error) < 0.03
