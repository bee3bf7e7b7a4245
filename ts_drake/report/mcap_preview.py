"""One moment of a run.mcap as a picture, read with the `mcap` package alone (no Foxglove needed):
`ts-drake mcap-preview RUN_MCAP [--time 37.0] [--out preview.png]`.

Draws what docs/foxglove_layout.json shows at --time: the left image with S (green: matched by the
TS law, orange: not) and S* (blue rings) and a magenta line from each matched S towards its S*, ten
times the error (as the log draws it); the true,
estimated and desired paths over the walls and the SLAM map; and y~, nF, v and w over the whole
run with a cursor at --time. It is also an example of reading the log in Python: every message is
decoded with the schema stored in the file.
"""

import io
import json
import struct
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mcap.decoder import DecoderFactory  # noqa: E402
from mcap.exceptions import McapError  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders  # noqa: E402

from ts_drake.atomic_file import write_atomic  # noqa: E402
from ts_drake.log_clock import CLOCK_METADATA  # noqa: E402

NS = 1e9


class NotARunLog(Exception):
    """The file is not a run.mcap this can draw, or the picture cannot be written: one line, naming the file."""


class JsonDecoders(DecoderFactory):
    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


def read(path):
    """{topic: [(simulation time s, decoded message)]}: the log times less the log's epoch."""
    messages = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoders(), JsonDecoders()])
        clock = {m.name: m.metadata for m in reader.iter_metadata()}.get(CLOCK_METADATA, {})
        epoch_ns = int(clock.get("epoch_ns", 0))
        for _, channel, message, decoded in reader.iter_decoded_messages():
            messages.setdefault(channel.topic, []).append(((message.log_time - epoch_ns) / NS, decoded))
    return messages


def at_or_before(items, t):
    """The last (time, message) of `items` at or before t (the first if none)."""
    times = [s for s, _ in items]
    return items[max(0, np.searchsorted(times, t + 1e-9) - 1)]


def draw_image(ax, messages, t):
    t_image, image = at_or_before(messages["/camera/left/image"], t)
    rgb = cv2.cvtColor(cv2.imdecode(np.frombuffer(image.data, np.uint8), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    ax.imshow(rgb, extent=(0, rgb.shape[1], rgb.shape[0], 0))
    stamp = image.timestamp.seconds + image.timestamp.nanos / NS
    drawn = [a for s, a in messages.get("/camera/left/features", [])
             if a.points and abs(a.points[0].timestamp.seconds + a.points[0].timestamp.nanos / NS - stamp) < 1e-6]
    for annotations in drawn:
        for c in annotations.circles:
            ax.add_patch(plt.Circle((c.position.x, c.position.y), c.diameter / 2, fill=False, color="#00ccff", lw=1))
        for p in annotations.points:
            uv = np.array([[q.x, q.y] for q in p.points])
            if p.type == 4:  # LINE_LIST
                for a, b in zip(uv[0::2], uv[1::2]):
                    ax.plot([a[0], b[0]], [a[1], b[1]], "-", color="magenta", lw=1.0)
            else:
                colours = [(c.r, c.g, c.b) for c in p.outline_colors]
                ax.scatter(uv[:, 0], uv[:, 1], s=9, c=colours)
        for text in annotations.texts:
            ax.text(text.position.x, text.position.y, text.text, color="white", fontsize=9,
                    bbox={"facecolor": "black", "alpha": 0.6, "lw": 0})
    ax.set_title(f"/camera/left/image at t = {t_image:.2f} s with /camera/left/features", fontsize=9)
    ax.set_axis_off()


def draw_scene(ax, messages, t):
    for update in (m for _, m in messages.get("/world", [])):
        for entity in update.entities:
            for triangles in entity.triangles:
                p = np.array([[q.x, q.y] for q in triangles.points])
                for quad in p.reshape(-1, 6, 2):
                    ax.plot(quad[:2, 0], quad[:2, 1], "-", color="0.6", lw=0.8)
    if messages.get("/map"):
        _, cloud = at_or_before(messages["/map"], t)
        xyz = np.frombuffer(cloud.data, np.float32).reshape(-1, 3)
        ax.plot(xyz[:, 0], xyz[:, 1], ".", color="0.35", ms=1.0, alpha=0.6, label="/map")
    for topic, colour in (("/pose/desired", "#4363d8"), ("/pose/true", "#3cb44b"), ("/pose/estimate", "#e6194b")):
        xy = np.array([[m.pose.position.x, m.pose.position.y] for s, m in messages.get(topic, []) if s <= t])
        if len(xy):
            ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, lw=1.2, label=topic)
            ax.plot(*xy[-1], "o", color=colour, ms=4)
    true = np.array([[m.pose.position.x, m.pose.position.y] for _, m in messages["/pose/true"]])
    lo, hi = true.min(axis=0) - 2.0, true.max(axis=0) + 2.0
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="best")
    ax.set_title("/world, /map and the poses (top view)", fontsize=9)


def draw_series(axes, messages, t):
    status, control = messages.get("/status", []), messages["/control"]
    rows = ((axes[0], status, [("lateral_error_m", "y~ [m]")]),
            (axes[1], status, [("nF", "nF"), ("matched", "matched")]),
            (axes[2], control, [("v", "v [m/s]"), ("v_desired", "v*")]),
            (axes[3], control, [("w", "w [rad/s]"), ("w_desired", "w*")]))
    end = messages["/pose/true"][-1][0]
    for ax, items, fields in rows:
        drawn = False
        for field, label in fields:
            xy = np.array([(s, m[field]) for s, m in items if m.get(field) is not None], float).reshape(-1, 2)
            if len(xy):
                ax.plot(xy[:, 0], xy[:, 1], lw=0.9, label=label)
                drawn = True
        if not drawn:  # e.g. nF of a method without a pool
            ax.text(0.5, 0.5, f"no {' or '.join(f for f, _ in fields)} in this log", transform=ax.transAxes,
                    ha="center", va="center", color="0.4")
        ax.set_xlim(0, end)
        ax.axvline(t, color="k", lw=0.8)
        if drawn:
            ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("simulation time [s]")


def preview(mcap, time, out):
    """Draws `mcap` at `time` s (None: the middle of the run, else clamped to it) into the PNG `out`; returns
    the time drawn."""
    mcap = Path(mcap)
    if not mcap.is_file():
        raise NotARunLog(f"{mcap} is not a file")
    try:
        messages = read(mcap)
    except (McapError, ValueError, OSError, struct.error) as e:
        raise NotARunLog(f"{mcap} is not a readable MCAP file ({type(e).__name__}: {str(e)[:80]})") from None
    if "/camera/left/image" not in messages or "/pose/true" not in messages:
        raise NotARunLog(f"{mcap} holds no camera images (a method without cameras, or not a ts-drake run log)")
    end = messages["/pose/true"][-1][0]
    t = end / 2 if time is None else min(max(time, 0.0), end)
    fig = plt.figure(figsize=(15, 8.5))
    grid = fig.add_gridspec(4, 3, width_ratios=[1.4, 1.0, 1.2])
    draw_image(fig.add_subplot(grid[:2, 0]), messages, t)
    draw_scene(fig.add_subplot(grid[2:, 0]), messages, t)
    draw_series([fig.add_subplot(grid[i, 1:]) for i in range(4)], messages, t)
    fig.suptitle(f"{mcap} at t = {t:.2f} s", fontsize=10)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    plt.close(fig)
    try:
        write_atomic(out, buffer.getvalue())
    except OSError as e:
        raise NotARunLog(f"cannot write {out} ({e.strerror or e})") from None
    return t
