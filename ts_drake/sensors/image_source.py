"""ImageFeatureSource: base LeafSystem of the feature sources that process camera images, with latency.

At the camera rate an unrestricted update evaluates the images (which renders
them), processes them and stores the result. The outputs are functions of that
state and the time: the result of the image taken at t_k appears at exactly
t_k + latency, and until then the previous one is shown. The scenario's sensor
disturbances act here: a dropped frame is never processed; a stalled one is
published its stall later, and the frames that arrive before then are skipped;
dark, blurred and flickering images, with the pixel noise added last (the sensor's
read noise, `faults.received_images`), are what the source receives. Whatever the source
keeps between frames (a map, the last frame's features) lives in a Python
object outside the context, so Drake never copies it; an initialization event
resets it, so each simulation starts afresh.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ts_drake.disturbances import DisturbanceConfig, blackout_seconds
from ts_drake.feature_set import Published, empty_features
from ts_drake.sensors import faults
from ts_drake.sensors.camera import CameraConfig
from ts_drake.sensors.frame_grabber import CameraFrame, capture_frame, declare_image_inputs, render_metrics


class ImageFeatureSource(LeafSystem):
    """Base of the systems that turn camera images into tracked features, published one latency later.

    .. pydrake_system::

        name: ImageFeatureSource
        input_ports:
        - left_image
        - right_image (stereo)
        - depth_image (rgbd)
        - robot_twist (with motion blur)
        output_ports:
        - pose_estimate
        - features

    `pose_estimate` is the robot's (x, y, theta) in the world as the source
    believes it, `features` the FeatureSet of the image. Subclasses implement
    `reset_source()` and `process(frame, latest) -> Published`; their
    `metrics(log)` includes the render figures of `render_metrics` and the disturbance counts.
    """

    def __init__(self, camera: CameraConfig, *, latency, start_pose, seed,
                 disturbances: DisturbanceConfig | None = None, recording=None):
        super().__init__()
        self._camera, self._latency, self._seed = camera, latency, seed
        self._disturbances = disturbances or DisturbanceConfig()
        self._start = np.asarray(start_pose, float)
        self.render_seconds = []  # wall time of each frame's image evaluation (the rendering), for benchmarks
        self.fault_counts = {}  # frames dropped, skipped while stalled, stalled and dark (not state: metrics)
        self.recording = recording  # a ts_drake.report.run_recording.RunRecording for the MCAP log, or None
        self.left_input, self.right_input, self.depth_input = declare_image_inputs(self, camera.mode)
        # The robot's (v, w), for motion blur only: the camera turns with the robot's yaw rate.
        self.robot_twist_input = None
        if self._disturbances.motion_blur:
            self.robot_twist_input = self.DeclareVectorInputPort("robot_twist", 2)
            self._K, self._yaw_axis_C = faults.blur_model(camera)
        self.command_input = None  # the robot's command, for a source whose motion prior reads it
        # (previous, latest, when latest is published): a stalled frame is published late.
        self._state = self.DeclareAbstractState(AbstractValue.Make(self._initial_state()))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._reset)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / camera.rate_hz, 0.0, self._sample)
        tickets = {self.time_ticket(), self.abstract_state_ticket(self._state)}
        self.pose_output = self.DeclareVectorOutputPort(
            "pose_estimate", 3, lambda c, out: out.SetFromVector(self._published(c).pose),
            prerequisites_of_calc=tickets)
        self.features_output = self.DeclareAbstractOutputPort(
            "features", lambda: AbstractValue.Make(empty_features()),
            lambda c, out: out.set_value(self._published(c).features), prerequisites_of_calc=tickets)

    @property
    def latency(self):
        return self._latency

    def metrics(self, log):
        out = {**render_metrics(self.render_seconds), **self.fault_counts}
        if self.fault_counts:
            out["blackout_s"] = blackout_seconds(self._disturbances, float(log.times[-1]))
        return out

    def _initial_state(self):
        initial = Published(-np.inf, self._start.copy(), empty_features())
        return initial, initial, -np.inf

    def _published(self, context):
        previous, latest, publish_time = context.get_abstract_state(self._state).get_value()
        return latest if context.get_time() >= publish_time - 1e-9 else previous

    def _reset(self, context, state):
        self.reset_source()
        self.render_seconds.clear()
        self.fault_counts.clear()
        if self.recording is not None:
            self.recording.clear()
        if self._disturbances.acts_on_sensors():  # then their counts go into the metrics
            self.fault_counts.update(frames_dropped=0, frames_skipped=0, latency_spikes=0, dark_frames=0)
        state.get_mutable_abstract_state(self._state).set_value(self._initial_state())

    def _count(self, name, t):
        self.fault_counts[name] = self.fault_counts.get(name, 0) + 1
        if self.recording is not None:
            self.recording.add_event(t, name)

    def _sample(self, context, state):
        t = context.get_time()
        k = int(round(t * self._camera.rate_hz))
        fate = faults.frame_fate(self._disturbances, self._seed, k, t)
        _, latest, publish_time = context.get_abstract_state(self._state).get_value()
        if fate.dropped:
            self._count("frames_dropped", t)
            return
        if t < publish_time - 1e-9:  # still busy with a stalled frame
            self._count("frames_skipped", t)
            return
        if fate.dark:
            self._count("dark_frames", t)
            frame = self._dark_frame(k, t)  # nothing to render: the lens is covered
        else:
            frame, seconds = capture_frame(context, self.left_input, self.right_input, self.depth_input,
                                           self._camera.rate_hz, 0.0, self._seed)  # the noise comes last
            self.render_seconds.append(seconds)
            blur = None
            if self.robot_twist_input is not None:
                omega_C = self._yaw_axis_C * self.robot_twist_input.Eval(context)[1]
                blur = (self._K, omega_C, self._disturbances.exposure_s)
            left, right = faults.received_images(frame.left, frame.right, fate, self._camera.pixel_noise_std,
                                                 self._seed, k, blur)
            frame = CameraFrame(frame.index, frame.time, left, right, frame.depth)
        if fate.stall_s > 0:
            self._count("latency_spikes", t)
        result = self.process(frame, latest)
        publish_time = t + self._latency + fate.stall_s
        if self.recording is not None:
            self.record(frame, result, publish_time)
        state.get_mutable_abstract_state(self._state).set_value((self._published(context), result, publish_time))

    def _dark_frame(self, k, t):
        black = np.zeros((self._camera.height, self._camera.width, 3), np.uint8)
        black.setflags(write=False)
        if self._camera.mode == "stereo":
            return CameraFrame(k, t, black, black, None)
        no_depth = np.full((self._camera.height, self._camera.width), np.inf, np.float32)
        no_depth.setflags(write=False)
        return CameraFrame(k, t, black, None, no_depth)

    def record(self, frame, result: Published, publish_time):
        """Keeps the image as the source received it, and the features it publishes, in `recording`."""
        self.recording.add_image(frame.index, frame.time, frame.left)
        self.recording.add_features(publish_time, result.features)

    def reset_source(self):
        raise NotImplementedError

    def process(self, frame, latest: Published) -> Published:
        raise NotImplementedError
