"""Hostile input: every defect found by trying 187 inputs as a new user would, each a one-line error (exit 2),
a bounded run, or a run reported as FAILED (exit 3); bench folders keep one writer and survive broken records."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from cli_helpers import FLAT_WORLD, ROOT, cli, refused  # tests/cli_helpers.py

from ts_drake.bench.store import BenchError, ResultStore
from ts_drake.scenario import ScenarioError, load_scenario
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.layout import distance_to_walls

NO_OUTPUT = "outputs: {replay: false, plots: false}"


# text -> message of the one-line error, for `load_scenario(None, text)`.
BAD_SCENARIOS = {
    "seed beyond a C int": ("{random_seed: 4294967296}", "random_seed must be an integer in [0, 2147483647]"),
    "one-pixel camera": ("{method: slam, camera: {width: 1}}", "camera.width must be an integer of at least 64 px"),
    "principal point outside": ("{method: po, camera: {enabled: 'on', principal_point: [700, 10]}}",
                                "camera.principal_point must lie inside the 640 x 480 image"),
    "world name too long": ("{world: " + "a" * 300 + "}", "world must be a folder name under models/world/"),
    "crawling speed": ("{trajectory: {speed: 1e-4}}", "makes the 4.0 m path last 40000 s (at most 3600 s)"),
    "speed above v_max": ("{trajectory: {speed: 2.5}}", "trajectory.speed must not exceed trajectory.near_identity"),
    "megahertz camera": ("{method: slam, camera: {rate_hz: 1e6}}", "camera.rate_hz must be at most 1000 Hz"),
    "latency above the frame period": ("{method: slam, camera: {rate_hz: 40}}",
                                       "lower slam.latency or camera.rate_hz"),
    "NaN mount": ("{camera: {mount_xyz: [.nan, 0, 0.3]}}", "camera.mount_xyz[0] must be a finite number"),
    "huge gain": ("{method: ts, servo: {gain: 1e6}}", "servo.gain must be at most camera.rate_hz (30)"),
    "unreachable threshold": ("{method: ts, replenishment: {threshold: 5000}}",
                              "replenishment.threshold must be below the most features a frame can have (800)"),
    "start outside the building": ("{trajectory: {start_pose: [1000, 0, 0]}}",
                                   "the desired path leaves world 'corridors' at (1000.0, 0.0) m"),
    "type error": ("{camera: {rate_hz: abc}}", "camera.rate_hz: expected a number, got 'abc'"),
    "type error in a list": ("{trajectory: {name: custom, waypoints: [[0, 0, 0], [1, x, 0]]}}",
                             "trajectory.waypoints[1][1]: expected a number, got 'x'"),
    "duplicate key": ("{method: po, method: ro}", "duplicate key 'method' at line 1, column 14"),
}


@pytest.mark.parametrize("case", list(BAD_SCENARIOS))
def test_bad_scenario_is_one_line_naming_the_field_and_its_layer(case):
    text, message = BAD_SCENARIOS[case]
    with pytest.raises(ScenarioError) as error:
        load_scenario(None, text)
    assert message in str(error.value) and "\n" not in str(error.value)
    assert "--scenario-text" in str(error.value)  # which layer held the field


def test_the_fast_camera_is_refused_only_where_a_latency_is_used():
    load_scenario(None, "{method: po, camera: {rate_hz: 40}}")  # po uses no latency
    load_scenario(None, "{method: ts, camera: {rate_hz: 40}, slam: {latency: 0.02}}")


def test_errors_name_the_file_that_set_the_field(tmp_path):
    path = tmp_path / "fast.yaml"
    path.write_text("method: slam\ncamera: {rate_hz: 40}\n")
    with pytest.raises(ScenarioError, match=r"\(set in .*fast\.yaml\)$"):
        load_scenario(path)
    with pytest.raises(ScenarioError, match=r"\(set in --seed\)$"):
        load_scenario(None, "", seed=2**40)


@pytest.mark.slow
@pytest.mark.parametrize("content, message", [(b"method: po\n# \xff\n", "not UTF-8 text (byte 0xff at offset 13)"),
                                              (b"", "the scenario file sets no field"),
                                              (b"# only a comment\n", "the scenario file sets no field")])
def test_bad_scenario_files(tmp_path, content, message):
    path = tmp_path / "s.yaml"
    path.write_bytes(content)
    refused(cli("run", str(path), "--out", str(tmp_path / "out")), message)
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_folder_is_not_a_scenario_file_and_a_file_is_not_an_output_folder(tmp_path):
    refused(cli("run", str(tmp_path)), "is a folder, not a YAML file")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    refused(cli("run", "diagrams/po_short.yaml", "--out", str(blocker)), "is a file, not a folder")
    for command in (["run"], ["bench"], ["bench-perf"], ["diagram"]):
        refused(cli(*command, "--out", ""), "--out must name a folder, got an empty path")


@pytest.mark.slow
def test_camera_and_world_errors_in_diagram_too(tmp_path):
    refused(cli("diagram", "--scenario-text", "{method: slam, camera: {width: 1}}", "--out", str(tmp_path / "d.svg")),
            "camera.width must be an integer of at least 64 px")
    broken = tmp_path / "broken.sdf"
    broken.write_text("<sdf version='1.9'><model name='x'><link name='l'>")
    for command in ("run", "diagram"):
        refused(cli(command, "--scenario-text", f"{{method: po, world: {broken}, {NO_OUTPUT}}}", "--out",
                    str(tmp_path / "o.svg")), "cannot be parsed")
    done = cli("run", "--scenario-text", "{world: " + "w" * 100_000 + "}")
    assert len(refused(done, "world must be a folder name")) < 400  # the name is not echoed whole


@pytest.mark.slow
def test_help_shows_the_defaults_and_the_exit_statuses():
    done = cli("run", "--help")
    text = " ".join(done.stdout.split())
    assert done.returncode == 0 and "about 3 minutes" in text and "(default: diagrams/default.yaml)" in text
    bench = " ".join(cli("bench", "--help").stdout.split())
    assert "(default: 5)" in bench and "(default: short)" in bench and "(default: local)" in bench
    from ts_drake.bench.protocol import protocol_trials

    short = dict.fromkeys(t.method for t in protocol_trials("short", trials=1))  # what --suite short runs
    assert f"short {' '.join(short)};" in bench
    assert "3 a run that completed as FAILED" in " ".join(cli("--help").stdout.split())


def test_the_floor_plan_is_the_loaded_worlds(tmp_path):
    # The corridors world, read from its mesh, agrees with the plan it was built from.
    plan = floor_plan(ROOT / "models" / "world" / "corridors" / "world.sdf")
    points = np.random.default_rng(0).uniform(-14.8, 14.8, (5000, 2))
    outside = distance_to_walls(points) > 0
    error = np.abs(plan.distance(points[outside]) - distance_to_walls(points[outside]))
    assert np.median(error) < 1e-6 and error.max() < 0.05  # rounded ends in the plan, square in the mesh
    assert plan.inside([[0.0, 0.0]])[0] and not plan.inside([[1000.0, 0.0]])[0]
    flat = tmp_path / "flat.sdf"
    flat.write_text(FLAT_WORLD)
    empty = floor_plan(flat)
    assert len(empty.segments) == 0 and np.isinf(empty.distance([[0.0, 0.0]])[0])


def test_the_wall_clearance_test_answers_as_the_distance_does():
    # A random walk of 2 cm steps through the corridors, in and out of 0.15 m of the walls:
    # the cached test and the distance itself agree at every step.
    plan = floor_plan(ROOT / "models" / "world" / "corridors" / "world.sdf")
    too_close = plan.closer_than(0.15)
    rng = np.random.default_rng(1)
    path = np.cumsum(np.vstack([[[5.0, 1.6]], rng.normal(0.0, 0.02, (3000, 2))]), axis=0)  # 0.3 m from a wall
    answers = np.array([too_close(p) for p in path])
    np.testing.assert_array_equal(answers, plan.distance(path) < 0.15)
    assert answers.any() and not answers.all()


@pytest.mark.slow
def test_a_run_in_a_world_without_walls_hits_none(tmp_path):
    flat = tmp_path / "flat.sdf"
    flat.write_text(FLAT_WORLD)
    done = cli("run", "--quiet", "--scenario-text", f"{{method: po, world: {flat}, trajectory: {{name: SS}}, "
               f"{NO_OUTPUT}}}", "--out", str(tmp_path / "out"))
    assert done.returncode == 0 and ": ok" in done.stdout, done.stdout + done.stderr[-1000:]
    refused(cli("run", "--scenario-text", f"{{method: ts, world: {flat}, servo: {{features: ground_truth}}}}"),
            "samples the walls of the corridors world only")


@pytest.mark.slow
@pytest.mark.parametrize("camera, reason", [
    ("width: 64, height: 48", "no tracked pose for 2.0 s at t = 2.00 s (it never initialised its map)"),
    # Heavy pixel noise: the map starts on the first image, then tracking fails image after image (how many
    # depends on the images: 51 of 52 by 1.7 s on the world before its textures were turned, 19 of 30 by 0.97 s).
    ("width: 320, height: 240, pixel_noise_std: 40", "the SLAM was lost in "),
])
def test_a_slam_without_a_trusted_pose_is_a_failed_run_exit_3(tmp_path, camera, reason):
    out = tmp_path / "out"
    done = cli("run", "--quiet", "--scenario-text", f"{{method: slam, trajectory: {{name: SS}}, camera: {{{camera}}}, "
               f"{NO_OUTPUT}}}", "--out", str(out))
    assert done.returncode == 3 and "FAILED" in done.stdout, done.stderr[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    assert m["failed"] and reason in m["failure_reason"] and m["sim_time_s"] < 2.5


@pytest.mark.slow
def test_a_folder_holds_exactly_the_files_of_the_last_run(tmp_path):
    out = tmp_path / "out"
    first = cli("run", "--quiet", "diagrams/po_short.yaml", "--out", str(out))
    assert first.returncode == 0 and {"estimate.tum", "replay.html", "run.mcap"} <= {p.name for p in out.iterdir()}
    (out / "notes.txt").write_text("mine")
    second = cli("run", "--quiet", "--scenario-text", "{method: ts, trajectory: {name: SS}, servo: {features: "
                 "ground_truth}, outputs: {replay: false, mcap: false}}", "--out", str(out))
    assert second.returncode == 0, second.stderr[-2000:]
    names = {p.name for p in out.iterdir()}
    assert names == {"actual.tum", "desired.tum", "features.png", "metrics.json", "scenario.yaml", "tracking.png",
                     "notes.txt"}
    assert not any(name in second.stdout for name in ("estimate.tum", "replay.html", "run.mcap"))


# The bench.
PO_SS = ["--methods", "po", "--suite", "short", "--templates", "SS"]


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["--scenario-text", "{method: ts, servo: {features: ground_truth}}"], "may not set method"),
    (["--scenario-text", "{random_seed: 7}"], "may not set random_seed"),
    (["--scenario-text", "{trajectory: {name: LRU}}"], "may not set trajectory.name"),
    (["--templates", "LRU"], "--templates: LRU is not in --suite short"),
    (["--trials", "0"], "--trials must be at least 1, got 0"),
    (["--executor", "ray", "--ray-address", "not-an-address"], "--ray-address must be HOST:PORT"),
    (["--executor", "ray", "--ray-address", "127.0.0.1:1"], "no Ray cluster answers there"),
    (["--scenario-text", "{camera: {rate_hz: 40}}", "--methods", "slam"], "lower slam.latency or camera.rate_hz"),
])
def test_bench_refuses_before_writing_anything(tmp_path, args, message):
    start = time.time()
    base = PO_SS if "--methods" not in args else ["--suite", "short", "--templates", "SS"]
    refused(cli("bench", *base, "--trials", "1", *args, "--out", str(tmp_path / "b")), message)
    assert time.time() - start < 30 and not (tmp_path / "b").exists()


@pytest.mark.slow
def test_a_bench_folder_is_resumed_only_with_the_engine_that_rendered_it(tmp_path):
    # A folder made before bench.json named the engine was rendered by VTK, the default then; resuming it
    # under today's default would mix two engines' trials in one table.
    out = tmp_path / "b"
    (out / "trials").mkdir(parents=True)
    manifest = '{"scenario_text": ""}\n'
    (out / "bench.json").write_text(manifest)
    args = ["bench", "--methods", "slam", "--suite", "short", "--templates", "SS", "--trials", "1", "--out", str(out)]
    refused(cli(*args, "--resume"), "holds trials rendered by camera.renderer 'vtk', and these would be rendered "
                                    "by 'moderngl'")
    assert (out / "bench.json").read_text() == manifest and not any((out / "trials").iterdir())
    # Trials that render nothing (po) mix with any; a recorded engine is held to; a new folder records it.
    ResultStore(out).open("", resume=True, renderer=None)
    held = tmp_path / "held"  # another folder: this process holds the first one's lock now
    held.mkdir()
    (held / "bench.json").write_text('{"scenario_text": "{camera: {renderer: gl}}", "renderer": "gl"}\n')
    with pytest.raises(BenchError, match="rendered by camera.renderer 'gl', and these would be rendered by 'vtk'"):
        ResultStore(held).open("{camera: {renderer: gl}}", resume=True, renderer="vtk")
    ResultStore(tmp_path / "fresh").open("", resume=False, renderer="moderngl")
    assert json.loads((tmp_path / "fresh" / "bench.json").read_text()) == {"scenario_text": "", "renderer": "moderngl"}


@pytest.mark.slow
def test_one_bench_driver_per_folder_and_broken_records_run_again(tmp_path):
    out = tmp_path / "b"
    args = ["bench", "--methods", "po", "--suite", "short", "--templates", "SS", "SWT", "--trials", "3", "--jobs",
            "1", "--out", str(out)]
    first = subprocess.Popen([sys.executable, "-m", "ts_drake.cli", *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not (out / "bench.json").exists() and time.time() < deadline:
        time.sleep(0.1)
    try:
        refused(cli(*args, "--resume"), f"is in use by another bench driver (pid {first.pid})")
    finally:
        if first.wait(timeout=300) != 0:
            first.send_signal(signal.SIGKILL)
    assert first.returncode == 0
    trials = out / "trials"
    kept = (trials / "SWT-po-2.json").read_bytes()
    (trials / "SS-po-0.json").write_bytes((trials / "SS-po-0.json").read_bytes()[:20])
    (trials / "SS-po-1.json").write_text("{}")
    (trials / "SWT-po-0.json").write_text("")
    again = cli(*args, "--resume")
    assert again.returncode == 0 and "Traceback" not in again.stderr, again.stderr[-2000:]
    for name in ("SS-po-0", "SS-po-1", "SWT-po-0"):
        assert f"trials/{name}.json is unreadable" in again.stderr and "its trial runs again" in again.stderr
        assert json.loads((trials / f"{name}.json").read_text())["status"] == "done"
    assert (trials / "SWT-po-2.json").read_bytes() == kept and "3 to run" in again.stderr
    (out / "bench.json").write_text('{"scenario')
    refused(cli(*args, "--resume"), "bench.json is unreadable")
