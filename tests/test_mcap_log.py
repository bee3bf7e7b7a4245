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
from ts_drake.report.foxglove_messages import ERROR_LINE_SCALE
from ts_drake.report.mcap_log import CONTROL_SCHEMA, STATUS_SCHEMA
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


def read_log(path):
    """({topic: [(log time ns, decoded message)]}, {topic: [publish time ns]}), in file order."""
    messages, published = {}, {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoders(), JsonSchemaDecoders()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            messages.setdefault(channel.topic, []).append((message.log_time, decoded))
            published.setdefault(channel.topic, []).append(message.publish_time)
    return messages, published


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    """(RunResult, output folder, {topic: [(log time ns, decoded message)]} in file order, {topic: [publish
    time ns]})."""
    out = tmp_path_factory.mktemp("run")
    scenario = load_scenario(None, SCENARIO)
    result = run(scenario, progress=False)
    write_run_outputs(out, result, "")
    return result, out, *read_log(out / "run.mcap")


def _seconds(stamp):
    return stamp.seconds + 1e-9 * stamp.nanos


@pytest.mark.slow
def test_every_channel_is_written_and_every_message_decodes_with_its_schema(logged):
    _, _, messages, _ = logged
    assert set(messages) == {"/world", "/tf", "/pose/true", "/pose/desired", "/pose/estimate", "/camera/left/image",
                             "/camera/left/calibration", "/camera/left/features", "/map", "/control", "/status"}
    assert type(messages["/camera/left/image"][0][1]).__name__ == "CompressedImage"
    assert type(messages["/camera/left/features"][0][1]).__name__ == "ImageAnnotations"
    assert all(isinstance(m, dict) for _, m in messages["/status"] + messages["/control"])


@pytest.mark.slow
def test_message_counts_are_what_the_rates_imply(logged):
    result, _, messages, _ = logged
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
    assert len(messages["/camera/left/features"]) == len(images)  # every image has its set, published or not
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
    result, _, messages, _ = logged
    s = result.log.scenario
    latency_ns = round(s.slam.latency * NS)
    for t, image in messages["/camera/left/image"]:
        k = round(t * s.camera.rate_hz / NS)
        assert t == round(k * NS / s.camera.rate_hz) and round(_seconds(image.timestamp) * NS) == t
    published = logged[3]["/camera/left/features"]
    statuses = {m["frame"]: m for _, m in messages["/status"]}
    end_ns = round(result.metrics["sim_time_s"] * NS)
    pairs = list(zip(messages["/camera/left/image"], messages["/camera/left/features"], published))
    for (t_image, _), (t, annotations), publish_time in pairs:
        assert t == t_image and round(_seconds(annotations.points[-1].timestamp) * NS) == t_image  # on its image
        k = round(t_image * s.camera.rate_hz / NS)
        if t_image + latency_ns <= end_ns:
            assert publish_time == t_image + latency_ns  # published one latency later, as the status says
            assert round(statuses[k]["features_published_s"] * NS) == publish_time
        else:
            assert publish_time == t_image and not annotations.circles and annotations.texts
    assert all(p == t for topic, items in messages.items() if topic != "/camera/left/features"
               for (t, _), p in zip(items, logged[3][topic]))
    times, _ = read_tum(logged[1] / "actual.tum")
    assert np.allclose([t / NS for t, _ in messages["/pose/true"]], times, atol=1e-6)


@pytest.mark.slow
def test_the_log_is_in_file_order_of_time(logged):
    _, out, _, _ = logged
    with open(out / "run.mcap", "rb") as f:
        times = [message.log_time for _, _, message in make_reader(f).iter_messages(log_time_order=False)]
    assert times == sorted(times)


@pytest.mark.slow
def test_images_decode_to_the_camera_size_and_show_the_view_of_their_time(logged, camera_views):
    result, _, messages, _ = logged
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
    result, _, messages, _ = logged
    steps, recording = result.log.loop.controller.steps, result.log.recording
    latency = result.log.scenario.slam.latency
    published = {f.frame: f for f in recording.features}
    step_at = {round(s.time, 6): s for s in steps}
    statuses = {m["frame"]: m for _, m in messages["/status"]}
    checked = 0
    pairs = list(zip(messages["/camera/left/image"], messages["/camera/left/features"]))
    for (t_image, _), (_, annotations) in pairs[5::20]:
        k = round(t_image * result.log.scenario.camera.rate_hz / NS)
        step = step_at[round(t_image / NS + latency, 6)]
        if step.matched == 0:
            continue
        dots, lines = annotations.points
        uv = np.array([[p.x, p.y] for p in dots.points])
        assert np.allclose(uv, published[k].uv, atol=1e-4)  # S: every feature the SLAM published
        green = np.array([c.g > 0.5 and c.r < 0.5 for c in dots.outline_colors])
        assert green.sum() == step.matched == statuses[k]["matched"]
        assert np.allclose(np.sort(uv[green], axis=0), np.sort(step.uv, axis=0), atol=1e-4)  # the law's S ...
        ends = np.array([[p.x, p.y] for p in lines.points])  # from S towards S*, ten times the error
        assert np.allclose(ends[0::2], step.uv, atol=1e-4)
        assert np.allclose(ends[1::2], step.uv + ERROR_LINE_SCALE * (step.uv_desired - step.uv), atol=1e-3)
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
def test_a_seek_to_any_time_finds_each_image_with_its_own_annotations(logged):
    """A player that seeks back-fills the last message of each topic at or before the time; Foxglove's Image
    panel with synchronisation then draws the image only with annotations of the same stamp. At 200 random
    times that pair is the image's own (annotations logged one latency later gave image k with the set of
    k - 1 for 84 % of such seeks), and so is the pair of a seek to the last image."""
    _, _, messages, _ = logged
    images, features = messages["/camera/left/image"], messages["/camera/left/features"]
    image_times, feature_times = [t for t, _ in images], [t for t, _ in features]
    rng = np.random.default_rng(0)
    for seek in [*rng.uniform(image_times[0], image_times[-1] + 5e7, 200).astype(np.int64), image_times[-1]]:
        i = np.searchsorted(image_times, seek, side="right") - 1
        j = np.searchsorted(feature_times, seek, side="right") - 1
        image, annotations = images[i][1], features[j][1]
        stamps = {(a.timestamp.seconds, a.timestamp.nanos) for a in [*annotations.points, *annotations.circles]}
        assert stamps == {(image.timestamp.seconds, image.timestamp.nanos)}, seek
        assert annotations.points  # never a set the panel would drop


@pytest.mark.slow
def test_the_images_are_in_the_optical_frame_under_the_cameras_body_frame(logged):
    """REP-103: camera_left is the camera's body (x forward, y left, z up), camera_left_optical its optical
    frame (x right, y down, z forward); robot -> camera_left -> camera_left_optical is the left camera's pose."""
    from pydrake.common.eigen_geometry import Quaternion
    from pydrake.math import RigidTransform

    from ts_drake.sensors.camera import left_camera_pose

    result, _, messages, _ = logged
    _, image = messages["/camera/left/image"][0]
    _, calibration = messages["/camera/left/calibration"][0]
    assert image.frame_id == calibration.frame_id == "camera_left_optical"
    (_, annotations_tf), = [(t, m) for t, m in messages["/tf"][:1]]
    X = {f.child_frame_id: RigidTransform(Quaternion(f.rotation.w, f.rotation.x, f.rotation.y, f.rotation.z),
                                          [f.translation.x, f.translation.y, f.translation.z])
         for f in annotations_tf.transforms}
    X_RC = left_camera_pose(result.log.scenario.camera)
    assert np.allclose((X["camera_left"] @ X["camera_left_optical"]).GetAsMatrix4(), X_RC.GetAsMatrix4(), atol=1e-6)
    R_RB, R_RC = X["camera_left"].rotation().matrix(), X_RC.rotation().matrix()
    assert np.allclose(R_RB[:, 0], R_RC[:, 2]) and np.allclose(R_RB[:, 1], -R_RC[:, 0])  # forward, left
    assert np.allclose(R_RB[:, 2], -R_RC[:, 1]) and R_RB[2, 2] > 0.9  # up


@pytest.mark.slow
def test_poses_equal_the_tum_files(logged):
    _, out, messages, _ = logged
    for topic, name in (("/pose/true", "actual.tum"), ("/pose/estimate", "estimate.tum")):
        _, poses = read_tum(out / name)
        logged_poses = np.array([[m.pose.position.x, m.pose.position.y,
                                  2 * np.arctan2(m.pose.orientation.z, m.pose.orientation.w)]
                                 for _, m in messages[topic]])
        assert np.allclose(logged_poses[:, :2], poses[:, :2], atol=1e-6)
        assert np.allclose(np.angle(np.exp(1j * (logged_poses[:, 2] - poses[:, 2]))), 0.0, atol=1e-6)
    transforms = [m.transforms for _, m in messages["/tf"]]
    assert {(f.parent_frame_id, f.child_frame_id) for f in transforms[0]} == {
        ("world", "robot"), ("world", "robot_estimate"), ("robot", "camera_left"),
        ("camera_left", "camera_left_optical")}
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


@pytest.mark.slow
def test_every_panel_of_the_foxglove_layout_has_data_in_the_log(logged):
    """Imported with docs/foxglove_layout.json, the log fills every panel: each topic a panel names is in the
    log with messages of a schema that panel reads (as Foxglove Studio 1.48.0's code lists them), and each
    plotted field is in its channel's schema with values."""
    import foxglove_reference as ref

    from ts_drake.report.foxglove_layout import layout

    _, out, messages, _ = logged
    with open(out / "run.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    schema_of = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    panels = layout()["configById"]
    reads_3d = set(ref.foxglove_schemas_3d().values())
    for panel_id, config in panels.items():
        kind = panel_id.partition("!")[0]
        if kind == "ImageViewPanel":
            assert schema_of[config["cameraTopic"]] in ref.string_array("NORMALIZABLE_IMAGE_DATATYPES")
            for topic in config["enabledMarkerTopics"]:
                assert schema_of[topic] in ref.string_array("ANNOTATION_DATATYPES")
            named = [config["cameraTopic"], *config["enabledMarkerTopics"]]
        elif kind == "3D":
            named = [*config["topics"], "/tf"]
            assert all(schema_of[topic] in reads_3d for topic in named), panel_id
            frames = {f.child_frame_id for _, m in messages["/tf"][:1] for f in m.transforms}
            assert config["followTf"] in frames
        else:
            named = []
            for path in config["paths"]:
                topic, _, field = path["value"].partition(".")
                values = [m[field] for _, m in messages[topic] if m.get(field) is not None]
                assert len(values) > 10, path["value"]
                assert field in (STATUS_SCHEMA if topic == "/status" else CONTROL_SCHEMA)["properties"]
                named.append(topic)
        for topic in named:
            assert messages.get(topic), f"{panel_id}: no {topic} in the log"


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
    second = 1_000_000_000
    slam_only = _annotations_read_back(fm.feature_annotations(second, uv, None, np.zeros((0, 2)), none), tmp_path)
    dots, lines = slam_only.points  # `slam`: no pool, no law, so no lines
    assert not lines.points and lines.type == 4  # an empty LINE_LIST
    assert len(dots.points) == len(dots.outline_colors) == 3
    assert all(c.r > 0.9 and c.g < 0.6 for c in dots.outline_colors)  # orange: not servoed on
    servoed = _annotations_read_back(fm.feature_annotations(second, uv, [True, False, True], uv[[0, 2]] + 1.0,
                                                            (uv[[0, 2]], uv[[0, 2]] + 1.0)), tmp_path)
    dots, lines = servoed.points
    assert [c.r < 0.5 for c in dots.outline_colors] == [True, False, True] and len(lines.points) == 4  # green, orange
    assert len(servoed.circles) == 2
    # No features at all is still a set the Image panel can synchronise on: it needs a points or circle
    # annotation (Foxglove 1.48.0's normalizeAnnotations drops a message with neither).
    nothing = _annotations_read_back(fm.feature_annotations(second, none[0], None, none[0], none, "lost"), tmp_path)
    assert len(nothing.points) == 1 and not nothing.points[0].points and nothing.texts[0].text == "lost"
    with pytest.raises(ValueError, match="2 matched flags for 3 features"):
        fm.feature_annotations(second, uv, [True, False], np.zeros((0, 2)), none)


@pytest.mark.slow
def test_foxglove_layout_and_mcap_preview_are_commands_of_the_cli(logged, tmp_path):
    """`ts-drake foxglove-layout` writes the committed layout; `ts-drake mcap-preview` draws the logged run at the
    moment asked (clamped to the run), and refuses a file that is no run log with one line."""
    from cli_helpers import cli, refused

    from ts_drake.report.foxglove_layout import layout_json

    _, out, _, _ = logged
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


def test_the_logs_clock_starts_at_its_epoch_and_the_preview_reads_simulation_time(tmp_path):
    """outputs.mcap_epoch shifts every log time, publish time and header stamp by the same whole nanoseconds
    (the apps then show that date); the file says where its clock starts, and mcap-preview reads simulation
    time back."""
    from ts_drake.log_clock import CLOCK_METADATA, epoch_nanoseconds
    from ts_drake.report.mcap_preview import read

    epoch = "2026-12-25T09:00:00.123456+01:00"
    epoch_ns = epoch_nanoseconds(epoch)
    assert epoch_ns == 1_798_185_600_123_456_000 and epoch_nanoseconds("") == 0
    scenario = load_scenario(None, "{method: po, trajectory: {name: SS}, outputs: {replay: false, plots: false, "
                             f"mcap_epoch: '{epoch}'}}}}")
    result = run(scenario, progress=False)
    write_run_outputs(tmp_path, result, "")
    messages, published = read_log(tmp_path / "run.mcap")
    times = [t for items in messages.values() for t, _ in items]
    assert min(times) == epoch_ns and max(times) == epoch_ns + round(result.metrics["sim_time_s"] * NS)
    for (t, pose), p in zip(messages["/pose/true"], published["/pose/true"]):
        assert p == t == pose.timestamp.seconds * NS + pose.timestamp.nanos
    with open(tmp_path / "run.mcap", "rb") as f:
        clock = {m.name: m.metadata for m in make_reader(f).iter_metadata()}[CLOCK_METADATA]
    assert clock["epoch_ns"] == str(epoch_ns) and clock["epoch"] == epoch
    simulated = read(tmp_path / "run.mcap")["/pose/true"]
    assert simulated[0][0] == 0.0 and abs(simulated[-1][0] - result.metrics["sim_time_s"]) < 1e-9
