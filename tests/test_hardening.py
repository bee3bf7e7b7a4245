"""Results that cannot lie: a run that sees nothing fails, a bench row says what ran, and hostile input ends in
a one-line error (exit 2), never a traceback, a hang or a crash. One test (at least) per defect found by trying
inputs as a new user would; docs/testing.md has the battery."""

import json
import shutil
import subprocess
import sys
import textwrap

import pytest
from cli_helpers import FLAT_WORLD, ROOT, cli, refused  # tests/cli_helpers.py

NO_OUTPUT = "outputs: {replay: false, plots: false, mcap: false}"


# A blind run: the loss timers excuse a blackout's time so that a method may recover once the light is back;
# a blackout to the end of the run leaves it no chance, and the run is judged by its whole loss.
@pytest.mark.slow
@pytest.mark.parametrize("method, blackout, reason", [
    ("vs_plus", "[0, 1e9]", "the servo never had 2 matched features in the run's 13.00 s"),
    ("slam", "[0, 1e9]", "the SLAM never initialised its map in the run's 13.00 s"),
    ("slam", "[1.5, 1e9]", "the SLAM had no tracked pose for the last 11."),
    ("ts", "[1.5, 1e9]", "for the last "),
])
def test_a_run_blind_to_its_end_fails_exit_3(tmp_path, method, blackout, reason):
    out = tmp_path / "out"
    done = cli("run", "--quiet", "--scenario-text", f"{{method: {method}, trajectory: {{name: SS}}, camera: "
               f"{{width: 160, height: 120}}, disturbances: {{blackouts: [{blackout}]}}, {NO_OUTPUT}}}",
               "--out", str(out))
    assert done.returncode == 3 and "FAILED" in done.stdout, (done.returncode, done.stdout, done.stderr[-2000:])
    m = json.loads((out / "metrics.json").read_text())
    assert m["failed"] and reason in m["failure_reason"], m["failure_reason"]
    if "last" in reason:
        assert "which ended before it could recover from the blackout" in m["failure_reason"]


