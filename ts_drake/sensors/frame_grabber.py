"""CameraFrameGrabber: samples the cameras at the frame rate, once per frame."""

import time
from dataclasses import dataclass

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageDepth32F, ImageRgba8U

from ts_drake import noise


@dataclass(frozen=True)
class CameraFrame:
    """One synchronised capture. Arrays are read-only; `index` -1 means no frame yet."""

    index: int
    time: float
    left: np.ndarray  # H x W x 3 uint8 RGB
    right: np.ndarray | None = None  # stereo mode
    depth: np.ndarray | None = None  # rgbd mode, H x W float32 metres (inf where nothing is in range)

    def __deepcopy__(self, memo):
        # Immutable: Drake copies abstract state on every update, and images are large.
        return self


EMPTY_FRAME = CameraFrame(-1, -np.inf, np.zeros((0, 0, 3), np.uint8))


def add_pixel_noise(image, sigma, rng):
    """Adds Gaussian noise of `sigma` grey levels, clipped to uint8."""
    if sigma <= 0:
        return image
    noisy = image.astype(np.float32) + rng.normal(0.0, sigma, image.shape).astype(np.float32)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def add_frame_noise(left, right, sigma, seed, k):
    """The pair (right may be None) with the sensor's read noise, read-only: frame k's own stream, the left
    image's draws first."""
    rng = noise.generator(seed, noise.PIXEL_NOISE, k)
    left = _readonly(add_pixel_noise(left, sigma, rng))
    return left, (None if right is None else _readonly(add_pixel_noise(right, sigma, rng)))


def rgb(image):
    """The RGB copy of an ImageRgba8U (OpenCV's copy is 30x faster than numpy's strided one)."""
    return cv2.cvtColor(image.data, cv2.COLOR_RGBA2RGB)


def _readonly(array):
    array.setflags(write=False)
    return array


def declare_image_inputs(system, mode):
    """Declares `left_image` and `right_image` (stereo) or `depth_image` (rgbd) on `system`."""
    left = system.DeclareAbstractInputPort("left_image", AbstractValue.Make(ImageRgba8U()))
    if mode == "stereo":
        return left, system.DeclareAbstractInputPort("right_image", AbstractValue.Make(ImageRgba8U())), None
    return left, None, system.DeclareAbstractInputPort("depth_image", AbstractValue.Make(ImageDepth32F()))


def capture_frame(context, left_input, right_input, depth_input, rate_hz, pixel_noise_std, seed):
    """Evaluates the image inputs once (this renders them) into a CameraFrame, with the pixel noise; returns
    (frame, seconds)."""
    k = int(round(context.get_time() * rate_hz))
    start = time.perf_counter()
    left = rgb(left_input.Eval(context))
    right = depth = None
    if right_input is not None:
        right = rgb(right_input.Eval(context))
    else:
        depth = np.array(depth_input.Eval(context).data[:, :, 0])
    seconds = time.perf_counter() - start
    left, right = add_frame_noise(left, right, pixel_noise_std, seed, k)
    frame = CameraFrame(k, context.get_time(), left, right, None if depth is None else _readonly(depth))
    return frame, seconds

def render_metrics(render_seconds):
    """The render figures of metrics.json from the wall seconds of each frame's image evaluation."""
    if not render_seconds:
        return {}
    return {"render_ms_median": 1e3 * float(np.median(render_seconds)), "frames": len(render_seconds),
            "render_s_total": float(np.sum(render_seconds))}


class CameraFrameGrabber(LeafSystem):
    """At `rate_hz`, evaluates the image inputs (which renders them) and stores a CameraFrame.

    .. pydrake_system::

        name: CameraFrameGrabber
        input_ports:
        - left_image
        - right_image (stereo)
        - depth_image (rgbd)
        output_ports:
        - frame

    The images are RGBA8 (depth: 32F); `frame` is the latest CameraFrame.
    `render_seconds` records the wall time of each capture (rendering happens
    inside the evaluation), for metrics (not state).
    """

    def __init__(self, *, rate_hz, mode, pixel_noise_std, seed, recording=None):
        super().__init__()
        self._rate_hz = rate_hz
        self._mode = mode
        self._pixel_noise_std = pixel_noise_std
        self._seed = seed
        self.render_seconds = []
        self.recording = recording  # a ts_drake.report.run_recording.RunRecording for the MCAP log, or None
        self.left_input, self.right_input, self.depth_input = declare_image_inputs(self, mode)
        self.robot_twist_input = self.command_input = None  # it neither blurs nor predicts: no motion inputs
        self._frame = self.DeclareAbstractState(AbstractValue.Make(EMPTY_FRAME))
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / rate_hz, 0.0, self._capture)
        self.frame_output = self.DeclareStateOutputPort("frame", self._frame)

    def metrics(self, log):
        return render_metrics(self.render_seconds)

    def _capture(self, context, state):
        frame, seconds = capture_frame(context, self.left_input, self.right_input, self.depth_input, self._rate_hz,
                                       self._pixel_noise_std, self._seed)
        self.render_seconds.append(seconds)
        if self.recording is not None:
            self.recording.add_image(frame.index, frame.time, frame.left)
        state.get_mutable_abstract_state(self._frame).set_value(frame)
