"""run.mcap: a run as an MCAP log of Foxglove's well-known messages, stamped in simulation time.

Written after the simulation, from the diagram's logs and diagnostics and the
RunRecording (images, every feature set, map snapshots, sensor events). Every
message's log time is the simulation time at which its content existed in the
diagram, plus the log's epoch (outputs.mcap_epoch; none: the clock starts at 0);
messages are written in log-time order. The channels (docs/logging.md):

| topic | message | when |
|---|---|---|
| /world | SceneUpdate: the wall surfaces | once, at 0 |
| /tf | FrameTransforms | every logged pose (outputs.log_period) |
| /pose/true, /pose/desired, /pose/estimate | PoseInFrame | every logged pose |
| /camera/left/image | CompressedImage (JPEG) | every recorded image, when it is taken |
| /camera/left/calibration | CameraCalibration | with every image |
| /camera/left/features | ImageAnnotations: S, S*, S -> S* | with every image; published one latency later |
| /map | PointCloud of the SLAM map | at every keyframe |
| /control | JSON: v, w, v*, w*, the law's fallback and time | every logged command (plant.time_step) |
| /status | JSON: nF, tracking, replenishments, y~, events | every camera frame, when its features are due |

A message's header timestamp is its log time. An image's annotations are logged
at the image's time, so that a player that seeks back-fills the image and its own
annotations together; MCAP's publish_time holds when the SLAM published them
(the image's time plus the latency, and any stall), as the status does. Every
other message is published when it is logged.
"""

import bisect
import io
import json

import foxglove.messages as fm
import numpy as np
from mcap.writer import Writer

from ts_drake.log_clock import CLOCK_METADATA, epoch_nanoseconds
from ts_drake.report import foxglove_messages as msg
from ts_drake.scenario import world_sdf
from ts_drake.se2 import lateral_offsets
from ts_drake.sensors.camera import camera_info, left_camera_pose
from ts_drake.sensors.faults import servo_intrinsics
from ts_drake.servo.generator import desired_feature_set
from ts_drake.world.floor_plan import floor_plan
from ts_drake.world.layout import WALL_HEIGHT

CONTROL_SCHEMA = {
    "title": "ts_drake.Control", "type": "object",
    "properties": {
        "v": {"type": "number", "description": "applied linear velocity [m/s]"},
        "w": {"type": "number", "description": "applied turn rate [rad/s]"},
        "v_desired": {"type": "number", "description": "v* of g*(t) [m/s]"},
        "w_desired": {"type": "number", "description": "w* of g*(t) [rad/s]"},
        "fallback": {"type": ["boolean", "null"], "description": "the TS law's last step applied the feedforward "
                     "only (too few matched features); null for pose-based control"},
        "law_ms": {"type": ["number", "null"], "description": "wall time of the TS law's last step [ms]"},
    },
    "required": ["v", "w", "v_desired", "w_desired", "fallback", "law_ms"],
}
STATUS_SCHEMA = {
    "title": "ts_drake.Status", "type": "object",
    "properties": {
        "frame": {"type": "integer", "description": "camera frame k, taken at k / camera.rate_hz"},
        "nF": {"type": ["integer", "null"], "description": "tracked features the current pool predicts "
               "(the replenishment supervisor's count); null when it did not check this frame"},
        "matched": {"type": ["integer", "null"], "description": "features the TS law matched at this frame"},
        "tracking": {"type": ["string", "null"], "description": "the SLAM's status of this frame (initialised, "
                     "ok, relocalised, lost), or tracking/lost for other sources; null without an image"},
        "replenishments": {"type": "integer", "description": "replenishments so far"},
        "replenished": {"type": "boolean", "description": "a replenishment happened at this frame"},
        "lateral_error_m": {"type": "number", "description": "y~: the signed offset from g*(t), perpendicular "
                            "to the desired heading [m]"},
        "events": {"type": "array", "items": {"type": "string"}, "description": "sensor disturbances of this "
                   "frame: frames_dropped, frames_skipped, dark_frames, latency_spikes"},
        "failure": {"type": "string", "description": "why the run stopped, on its last status; else empty"},
        "features_published_s": {"type": ["number", "null"], "description": "simulation time at which the "
                                 "source published this frame's features (its annotations' publish_time); null "
                                 "when it published none"},
    },
    "required": ["frame", "nF", "matched", "tracking", "replenishments", "replenished", "lateral_error_m",
                 "events", "failure", "features_published_s"],
}
# Each topic's message: a Foxglove message type (protobuf) or a JSON schema.
TOPIC_MESSAGES = {
    "/world": fm.SceneUpdate, "/tf": fm.FrameTransforms, "/pose/true": fm.PoseInFrame,
    "/pose/desired": fm.PoseInFrame, "/pose/estimate": fm.PoseInFrame, "/camera/left/image": fm.CompressedImage,
    "/camera/left/calibration": fm.CameraCalibration, "/camera/left/features": fm.ImageAnnotations,
    "/map": fm.PointCloud, "/control": CONTROL_SCHEMA, "/status": STATUS_SCHEMA,
}
TOPICS = tuple(TOPIC_MESSAGES)