def _alias_bomb(levels=9):
    """A few hundred bytes of YAML whose aliases expand to 9**levels values."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, levels)]
    return "\n".join(lines + [f"method: *a{levels - 1}"])


@pytest.mark.parametrize("text, message", [
    (_alias_bomb(), "a YAML alias (*a0) at line 2, column 10: a scenario does not take aliases"),
    ("[" * 500 + "]" * 500, "YAML nested deeper than 32 levels at line 1, column 33"),
    ("{? [a, b] : 1}", "a key must be a name, got a sequence at line 1, column 4"),
    ("{camera: {rate_hz: [1, [2, [3, [4, [5, [6]]]]]]}}", "camera.rate_hz: expected a number, got [1, [2, [3, [...]"),
])
def test_hostile_yaml_is_a_one_line_error_at_once(text, message):
    from ts_drake.scenario import ScenarioError, load_scenario

    with pytest.raises(ScenarioError) as error:
        load_scenario(None, text)
    assert message in str(error.value) and "\n" not in str(error.value)


@pytest.mark.slow
def test_every_command_refuses_the_alias_bomb_at_once(tmp_path):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(_alias_bomb())
    for args in (["run", str(bomb)], ["diagram", str(bomb)], ["bench", "--scenario-text", _alias_bomb()]):
        refused(cli(*args, "--out", str(tmp_path / "out"), timeout=60), "a scenario does not take aliases")
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_desired_trajectory_that_is_not_its_template_is_refused(tmp_path):
    # A turn rate capped near zero flattens STT into a straight line whose end lies on STT's last waypoint.
    from ts_drake.scenario import ScenarioError, load_scenario

    flat = "{trajectory: {name: STT, near_identity: {w_max: 1e-9}}}"
    with pytest.raises(ScenarioError, match=r"passes 0\.52 m from its path at \(0\.3, -0\.5\) m \(at most 0\.2 m\)"):
        load_scenario(None, flat)
    refused(cli("bench", "--methods", "po", "--templates", "STT", "--trials", "1", "--scenario-text",
                "{trajectory: {near_identity: {w_max: 1e-9}}}", "--out", str(tmp_path / "b"), timeout=120),
            "the near_identity saturations keep the tracker from following 'STT'")
    assert not (tmp_path / "b").exists()
    for name in ("SS", "STT", "LZZ"):  # the templates themselves pass
        load_scenario(None, f"{{trajectory: {{name: {name}}}}}")


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["--methods", "po", "po"], "--methods: po given more than once"),
    (["--methods", "po", "--templates", "SS", "SWT", "SS"], "--templates: SS given more than once"),
    (["--methods", "slam", "--suite", "disturbances", "--conditions", "blackout", "blackout"],
     "--conditions: blackout given more than once"),
])
def test_a_name_given_twice_is_refused_before_a_trial_runs(tmp_path, args, message):
    refused(cli("bench", "--trials", "1", *args, "--out", str(tmp_path / "b"), timeout=120), message)
    assert not (tmp_path / "b").exists()


def _snapshot(folder):
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_a_relative_world_path_is_resolved_when_the_bench_starts(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    for folder in (first, second):
        folder.mkdir()
        (folder / "w.sdf").write_text(FLAT_WORLD)
    out = tmp_path / "b"
    args = ["bench", "--methods", "po", "--templates", "SS", "--trials", "1", "--scenario-text",
            "{world: w.sdf, trajectory: {speed: 3e-1}}", "--out", str(out)]
    done = cli(*args, cwd=first)
    assert done.returncode == 0, done.stderr[-2000:]
    held = json.loads((out / "bench.json").read_text())["scenario_text"]
    assert json.loads(held) == {"world": str(first / "w.sdf"), "trajectory": {"speed": 0.3}}
    record = json.loads((out / "trials" / "SS-po-0.json").read_text())
    assert record["trial"]["scenario_text"] == held and not record["row"]["failed"]
    before = _snapshot(out)
    refused(cli(*args, "--resume", cwd=second), "holds results for --scenario-text")
    assert _snapshot(out) == before


def _folder(out, manifest, records=()):
    (out / "trials").mkdir(parents=True)
    (out / "bench.json").write_text(json.dumps(manifest) + "\n")
    for key, trial in records:
        (out / "trials" / f"{key}.json").write_text(json.dumps({"trial": trial, "status": "done", "row": {
            "trajectory": trial["trajectory"], "method": trial["method"], "seed": trial["seed"], "trial": trial["seed"],
            "status": "done", "failed": False}}))
    return _snapshot(out)


@pytest.mark.slow
def test_resume_refuses_a_record_of_another_configuration_and_changes_nothing(tmp_path):
    out = tmp_path / "b"
    alien = {"method": "po", "trajectory": "SS", "seed": 0, "scenario_text": "{trajectory: {speed: 0.2}}"}
    before = _folder(out, {"scenario_text": "", "renderer": None, "suite": "short"}, [("SS-po-0", alien)])
    refused(cli("bench", "--methods", "po", "--templates", "SS", "--trials", "1", "--resume", "--out", str(out)),
            "SS-po-0.json is a trial of")
    assert _snapshot(out) == before and not (out / ".lock").exists()
    # A record made before trials had a condition is the same trial.
    legacy = tmp_path / "legacy"
    _folder(legacy, {"scenario_text": "", "renderer": None},
            [("SS-po-0", {"method": "po", "trajectory": "SS", "seed": 0, "scenario_text": ""})])
    done = cli("bench", "--methods", "po", "--templates", "SS", "--trials", "1", "--resume", "--out", str(legacy))
    assert done.returncode == 0 and "1 already done, 0 to run" in done.stderr, done.stderr[-2000:]
    # A record whose row lacks its labels is broken: its trial runs again (it was a traceback in the report).
    (legacy / "trials" / "SS-po-0.json").write_text('{"status": "done", "row": {"failed": false}}')
    done = cli("bench", "--methods", "po", "--templates", "SS", "--trials", "1", "--resume", "--out", str(legacy))
    assert done.returncode == 0 and "its row lacks one of trajectory, method, trial" in done.stderr, done.stderr
    assert json.loads((legacy / "trials" / "SS-po-0.json").read_text())["row"]["trajectory"] == "SS"


@pytest.mark.slow
def test_resume_refuses_another_suite_and_changes_nothing(tmp_path):
    out = tmp_path / "b"
    before = _folder(out, {"scenario_text": "", "renderer": "moderngl", "suite": "short"})
    refused(cli("bench", "--suite", "disturbances", "--methods", "slam", "--templates", "STT", "--trials", "1",
                "--resume", "--out", str(out)), "holds results of --suite short, not --suite disturbances")
    assert _snapshot(out) == before and not (out / ".lock").exists()


def test_every_number_of_the_scenario_tree_has_a_range_that_its_defaults_and_diagrams_keep():
    from ts_drake.methods import METHODS
    from ts_drake.ranges import numeric_fields_without_range
    from ts_drake.scenario import Scenario, load_scenario

    assert numeric_fields_without_range(Scenario) == []
    for method in METHODS:
        load_scenario(None, f"{{method: {method}}}")
    for diagram in sorted((ROOT / "diagrams").glob("*.yaml")):
        load_scenario(diagram)


def test_a_range_says_which_ends_it_holds():
    from ts_drake.ranges import Range, closed, positive

    assert str(closed(0.0005, 0.01, " s")) == "in [0.0005, 0.01] s" and str(Range(0, 50, " %", high_open=True)) \
        == "in [0, 50) %" and str(positive(2, " m")) == "in (0, 2] m"
    assert positive(2).holds(2) and not positive(2).holds(0) and not Range(0, 50, high_open=True).holds(50)
    assert not any(closed(0, 1).holds(v) for v in (float("nan"), float("inf"), True, "0.5", None))


# Values that passed the checks and then crashed the run, mid-run or after it.
@pytest.mark.parametrize("text, message", [
    ("{trajectory: {sample_period: 0.0009}}", "trajectory.sample_period must be a whole multiple of "
                                              "trajectory.near_identity.time_step (0.002 s), got 0.0009"),
    ("{trajectory: {sample_period: 0.003}}", "must be a whole multiple"),  # it was sampled every 0.004 s
    ("{trajectory: {near_identity: {time_step: 0.1}}}",
     "trajectory.near_identity.time_step must be in [0.0005, 0.01] s"),
    ("{trajectory: {near_identity: {time_step: 1e-7}}}", "got 1e-07"),
    ("{trajectory: {near_identity: {c_d: 400, time_step: 0.005}}}", "c_d x time_step must be below 1"),
    ("{method: slam, slam: {estimator: {frontend: {scale_factor: 1.0}}}}",
     "slam.estimator.frontend.scale_factor must be in (1, 2], got 1.0"),
    ("{method: slam, slam: {estimator: {frontend: {n_levels: 0}}}}", "frontend.n_levels must be in [1, 32], got 0"),
    ("{method: slam, disturbances: {exposure_gain_std: 1000}}", "disturbances.exposure_gain_std must be in [0, 3]"),
    ("{pose_controller: {k_y: 1e308}}", "pose_controller.k_y must be in [0, 100] rad/(m s), got 1e+308"),
    ("{method: slam, pose_controller: {k_theta: 40}}", "pose_controller.k_theta must be at most the rate of method "
                                                       "slam's pose (30 Hz)"),
    ("{camera: {width: 100000000000000000000000}}", "camera.width must be in [64, 4096] px"),
    ("{method: ts, camera: {mount_xyz: [0.1, 0, -0.3]}}", "camera.mount_xyz must put the camera above the floor"),
    ("{method: ts, slam: {estimator: {backend: {window: 0}}}}", "slam.estimator.backend.window must be in [2, 100]"),
    ("{method: ts, slam: {estimator: {min_tracked: -3}}}", "slam.estimator.min_tracked must be in [4, 20000]"),
    ("{method: ts, servo: {smoothing_s: 100}}", "servo.smoothing_s must be in [0, 1] s"),
    ("{method: slam, slam: {estimator: {frontend: {min_depth: 30}}}}",
     "slam.estimator.frontend.min_depth must be below slam.estimator.frontend.max_depth (20 m), got 30"),
    ("{method: slam, slam: {estimator: {keyframe_min_interval: 20}}}", "keyframe_min_interval must not exceed"),
    ("{outputs: {log_period: 1e308}}", "outputs.log_period must be in [0.001, 0.1] s"),
])
def test_a_number_out_of_its_range_is_refused_before_anything_runs(text, message):
    from ts_drake.scenario import ScenarioError, load_scenario

    with pytest.raises(ScenarioError) as error:
        load_scenario(None, text)
    assert message in str(error.value) and "\n" not in str(error.value), str(error.value)


MESH_WORLD = """<?xml version="1.0"?>
<sdf version="1.9"><model name="m"><static>true</static><link name="l">
  <visual name="floor"><pose>0 0 -0.05 0 0 0</pose><geometry><box><size>40 40 0.1</size></box></geometry></visual>
  <visual name="wall"><geometry><mesh><uri>{mesh}</uri></mesh></geometry></visual>
