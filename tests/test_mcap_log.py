"""run.mcap read back with the `mcap` package's reader (not the writer's library), every message decoded
with the schema stored in the file: counts, times, images, annotations and poses against the run."""

import json
import os
import subprocess
import sys

import cv2
import jsonschema
import numpy as np
import pytest
from mcap.decoder import DecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders

from ts_drake.report.files import read_tum, write_run_outputs
from ts_drake.scenario import load_scenario
from ts_drake.sensors.faults import frame_fate
from ts_drake.simulation import run

# One worker runs this file: its tests share one logged run.
pytestmark = pytest.mark.xdist_group("mcap")
ROOT = os.path.dirname(os.path.dirname(__file__))
# TS on SS (13 s) with 5 % of the frames dropped, and the images logged at half the camera rate.
SCENARIO = ("{method: ts, trajectory: {name: SS}, disturbances: {frame_drop_prob: 0.05}, "
            "outputs: {replay: false, mcap_image_rate_hz: 15}}")
NS = 1_000_000_000


class JsonSchemaDecoders(DecoderFactory):
    """Decodes JSON messages and validates each against its channel's JSON schema."""

    def decoder_for(self, message_encoding, schema):
        if message_encoding != "json" or schema is None or schema.encoding != "jsonschema":
            return None
        validator = jsonschema.Draft202012Validator(json.loads(schema.data))

        def decode(data):
            value = json.loads(data)
            validator.validate(value)
            return value

        return decode


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """(RunResult, output folder, {topic: [(log time ns, decoded message)]} in file order)."""
    out = tmp_path_factory.mktemp("run")
    scenario = load_scenario(None, SCENARIO)
    result = run(scenario, progress=False)
    write_run_outputs(out, result, "")
    messages = {}
    with open(out / "run.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoders(), JsonSchemaDecoders()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            messages.setdefault(channel.topic, []).append((message.log_time, decoded))
    return result, out, messages


def _seconds(stamp):
    return stamp.seconds + 1e-9 * stamp.nanos


@pytest.mark.slow
def test_every_channel_is_written_and_every_message_decodes_with_its_schema(logged):
    _, _, messages = logged
    assert set(messages) == {"/world", "/tf", "/pose/true", "/pose/desired", "/pose/estimate", "/camera/left/image",
                             "/camera/left/calibration", "/camera/left/features", "/map", "/control", "/status"}
    assert type(messages["/camera/left/image"][0][1]).__name__ == "CompressedImage"
    assert type(messages["/camera/left/features"][0][1]).__name__ == "ImageAnnotations"
    assert all(isinstance(m, dict) for _, m in messages["/status"] + messages["/control"])


@pytest.mark.slow
def test_message_counts_are_what_the_rates_imply(logged):
    result, _, messages = logged
    s, m = result.log.scenario, result.metrics
    rate, seed, end, latency = s.camera.rate_hz, s.random_seed, m["sim_time_s"], s.slam.latency
    # Images are taken before the end (an update at the end time is not processed), their features
    # published within it; every frame due within it has a status.
    due = [k for k in range(int(end * rate + 1e-9) + 1) if k / rate + latency <= end + 1e-9]
    taken = [k for k in range(int(end * rate + 1e-9) + 1)
             if k / rate < end - 1e-9 and not frame_fate(s.disturbances, seed, k, k / rate).dropped]
    assert len(taken) < len(due) - 5  # the drops happened
    images = [k for k in taken if k % 2 == 0]  # 15 of the camera's 30 Hz
    assert len(messages["/camera/left/image"]) == len(images)
    assert len(messages["/camera/left/calibration"]) == len(images)
    assert len(messages["/camera/left/features"]) == len([k for k in images if k in due])
    assert len(messages["/status"]) == len(due)
    logged_poses = round(end / s.outputs.log_period) + 1
    for topic in ("/tf", "/pose/true", "/pose/desired", "/pose/estimate"):
        assert len(messages[topic]) == logged_poses, topic
    assert len(messages["/control"]) == round(end / s.plant.time_step) + 1
    assert m["keyframes"] - 1 <= len(messages["/map"]) <= m["keyframes"]  # a keyframe of the last image is late
    assert len(messages["/world"]) == 1
    dropped = [msg["frame"] for _, msg in messages["/status"] if "frames_dropped" in msg["events"]]
    assert dropped == [k for k in due if frame_fate(s.disturbances, seed, k, k / rate).dropped]
    assert m["frames_dropped"] >= len(dropped) > 0


@pytest.mark.slow
def test_log_times_are_monotonic_and_are_the_simulation_times(logged):
    result, _, messages = logged
    s = result.log.scenario
    latency_ns = round(s.slam.latency * NS)
    for t, image in messages["/camera/left/image"]:
        k = round(t * s.camera.rate_hz / NS)
        assert t == round(k * NS / s.camera.rate_hz) and round(_seconds(image.timestamp) * NS) == t
    for (t_image, _), (t, annotations) in zip(messages["/camera/left/image"], messages["/camera/left/features"]):
        assert t == t_image + latency_ns  # published one latency after the image ...
        assert round(_seconds(annotations.points[0].timestamp) * NS) == t_image  # ... and drawn on it
    times, _ = read_tum(logged[1] / "actual.tum")
    assert np.allclose([t / NS for t, _ in messages["/pose/true"]], times, atol=1e-6)


@pytest.mark.slow
def test_the_log_is_in_file_order_of_time(logged):
    _, out, _ = logged
    with open(out / "run.mcap", "rb") as f:
        times = [message.log_time for _, _, message in make_reader(f).iter_messages(log_time_order=False)]
    assert times == sorted(times)


@pytest.mark.slow
def test_images_decode_to_the_camera_size_and_show_the_view_of_their_time(logged, camera_views):
    result, _, messages = logged
    camera = result.log.scenario.camera
    images = messages["/camera/left/image"]
    decoded = [cv2.imdecode(np.frombuffer(m.data, np.uint8), cv2.IMREAD_COLOR) for _, m in images]
    assert all(d.shape == (camera.height, camera.width, 3) for d in decoded)
    # The view rendered at the true pose of an image's time matches that image, not one 0.4 s away.
    log = result.log
    i = len(images) // 2
    t = images[i][0] / NS
    pose = [np.interp(t, log.times, log.actual[:, j]) for j in range(3)]
    camera_views.set_pose(pose)
    rendered = cv2.cvtColor(camera_views.color("left"), cv2.COLOR_RGB2GRAY).astype(float)
    error = [np.mean(np.abs(cv2.cvtColor(decoded[j], cv2.COLOR_BGR2GRAY) - rendered)) for j in (i, i + 6)]
    assert error[0] < 3.0 and error[1] > 2 * error[0], error


@pytest.mark.slow
def test_annotations_are_the_published_features_and_the_steps_of_features_png(logged):
    result, _, messages = logged
    steps, recording = result.log.loop.controller.steps, result.log.recording
    latency = result.log.scenario.slam.latency
    published = {f.frame: f for f in recording.features}
    step_at = {round(s.time, 6): s for s in steps}
    statuses = {t: m for t, m in messages["/status"]}
    checked = 0
    pairs = list(zip(messages["/camera/left/image"], messages["/camera/left/features"]))
    for (t_image, _), (t, annotations) in pairs[5::20]:
        k = round(t_image * result.log.scenario.camera.rate_hz / NS)
        step = step_at[round(t_image / NS + latency, 6)]
        if step.matched == 0:
            continue
        dots, lines = annotations.points
        uv = np.array([[p.x, p.y] for p in dots.points])
        assert np.allclose(uv, published[k].uv, atol=1e-4)  # S: every feature the SLAM published
        green = np.array([c.g > 0.5 and c.r < 0.5 for c in dots.outline_colors])
        assert green.sum() == step.matched == statuses[t]["matched"]
        assert np.allclose(np.sort(uv[green], axis=0), np.sort(step.uv, axis=0), atol=1e-4)  # the law's S ...
        ends = np.array([[p.x, p.y] for p in lines.points])
        assert np.allclose(ends[0::2], step.uv, atol=1e-4) and np.allclose(ends[1::2], step.uv_desired, atol=1e-4)
        circles = np.array([[c.position.x, c.position.y] for c in annotations.circles])
        for target in step.uv_desired:  # ... and its S*, among all of the pool's visible S*
            assert np.min(np.linalg.norm(circles - target, axis=1)) < 1e-4
        checked += 1
    assert checked >= 3
    # nF as metrics.json has it: the matched features of every step.
    matched = [m["matched"] for _, m in messages["/status"] if m["matched"] is not None]
    assert min(matched) == result.metrics["nf_min"]
    assert abs(np.mean(matched) - result.metrics["nf_mean"]) < 0.2


@pytest.mark.slow
def test_poses_equal_the_tum_files(logged):
    _, out, messages = logged
    for topic, name in (("/pose/true", "actual.tum"), ("/pose/estimate", "estimate.tum")):
        _, poses = read_tum(out / name)
        logged_poses = np.array([[m.pose.position.x, m.pose.position.y,
                                  2 * np.arctan2(m.pose.orientation.z, m.pose.orientation.w)]
                                 for _, m in messages[topic]])
        assert np.allclose(logged_poses[:, :2], poses[:, :2], atol=1e-6)
        assert np.allclose(np.angle(np.exp(1j * (logged_poses[:, 2] - poses[:, 2]))), 0.0, atol=1e-6)
    transforms = [m.transforms for _, m in messages["/tf"]]
    assert {(f.parent_frame_id, f.child_frame_id) for f in transforms[0]} == {
        ("world", "robot"), ("world", "robot_estimate"), ("robot", "camera_left")}
    robot = np.array([[f.translation.x, f.translation.y] for tf in transforms for f in tf
                      if f.child_frame_id == "robot"])
    _, actual = read_tum(out / "actual.tum")
    assert np.allclose(robot, actual[:, :2], atol=1e-6)


@pytest.mark.slow
def test_an_mcap_run_into_an_unwritable_folder_gives_the_usual_one_line_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a file where a folder should be")
    done = subprocess.run([sys.executable, "-m", "ts_drake.cli", "run", "diagrams/ts_short.yaml", "--scenario-text",
                           "{outputs: {mcap: true}}", "--out", str(blocker / "out")], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 2 and "is not writable" in done.stderr
    assert done.stderr.strip().count("\n") == 0 and "Traceback" not in done.stderr
    assert blocker.read_text() == "a file where a folder should be"


def test_bench_trials_write_no_mcap_unless_asked():
    from ts_drake.bench.trials import Trial, trial_scenario

    assert not trial_scenario(Trial("ts", "SS", 0)).outputs.mcap
    assert trial_scenario(Trial("ts", "SS", 0, "{outputs: {mcap: true}}")).outputs.mcap
    assert load_scenario(None, "").outputs.mcap  # a single run writes one by default


def test_the_foxglove_layout_is_committed_and_names_only_what_the_log_holds():
    from pathlib import Path

    from ts_drake.report.foxglove_layout import layout_json
    from ts_drake.report.mcap_log import CONTROL_SCHEMA, STATUS_SCHEMA, TOPICS

    text = (Path(ROOT) / "docs" / "foxglove_layout.json").read_text()
    assert text == layout_json(), "docs/foxglove_layout.json is stale: run ts-drake foxglove-layout"
    fields = {"/status": STATUS_SCHEMA["properties"], "/control": CONTROL_SCHEMA["properties"]}
    named = []

    def walk(node):
        if isinstance(node, dict):
            for key, value in node.items():
                if key in ("imageTopic", "calibrationTopic"):
                    named.append(value)
                elif key in ("annotations", "topics"):
                    named.extend(value)
                elif key == "value" and isinstance(value, str) and value.startswith("/"):
                    topic, _, field = value.partition(".")
                    assert field in fields[topic], value
                    named.append(topic)
                walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk(json.loads(text))
    assert set(named) <= set(TOPICS) and len(set(named)) >= 8


def _annotations_read_back(message, folder):
    """An ImageAnnotations message as the `mcap` reader decodes it from a one-message file."""
    import foxglove
    import foxglove.channels as fc

    context = foxglove.Context()
    channel = fc.ImageAnnotationsChannel("/a", context=context)
    writer = foxglove.open_mcap(folder / "a.mcap", allow_overwrite=True, context=context)
    channel.log(message, log_time=1)
    writer.close()
    with open(folder / "a.mcap", "rb") as f:
        return next(make_reader(f, decoder_factories=[ProtobufDecoders()]).iter_decoded_messages())[3]


def test_features_without_a_pool_are_drawn_unmatched_and_flags_must_match_the_features(tmp_path):
    from ts_drake.report import foxglove_messages as fm

    uv = np.array([[10.5, 20.5], [30.5, 40.5], [50.5, 60.5]])
    none = (np.zeros((0, 2)), np.zeros((0, 2)))
    slam_only = _annotations_read_back(fm.feature_annotations(1.0, uv, None, np.zeros((0, 2)), none), tmp_path)
    (dots,) = slam_only.points  # `slam`: no pool, no law
    assert len(dots.points) == len(dots.outline_colors) == 3
    assert all(c.r > 0.9 and c.g < 0.6 for c in dots.outline_colors)  # orange: not servoed on
    servoed = _annotations_read_back(fm.feature_annotations(1.0, uv, [True, False, True], uv[[0, 2]] + 1.0,
                                                            (uv[[0, 2]], uv[[0, 2]] + 1.0)), tmp_path)
    dots, lines = servoed.points
    assert [c.r < 0.5 for c in dots.outline_colors] == [True, False, True] and len(lines.points) == 4  # green, orange
    assert len(servoed.circles) == 2
    with pytest.raises(ValueError, match="2 matched flags for 3 features"):
        fm.feature_annotations(1.0, uv, [True, False], np.zeros((0, 2)), none)


@pytest.mark.slow
def test_foxglove_layout_and_mcap_preview_are_commands_of_the_cli(logged, tmp_path):
    """`ts-drake foxglove-layout` writes the committed layout; `ts-drake mcap-preview` draws the logged run at the
    moment asked (clamped to the run), and refuses a file that is no run log with one line."""
    from cli_helpers import cli, refused

    from ts_drake.report.foxglove_layout import layout_json

    _, out, _ = logged
    done = cli("foxglove-layout", "--out", str(tmp_path / "layout.json"))
    assert done.returncode == 0, done.stderr[-2000:]
    assert (tmp_path / "layout.json").read_text() == layout_json()

    done = cli("mcap-preview", str(out / "run.mcap"), "--time", "99", "--out", str(tmp_path / "p.png"))
    assert done.returncode == 0, done.stderr[-2000:]
    assert "t = 13.00 s" in done.stdout  # SS ends at 13 s
    picture = cv2.imread(str(tmp_path / "p.png"))
    assert picture.shape == (850, 1500, 3) and picture.std() > 10

    (tmp_path / "not.mcap").write_text("hello")
    refused(cli("mcap-preview", str(tmp_path / "not.mcap"), "--out", str(tmp_path / "q.png")), "not a readable MCAP")
    refused(cli("mcap-preview", str(tmp_path / "none.mcap")), "is not a file")
    assert not (tmp_path / "q.png").exists()
