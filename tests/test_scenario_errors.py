"""Bad input: one line naming the problem, exit status 2, no traceback, earlier results intact."""

import json
import os
import subprocess
import sys

import pytest

from ts_drake import DIAGRAMS_DIR
from ts_drake.methods import METHODS
from ts_drake.scenario import Scenario, ScenarioError, load_scenario


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "ts_drake.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


def test_defaults_layer_file_then_text_then_seed(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("method: ro\ntrajectory: {name: LZZ}\ncamera: {rate_hz: 15}\n")
    s = load_scenario(path, "{camera: {width: 320}}", seed=7)
    assert (s.method, s.trajectory.name, s.random_seed) == ("ro", "LZZ", 7)
    assert (s.camera.rate_hz, s.camera.width, s.camera.height) == (15, 320, 480)  # untouched fields keep defaults
    assert s.plant == Scenario().plant


BAD = {
    "unknown key": ("{trajectory: {nme: SS}}", "unknown scenario field 'trajectory.nme'"),
    "unknown top key": ("{mehtod: po}", "unknown scenario field 'mehtod'"),
    "unknown template": ("{trajectory: {name: SXX}}", "unknown trajectory.name 'SXX'"),
    "waypoint row": ("{trajectory: {name: custom, waypoints: [[0, 0, 0], [1, 2]]}}", "trajectory.waypoints[1]"),
    "waypoint type": ("{trajectory: {name: custom, waypoints: [[0, 0, 0], [a, 2, 3]]}}", "--scenario-text"),
    "one waypoint": ("{trajectory: {name: custom, waypoints: [[0, 0, 0]]}}", "at least two"),
    "negative rate": ("{camera: {rate_hz: -30}}", "camera.rate_hz must be a positive number"),
    "zero resolution": ("{camera: {width: 0}}", "camera.width must be an integer of at least 64 px"),
    "bad mode": ("{camera: {mode: mono}}", "camera.mode must be one of stereo, rgbd"),
    "bad renderer": ("{camera: {renderer: ogre}}", "camera.renderer must be one of vtk, gl, moderngl, got 'ogre'"),
    "bad texture anisotropy": ("{camera: {texture_anisotropy: 0.5}}",
                               "camera.texture_anisotropy must be a number of at least 1, got 0.5"),
    "ground motion sigma": ("{slam: {estimator: {ground_motion_sigma_m: 0}}}",
                            "slam.estimator.ground_motion_sigma_m must be a positive number [m]"),
    "ground motion gate": ("{slam: {estimator: {ground_motion_gate_px: -5}}}",
                           "slam.estimator.ground_motion_gate_px must be a positive number [px]"),
    "ground motion check": ("{slam: {estimator: {ground_motion_check: maybe}}}", "ground_motion_check"),
    "replenishment threshold": ("{replenishment: {threshold: -1}}", "replenishment.threshold must be a non-negative"),
    "replenishment horizon": ("{replenishment: {horizon_s: 0}}", "replenishment.horizon_s must be a positive number"),
    "servo features": ("{method: ts, servo: {features: oracle}}",
                       "servo.features must be one of tracker, ground_truth"),
    "servo gain": ("{method: ts, servo: {gain: -7}}", "servo.gain must be a positive number"),
    "servo min features": ("{servo: {min_features: 0}}", "servo.min_features must be a positive integer"),
    "tracker latency": ("{method: vs_plus, frame_tracker: {latency: 0.05}}",
                        "frame_tracker.latency must be in [0, 0.0333)"),
    "camera off for images": ("{method: vs_plus, camera: {enabled: 'off'}}", "needs the camera images"),
    "mcap epoch": ("{outputs: {mcap_epoch: yesterday}}", "outputs.mcap_epoch must be \"\" (the clock starts at 0) "
                   "or an ISO 8601 date and time with its zone, e.g. 2026-12-25T09:00:00Z, got 'yesterday'"),
    "mcap epoch without a zone": ("{outputs: {mcap_epoch: '2026-12-25T09:00:00'}}", "outputs.mcap_epoch must be"),
    "unquoted mcap epoch": ("{outputs: {mcap_epoch: 2026-12-25T09:00:00Z}}",
                            "outputs.mcap_epoch: a date or time must be quoted, e.g. '2026-12-25T09:00:00Z'"),
    "mcap jpeg quality": ("{outputs: {mcap_jpeg_quality: 0}}", "outputs.mcap_jpeg_quality"),
    "mcap jpeg quality type": ("{outputs: {mcap_jpeg_quality: 7.5}}", "mcap_jpeg_quality"),
    "unknown method": ("{method: gps}", "unknown method 'gps' (accepted: po, ro, slam, ts, ts_po, vs_plus, ts_plus)"),
    "malformed yaml": ("{method: [po", "malformed YAML"),
    "not a mapping": ("[1, 2]", "expected a mapping"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_scenario_text_is_rejected(case):
    text, message = BAD[case]
    with pytest.raises(ScenarioError) as error:
        load_scenario(None, text)
    assert message in str(error.value)
    assert "\n" not in str(error.value)


def test_gl_renderer_without_an_x_display_is_rejected(monkeypatch, tmp_path):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))  # no Xvfb to start
    with pytest.raises(ScenarioError, match="camera.renderer 'gl' needs an X display"):
        load_scenario(None, "{method: ts, camera: {renderer: gl}}")
    load_scenario(None, "{method: po, camera: {renderer: gl}}")  # no cameras built: no display needed


@pytest.mark.slow
@pytest.mark.parametrize("case", ["unknown key", "negative rate", "unknown method", "waypoint row"])
def test_cli_errors_are_one_line_exit_2_and_keep_earlier_results(tmp_path, case):
    out = tmp_path / "out"
    out.mkdir()
    (out / "metrics.json").write_text('{"earlier": true}\n')
    done = cli("run", "--scenario-text", BAD[case][0], "--out", str(out))
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "Traceback" not in done.stderr
    assert BAD[case][1] in done.stderr
    assert json.loads((out / "metrics.json").read_text()) == {"earlier": True}
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]