</link></model></sdf>
"""
GOOD_OBJ = "v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 3\n"


@pytest.mark.parametrize("obj, message", [
    ("v a b c\nv 1 0 0\nv 1 0 1\nf 1 2 3\n", "line 1: 'v a b c' is not a vertex of three numbers"),
    (GOOD_OBJ.replace("f 1 2 3", "f 1 2 999"), "line 4: a face index is not one of its 3 vertices"),
    (GOOD_OBJ.replace("f 1 2 3", "f 1 2 x/y"), "line 4: 'f 1 2 x/y' is not a vertex of three numbers or a face"),
    (GOOD_OBJ.replace("f 1 2 3", "f 1 2 -4"), "a face index is not one of its 3 vertices"),
])
def test_a_broken_mesh_is_a_one_line_error_naming_its_line(tmp_path, obj, message):
    from ts_drake.scenario import ScenarioError, load_scenario

    (tmp_path / "wall.obj").write_text(obj)
    (tmp_path / "w.sdf").write_text(MESH_WORLD.format(mesh="wall.obj"))
    with pytest.raises(ScenarioError) as error:
        load_scenario(None, f"{{method: po, world: {tmp_path / 'w.sdf'}}}")
    assert message in str(error.value) and "\n" not in str(error.value), str(error.value)


@pytest.mark.slow
def test_a_world_that_loops_never_reaches_drakes_parser(tmp_path):
    from ts_drake.world.floor_plan import WorldError, check_sdf_tree

    (tmp_path / "a.sdf").write_text('<sdf version="1.9"><world name="w"><include><uri>b.sdf</uri></include>'
                                    '</world></sdf>')
    (tmp_path / "b.sdf").write_text('<sdf version="1.9"><world name="w"><include><uri>file://'
                                    f'{tmp_path}/a.sdf</uri></include></world></sdf>')
    with pytest.raises(WorldError, match=r"a\.sdf includes itself: .*a\.sdf -> .*b\.sdf -> .*a\.sdf"):
        check_sdf_tree(tmp_path / "a.sdf")
    (tmp_path / "loop.obj").symlink_to(tmp_path / "loop.obj")
    (tmp_path / "m.sdf").write_text(MESH_WORLD.format(mesh="loop.obj"))
    with pytest.raises(WorldError, match=r"names .*loop\.obj, which cannot be read"):
        check_sdf_tree(tmp_path / "m.sdf")
    # The run refuses both at once, in one line.
    for world in ("a.sdf", "m.sdf"):
        refused(cli("run", "--scenario-text", f"{{method: po, world: {tmp_path / world}}}", "--out",
                    str(tmp_path / "out"), timeout=60), "includes itself" if world == "a.sdf" else "cannot be read")


def _limited(kilobytes):
    """A preexec_fn that caps the size of every file the command writes (RLIMIT_FSIZE): writes past it fail
    with EFBIG, as on a full disk (Python ignores SIGXFSZ)."""
    import resource

    return lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (kilobytes * 1024, kilobytes * 1024))


@pytest.mark.slow
def test_a_run_that_cannot_write_its_outputs_says_which_and_keeps_the_folders_files(tmp_path):
    out = tmp_path / "out"
    first = cli("run", "--quiet", "diagrams/po_short.yaml", "--out", str(out))
    assert first.returncode == 0, first.stderr[-2000:]
    before = _snapshot(out)
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "run", "--quiet", "--scenario-text",
                           "{method: ts, trajectory: {name: SS}, servo: {features: ground_truth}}", "--out", str(out)],
                          capture_output=True, text=True, cwd=ROOT, timeout=300, preexec_fn=_limited(2000))
    refused(done, f"cannot write replay.html into output folder {out} (File too large); it keeps the files it held")
    assert _snapshot(out) == before and not list(out.glob(".staging-*"))


@pytest.mark.slow
def test_a_bench_that_cannot_write_its_report_says_which_file(tmp_path):
    out = tmp_path / "b"
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "bench", "--methods", "po", "--templates", "SS",
                           "--trials", "1", "--out", str(out)], capture_output=True, text=True, cwd=ROOT, timeout=300,
                          preexec_fn=_limited(30))
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr[-2000:]
    last = done.stderr.splitlines()[-1]
    assert last == f"ts-drake: error: cannot write {out}/ci_short.png (File too large): it is left as it was"
    assert (out / "trials" / "SS-po-0.json").is_file() and not list(out.glob(".*.part"))


@pytest.mark.slow
def test_a_cache_that_is_a_file_is_a_one_line_error(tmp_path):
    import os

    (tmp_path / "cache").write_text("")
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "run", "--quiet", "--scenario-text",
                           "{method: slam, trajectory: {name: SS}, camera: {width: 160, height: 120}, disturbances: "
                           f"{{textureless: [[0, -1, 2, 1]]}}, {NO_OUTPUT}}}", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, cwd=ROOT, timeout=300,
                          env={**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")})
    refused(done, "cannot write the world cache")
    assert "set XDG_CACHE_HOME to a writable folder" in done.stderr
    assert not (tmp_path / "out").exists()  # the folder the run made for its outputs is gone with it


def test_a_display_without_a_server_is_refused_for_gl(monkeypatch):
    from ts_drake.scenario import ScenarioError, load_scenario
    from ts_drake.sensors.x_display import x_server_answers

    assert not x_server_answers(":77") and not x_server_answers("nonsense")
    monkeypatch.setenv("DISPLAY", ":77")
    with pytest.raises(ScenarioError, match="DISPLAY=:77 names no X server that answers"):
        load_scenario(None, "{method: slam, camera: {renderer: gl}}")
    load_scenario(None, "{method: po, camera: {renderer: gl}}")  # no camera: no display needed


@pytest.mark.slow
@pytest.mark.parametrize("runs, csv_text, message", [
    ("{bad", "", "runs.json is not a list of runs with their elapsed_s"),
    ('[{"command": "x"}]', "", "a run without a number elapsed_s"),
    ('[{"command": "x", "elapsed_s": 3}]', None, "cannot read results.csv (No such file or directory)"),
])
def test_bench_perf_refuses_a_broken_bench_folder_before_it_runs(tmp_path, runs, csv_text, message):
    folder = tmp_path / "b"
    folder.mkdir()
    (folder / "runs.json").write_text(runs)
    if csv_text is not None:
        (folder / "results.csv").write_text(csv_text)
    refused(cli("bench-perf", "--skip-long", "--bench-dir", str(folder), "--out", str(tmp_path / "p"), timeout=60),
            message)
    refused(cli("bench-perf", "--law-repeats", "0", "--out", str(tmp_path / "p"), timeout=60),
            "--law-repeats must be at least 1, got 0")
    assert not (tmp_path / "p").exists()


def _strict(text):
    """JSON as strict parsers read it: NaN and Infinity are refused."""
    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.slow
def test_metrics_are_strict_json_with_null_for_no_value(tmp_path):
    import numpy as np

    from ts_drake.report.strict_json import dumps

    assert _strict(dumps({"a": float("nan"), "b": [np.float64("inf"), 1.5], "c": np.int64(3)})) == \
        {"a": None, "b": [None, 1.5], "c": 3}
    # Images that all arrive after the run's end give the SLAM no estimate, and so no jump to time: that
    # metric was NaN in metrics.json and --json.
    out = tmp_path / "out"
    done = cli("run", "--quiet", "--json", "--scenario-text", "{method: slam, trajectory: {name: custom, waypoints: "
               "[[0, 0, 0], [0.5, 0, 0]]}, camera: {width: 160, height: 120}, disturbances: {latency_spike_prob: 1.0, "
               f"latency_spike_s: 10}}, {NO_OUTPUT}}}", "--out", str(out))
    assert done.returncode == 0, done.stderr[-2000:]
    for text in (done.stdout.splitlines()[-1], (out / "metrics.json").read_text()):
        assert _strict(text)["slam_max_jump_time_s"] is None


@pytest.mark.slow
def test_a_ray_cluster_that_is_not_there_changes_nothing(tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "b"
    args = ["bench", "--methods", "po", "--templates", "SS", "--trials", "1", "--executor", "ray", "--ray-address",
            "auto", "--out", str(out)]
    refused(cli(*args, timeout=120), "--ray-address auto: Ray could not connect")
    assert not out.exists()
    done = cli(*args[:-6], "--out", str(out))  # the next plain run is not refused as "already holds results"
    assert done.returncode == 0, done.stderr[-2000:]


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["--report-only", "--methods", "po"], "--report-only runs nothing and rewrites --out's report from its records: "
                                           "--methods would be ignored; leave it out"),
    (["--report-only", "--trials", "3", "--resume"], "--trials, --resume would be ignored; leave them out"),
    (["--ray-address", "127.0.0.1:6379"], "--ray-address is for --executor ray"),
])
def test_an_option_that_would_be_ignored_is_refused(tmp_path, args, message):
    refused(cli("bench", *args, "--out", str(tmp_path / "b"), timeout=60), message)
    assert not (tmp_path / "b").exists()


def test_a_path_too_short_to_mean_anything_is_refused():
    from ts_drake.scenario import ScenarioError, load_scenario

    with pytest.raises(ScenarioError, match=r"the desired path is 0\.002 m long, under the 0\.5 m"):
        load_scenario(None, "{trajectory: {name: custom, waypoints: [[0, 0, 0], [0.002, 0, 0]]}}")


@pytest.mark.slow
def test_messages_say_what_is_wrong_with_the_thing_given(tmp_path):
    import os

    from ts_drake.scenario import ScenarioError, load_scenario

    with pytest.raises(ScenarioError, match=r"frontend.n_features must be at least slam.estimator.min_initial_points "
                                            r"\(60\), the features the map starts from, got 5"):
        load_scenario(None, "{method: slam, slam: {estimator: {frontend: {n_features: 5}}}}")
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "loop.yaml").symlink_to(tmp_path / "loop.yaml")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    for scenario, message in ((tmp_path / "fifo", "is not a regular file (a FIFO, a device or a socket)"),
                              ("/dev/zero", "is not a regular file"),
                              (tmp_path / "loop.yaml", "is a symbolic link that points nowhere or loops")):
        refused(cli("run", str(scenario), "--out", str(tmp_path / "o"), timeout=60), message)
    refused(cli("run", "diagrams/po_short.yaml", "--out", str(tmp_path / "dangling"), timeout=60),
            f"is a symbolic link to {tmp_path / 'nowhere'}, which does not exist")
    refused(cli("run", "diagrams/po_short.yaml", "--out", f"{tmp_path}/a\nb", timeout=60),
            "--out must be a path without control characters, got '")
    refused(cli("diagram", "diagrams/po_short.yaml", "--out", str(tmp_path / "x.txt"), timeout=60),
            "the diagram is written as svg, png, pdf (by its suffix), not .txt")
    assert not (tmp_path / "o").exists()
    if shutil.which("dot"):
        done = cli("diagram", "diagrams/po_short.yaml", "--out", str(tmp_path / "x.SVG"), timeout=120)
        assert done.returncode == 0 and (tmp_path / "x.SVG").read_bytes().lstrip().startswith(b"<?xml")


@pytest.mark.slow
def test_one_writer_per_output_folder_and_stale_staging_is_cleaned(tmp_path):
    import os
    import signal
    import time

    out = tmp_path / "out"
    (out / ".staging-killed").mkdir(parents=True)  # what a run killed while writing leaves
    (out / ".staging-killed" / "metrics.json").write_text("{}")
    text = f"{{method: po, trajectory: {{name: LRU}}, camera: {{enabled: 'on'}}, {NO_OUTPUT}}}"  # renders: slow
    slow = subprocess.Popen([sys.executable, "-m", "ts_drake.cli", "run", "--quiet", "--scenario-text", text, "--out",
                             str(out)], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 60
        while not (out / ".lock").exists() and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(0.5)
        refused(cli("run", "diagrams/po_short.yaml", "--out", str(out), timeout=60),
                f"output folder {out} is in use by another run (pid {slow.pid})")
        refused(cli("bench", "--methods", "po", "--templates", "SS", "--trials", "1", "--out", str(out), timeout=60),
                f"is in use by another run (pid {slow.pid})")
    finally:
        slow.send_signal(signal.SIGINT)
        slow.wait(timeout=60)
    assert not (out / ".staging-killed").exists()
    done = cli("run", "--quiet", "diagrams/po_short.yaml", "--out", str(out))
    assert done.returncode == 0, done.stderr[-2000:]
    assert not any(p.name.startswith(".") for p in out.iterdir()), os.listdir(out)


@pytest.mark.slow
@pytest.mark.parametrize("sig, status, said", [("SIGTERM", 143, "ended by SIGTERM"), ("SIGHUP", 129, "ended by SIGHUP"),
                                               ("SIGINT", 130, "interrupted")])
def test_every_way_a_run_ends_has_a_documented_status(tmp_path, sig, status, said):
    import signal
    import time

    out = tmp_path / "out"
    first = cli("run", "--quiet", "diagrams/po_short.yaml", "--out", str(out))
    assert first.returncode == 0
    before = _snapshot(out)
    text = f"{{method: po, trajectory: {{name: LRU}}, camera: {{enabled: 'on'}}, {NO_OUTPUT}}}"
    proc = subprocess.Popen([sys.executable, "-m", "ts_drake.cli", "run", "--quiet", "--scenario-text", text,
                             "--out", str(out)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(8)
    proc.send_signal(getattr(signal, sig))
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == status and "Traceback" not in stderr, (proc.returncode, stderr[-2000:])
    assert f"ts-drake: {said}; earlier results were left as they were" in stderr
    assert _snapshot(out) == before
    helped = cli("--help")
    assert all(s in " ".join(helped.stdout.split()) for s in ("0 done", "1 a bench with crashed", "2 bad input",
                                                              "3 a run that completed as FAILED", "4 an internal error",
                                                              "130 Ctrl-C", "143 SIGTERM", "129 SIGHUP"))


def test_an_internal_error_is_status_4_with_its_traceback(monkeypatch, capsys):
    from ts_drake import cli as ts_cli

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(ts_cli, "cmd_diagram", broken)
    assert ts_cli.main(["diagram", "--out", "x.svg"]) == 4
    err = capsys.readouterr().err
    assert "ZeroDivisionError: a bug" in err and err.rstrip().endswith("ts-drake: internal error (a bug in ts_drake: "
                                                                       "the traceback above says where)")


@pytest.mark.parametrize("sig, status", [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_signal_while_the_modules_load_ends_with_its_status(sig, status, tmp_path):
    # One that arrives while a compiled module initialises surfaces as that module's ImportError.
    import signal
    import time

    for delay in (0.3, 0.8):
        proc = subprocess.Popen([sys.executable, "-m", "ts_drake.cli", "run", "--quiet", "diagrams/po_short.yaml",
                                 "--out", str(tmp_path / "never")], cwd=ROOT, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        proc.send_signal(getattr(signal, sig))
        _, stderr = proc.communicate(timeout=60)
        # -N: the process ended by the signal's own action, which the shell reports as 128 + N too (seen once in
        # a fresh clone's CI for SIGINT at 0.3 s, after the one-line message; the cause was not isolated).
        assert proc.returncode in (status, 128 - status) and "Traceback" not in stderr, \
            (delay, proc.returncode, stderr[-2000:])
        assert not (tmp_path / "never").exists()


def test_a_signal_raised_where_python_cannot_propagate_it_prints_no_traceback():
    """A signal that lands in a weakref callback (importlib's module-lock cleanup, seen in a fresh clone's CI)
    or a __del__ is "unraisable": Python prints it with a traceback and goes on. The ending signal's own
    exception is left to the next checkpoint, silently; any other unraisable exception is still reported."""
    script = textwrap.dedent("""
        import signal
        from ts_drake import ending
        ending.end_on_signals()

        class Raises:
            def __init__(self, error):
                self.error = error

            def __del__(self):
                raise self.error

        Raises(ValueError("still reported"))
        ending.RECEIVED.append(signal.SIGINT)
        Raises(KeyboardInterrupt())
        ending.end_if_received()
    """)
    proc = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.stderr.count("Traceback") == 2, proc.stderr  # the ValueError's, and end_if_received's own
    assert "ValueError: still reported" in proc.stderr and "Exception ignored" in proc.stderr
    assert proc.stderr.count("Exception ignored") == 1 and proc.returncode != 0


@pytest.mark.parametrize("sig, status", [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_signal_whose_exception_a_library_swallowed_still_ends_the_command(sig, status, monkeypatch, capsys):
    """A library that imports an optional module under `except ImportError` swallows the exception a signal
    raised inside that import; the signal is recorded all the same, and the command ends by it before it runs
    anything (a run once went on to write its outputs and exit 0)."""
    import signal

    from ts_drake import cli as ts_cli
    from ts_drake import ending

    monkeypatch.setattr(ending, "RECEIVED", [getattr(signal, sig)])
    monkeypatch.setattr(ts_cli, "RECEIVED", ending.RECEIVED)
    monkeypatch.setattr(ts_cli, "cmd_diagram", lambda args: pytest.fail("the command ran"))
    monkeypatch.setattr(ts_cli, "end_on_signals", lambda: None)  # keep pytest's own handlers
    assert ts_cli.main(["diagram", "--out", "x.svg"]) == status
    assert "earlier results were left as they were" in capsys.readouterr().err


@pytest.mark.slow
def test_usage_errors_are_one_line():
    for args, message in ((["bench", "--trials", "1e3"], "ts-drake bench: error: argument --trials: invalid int "
                                                          "value: '1e3' (see ts-drake bench --help)"),
                          (["run", "--fast"], "unrecognized arguments: --fast"),
                          ([], "the following arguments are required: command")):
        refused(cli(*args, timeout=60), message)
    refused(cli("run", "x" * 5000, timeout=60), "is longer than the system allows")
    refused(cli("run", "diagrams/po_short.yaml", "--out", "y" * 5000, timeout=60), "is longer than the system allows")