def _last_at_or_before(times, t):
    """Index of the last of the sorted `times` at or before t (+1 ns), or -1."""
    return bisect.bisect_right(times, t + 1e-9) - 1


class _Messages:
    """(log time ns, order, topic, message, publish time ns) of every message on the log's clock (simulation
    time + epoch), sorted when written."""

    def __init__(self, epoch_ns):
        self.epoch_ns = epoch_ns
        self.items = []

    def ns(self, t):
        """Simulation time t [s] on the log's clock [ns]."""
        return self.epoch_ns + msg.nanoseconds(t)

    def add(self, t, topic, message, publish_t=None):
        """`message`, logged at t and published at publish_t (default: t), both in simulation time."""
        self.items.append((self.ns(t), len(self.items), topic, message, self.ns(t if publish_t is None else publish_t)))

    def sorted(self):
        return sorted(self.items, key=lambda item: item[:2])


def _pose_messages(out, log, X_RC):
    for i, t in enumerate(log.times):
        estimate = None if log.estimate is None else log.estimate[i]
        ns = out.ns(t)
        out.add(t, "/tf", msg.frame_transforms(ns, log.actual[i], estimate, X_RC))
        out.add(t, "/pose/true", msg.pose_in_frame(ns, log.actual[i]))
        out.add(t, "/pose/desired", msg.pose_in_frame(ns, log.desired[i]))
        if estimate is not None:
            out.add(t, "/pose/estimate", msg.pose_in_frame(ns, estimate))


def _control_messages(out, log, steps):
    step_times = [s.time for s in steps]
    for t, (v, w) in zip(log.command_times, log.command):
        v_desired, w_desired = log.trajectory.twist(t)
        i = _last_at_or_before(step_times, t)
        step = steps[i] if i >= 0 else None
        out.add(t, "/control", {"v": float(v), "w": float(w), "v_desired": float(v_desired),
                                "w_desired": float(w_desired),
                                "fallback": None if step is None else bool(step.fallback),
                                "law_ms": None if step is None else 1e3 * step.seconds})


def _step_at(steps, step_times, t):
    """The first servo step at or after t (the one that servoed on what was published at t), or None."""
    i = bisect.bisect_left(step_times, t - 1e-9)
    return steps[i] if i < len(steps) else None


NO_FEATURES = np.zeros((0, 2))


def _image_messages(out, log, recording, steps, pools, replenishment_times):
    """Each image, its calibration and its annotations, all at the image's time; the annotations are published
    when the source published its features (an image whose features came after the run ended, or never, has
    an empty set that says so)."""
    camera = log.scenario.camera
    info, X_RC = camera_info(camera), left_camera_pose(camera)
    K = servo_intrinsics(log.scenario)  # S* as the law saw it (the estimator's calibration)
    published = {f.frame: f for f in recording.features}
    step_times = [s.time for s in steps]
    for image in recording.images:
        ns = out.ns(image.time)
        out.add(image.time, "/camera/left/image", msg.compressed_image(ns, image.jpeg))
        out.add(image.time, "/camera/left/calibration", msg.camera_calibration(ns, info))
        features = published.get(image.frame)
        if features is None or features.publish_time > log.sim_time_s + 1e-9:
            text = "no features published" if features is None else "features not published before the run ended"
            out.add(image.time, "/camera/left/features",
                    msg.feature_annotations(ns, NO_FEATURES, None, NO_FEATURES, (NO_FEATURES, NO_FEATURES), text))
            continue
        step = _step_at(steps, step_times, features.publish_time) if steps else None
        desired_uv, pairs, matched = NO_FEATURES, (NO_FEATURES, NO_FEATURES), None
        text = "" if features.tracking else "lost"
        if step is not None and step.pool >= 0:
            desired = desired_feature_set(pools[step.pool], log.trajectory, step.time, X_RC, camera, K)
            desired_uv, pairs = desired.uv, (step.uv, step.uv_desired)
            matched = np.isin(features.ids, step.ids)
            if any(abs(t - step.time) < 1e-9 for t in replenishment_times):
                text = f"replenished: pool {step.pool}"
        out.add(image.time, "/camera/left/features",
                msg.feature_annotations(ns, features.uv, matched, desired_uv, pairs, text), features.publish_time)
