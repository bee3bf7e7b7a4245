"""RunRecording: what a run's MCAP log needs beyond the logged signals, kept while it simulates.

The poses, commands, servo steps, pools and replenishments are already kept by
the diagram (its loggers and its systems' diagnostics); the MCAP writer
(ts_drake.report.mcap_log) reads them after the run. Four things are not: the
images, every tracked feature of each image (the servo steps keep only the
matched ones), the SLAM map as it was at each keyframe, and when each sensor
disturbance struck (the sources only count them). The image source
(ts_drake.sensors.image_source) hands them to a RunRecording when the scenario
asks for `outputs.mcap`. Images are JPEG-compressed at once: 70 s of raw
640 x 480 RGB would take 1.9 GB.
"""

import time
from dataclasses import dataclass, field

import cv2
import numpy as np


@dataclass(frozen=True)
class RecordedImage:
    frame: int  # image number k (taken at k / camera rate)
    time: float  # when it was taken [s]
    jpeg: bytes  # the left image as the feature source received it (sensor disturbances included)


@dataclass(frozen=True)
class RecordedFeatures:
    """The feature set a source published for one image: S, matched or not."""

    frame: int
    time: float  # when the image was taken [s]
    publish_time: float  # when the set was published (the time plus the latency, and any stall) [s]
    tracking: bool
    ids: np.ndarray  # (N,) int64
    uv: np.ndarray  # (N, 2) float32 pixels, top-left corner of the image at (0, 0)


@dataclass(frozen=True)
class RecordedMap:
    time: float  # when the keyframe's image was published [s]
    keyframes: int  # keyframes in the map then
    points_W: np.ndarray  # (N, 3) float32 live map points in the world frame [m]


def jpeg(rgb, quality):
    """JPEG bytes of an H x W x 3 RGB image at `quality` (OpenCV's scale, 1-100)."""
    ok, data = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("OpenCV could not JPEG-encode an image")
    return data.tobytes()


@dataclass
class RunRecording:
    """The images (every `image_stride`-th), feature sets, map snapshots and sensor events of a run, and
    the wall time spent compressing the images (for the performance benchmark)."""

    image_stride: int = 1
    jpeg_quality: int = 75  # outputs.mcap_jpeg_quality
    images: list = field(default_factory=list)
    features: list = field(default_factory=list)
    maps: list = field(default_factory=list)
    events: list = field(default_factory=list)  # (time, what) of each sensor disturbance: "frames_dropped", ...
    image_seconds: list = field(default_factory=list)  # wall time of each image's compression [s]

    def clear(self):
        self.images.clear()
        self.features.clear()
        self.maps.clear()
        self.events.clear()
        self.image_seconds.clear()

    def add_image(self, index, t, rgb):
        if index % self.image_stride:
            return
        start = time.perf_counter()
        self.images.append(RecordedImage(index, t, jpeg(rgb, self.jpeg_quality)))
        self.image_seconds.append(time.perf_counter() - start)

    def add_features(self, publish_time, features):
        self.features.append(RecordedFeatures(features.frame, features.time, publish_time, bool(features.tracking),
                                              np.asarray(features.ids, np.int64).copy(),
                                              np.asarray(features.uv, np.float32).reshape(-1, 2).copy()))

    def add_event(self, t, what):
        self.events.append((float(t), what))

    def add_map(self, t, keyframes, points_W):
        self.maps.append(RecordedMap(t, keyframes, np.asarray(points_W, np.float32).reshape(-1, 3).copy()))