@pytest.mark.slow
def test_cli_missing_scenario_file(tmp_path):
    done = cli("run", str(tmp_path / "nope.yaml"))
    assert done.returncode == 2 and "scenario file not found" in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.slow
def test_cli_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a file where a folder should be")
    done = cli("run", "diagrams/po_short.yaml", "--out", str(blocker / "out"),
               cwd=os.path.dirname(os.path.dirname(__file__)))
    assert done.returncode == 2 and "is not writable" in done.stderr
    assert done.stderr.strip().count("\n") == 0 and "Traceback" not in done.stderr
    assert blocker.read_text() == "a file where a folder should be"


@pytest.mark.parametrize("path", sorted(DIAGRAMS_DIR.glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_scenario_loads(path):
    scenario = load_scenario(path)
    assert scenario.method in METHODS


def test_a_methods_own_scenario_is_layered_under_the_file_and_the_text(tmp_path):
    from ts_drake.methods import Method, register

    implied = "{servo: {weighting: depth, smoothing_s: 0.05}}"
    register(Method("ts_test_options", "TS with options", "servo", True, feature_source="slam",
                    replenish_from="slam", scenario=implied))
    register(Method("ts_test_bad", "TS with a bad option", "servo", True, feature_source="slam",
                    replenish_from="slam", scenario="{servo: {weighting: nope}}"))
    try:
        s = load_scenario(None, "{method: ts_test_options}")
        assert (s.servo.weighting, s.servo.smoothing_s) == ("depth", 0.05)
        path = tmp_path / "s.yaml"
        path.write_text("method: ts_test_options\nservo: {weighting: huber}\n")
        s = load_scenario(path, "{servo: {smoothing_s: 0.1}}")
        assert (s.servo.weighting, s.servo.smoothing_s) == ("huber", 0.1)  # the file and the text win
        assert load_scenario(None, "{method: ts}").servo.weighting == "none"  # other methods untouched
        with pytest.raises(ScenarioError, match=r"servo.weighting .* \(set in method ts_test_bad's own scenario"):
            load_scenario(None, "{method: ts_test_bad}")
        with pytest.raises(ValueError, match="other than the method"):
            register(Method("ts_test_loop", "x", "servo", True, feature_source="slam", scenario="{method: ts}"))
    finally:
        for name in ("ts_test_options", "ts_test_bad", "ts_test_loop"):
            METHODS.pop(name, None)