def _status_messages(out, log, recording, steps, supervisor, slam):
    """One status per camera frame, at the time its features are due (the frame time plus the latency)."""
    camera = log.scenario.camera
    latency = getattr(log.loop.camera_consumer, "latency", 0.0) or 0.0
    published = {f.frame: f for f in recording.features} if recording else {}
    statuses = {r.time: r.status for r in slam.frame_records} if slam is not None else {}
    checks = {round(t, 6): n for t, n in supervisor.checks} if supervisor is not None else {}
    replenishments = [r.time for r in supervisor.replenishments] if supervisor is not None else []
    step_at = {round(s.time, 6): s for s in steps}
    events = {}
    for t, what in (recording.events if recording else []):
        events.setdefault(int(round(t * camera.rate_hz)), []).append(what)
    frames, status = int(np.floor(log.sim_time_s * camera.rate_hz + 1e-9)) + 1, None
    for k in range(frames):
        t_image = k / camera.rate_hz
        t = t_image + latency
        if t > log.sim_time_s + 1e-9:
            break
        features = published.get(k)
        tracking = statuses.get(features.time, "tracking" if features.tracking else "lost") if features else None
        step = step_at.get(round(t, 6))
        actual = log.positions_at([t])
        lateral = float(lateral_offsets(actual, log.trajectory.pose(t)[None])[0])
        count = _last_at_or_before(replenishments, t) + 1
        status = {"frame": k, "nF": checks.get(round(t, 6)), "matched": None if step is None else int(step.matched),
                  "tracking": tracking, "replenishments": count,
                  "replenished": any(abs(r - t) < 1e-9 for r in replenishments),
                  "lateral_error_m": lateral, "events": events.get(k, []), "failure": "",
                  "features_published_s": None if features is None else float(features.publish_time)}
        out.add(t, "/status", status)
    if log.failure_reason and status is not None:
        status["failure"] = log.failure_reason  # the last one


def mcap_bytes(log):
    """The run's log as bytes (a bench trial's, or for timing it), or None when it kept no RunRecording."""
    if log.recording is None:
        return None
    buffer = io.BytesIO()
    write_mcap(log, log.recording, buffer)
    return buffer.getvalue()


def _register_channels(writer):
    """{topic: channel id}, each channel with its schema stored in the file."""
    channels = {}
    for topic, message in TOPIC_MESSAGES.items():
        if isinstance(message, dict):
            schema = writer.register_schema(message["title"], "jsonschema", json.dumps(message).encode())
            channels[topic] = writer.register_channel(topic, "json", schema)
        else:
            stored = message.get_schema()
            schema = writer.register_schema(stored.name, stored.encoding, stored.data)
            channels[topic] = writer.register_channel(topic, stored.encoding, schema)
    return channels


def _encoded(message):
    return json.dumps(message).encode() if isinstance(message, dict) else message.encode()


def write_mcap(log, recording, path):
    """Writes the run (a SimulationLog and its RunRecording) to `path` (or a binary file object); returns the
    message count per topic."""
    scenario = log.scenario
    loop = log.loop
    X_RC = left_camera_pose(scenario.camera)
    steps = list(getattr(loop.controller, "steps", []))
    supervisor, slam = loop.supervisor, loop.slam
    out = _Messages(epoch_nanoseconds(scenario.outputs.mcap_epoch))
    out.add(0.0, "/world", msg.wall_scene(out.ns(0.0), floor_plan(world_sdf(scenario)).segments, WALL_HEIGHT))
    _pose_messages(out, log, X_RC)
    _control_messages(out, log, steps)
    if recording is not None and loop.camera_consumer is not None:
        pools = supervisor.pools if supervisor is not None else []
        replenishment_times = [r.time for r in supervisor.replenishments] if supervisor is not None else []
        _image_messages(out, log, recording, steps, pools, replenishment_times)
        for snapshot in recording.maps:
            if snapshot.time <= log.sim_time_s + 1e-9:
                out.add(snapshot.time, "/map", msg.point_cloud(out.ns(snapshot.time), snapshot.points_W))
    _status_messages(out, log, recording, steps, supervisor, slam)

    counts = dict.fromkeys(TOPICS, 0)
    stream = open(path, "wb") if not hasattr(path, "write") else path
    try:
        writer = Writer(stream)
        writer.start(profile="", library="ts_drake")
        writer.add_metadata(CLOCK_METADATA, {"epoch_ns": str(out.epoch_ns), "epoch": scenario.outputs.mcap_epoch,
                                             "clock": "simulation time + epoch_ns"})
        channels = _register_channels(writer)
        for ns, _, topic, message, publish_ns in out.sorted():
            writer.add_message(channels[topic], log_time=ns, data=_encoded(message), publish_time=publish_ns,
                               sequence=counts[topic])
            counts[topic] += 1
        writer.finish()
    finally:
        if stream is not path:
            stream.close()
    return {topic: n for topic, n in counts.items() if n}
