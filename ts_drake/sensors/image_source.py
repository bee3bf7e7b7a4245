"""ImageFeatureSource: base LeafSystem of the feature sources that process camera images, with latency.

At the camera rate an unrestricted update evaluates the images (which renders
them), processes them and stores the result. The outputs are functions of that
state and the time: the result of the image taken at t_k appears at exactly
t_k + latency, and until then the previous one is shown. Whatever the source
keeps between frames (a map, the last frame's features) lives in a Python
object outside the context, so Drake never copies it; an initialization event
resets it, so each simulation starts afresh.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ts_drake.feature_set import Published, empty_features
from ts_drake.sensors.camera import CameraConfig
from ts_drake.sensors.frame_grabber import capture_frame, declare_image_inputs, render_metrics


class ImageFeatureSource(LeafSystem):
    """Base of the systems that turn camera images into tracked features, published one latency later.

    .. pydrake_system::

        name: ImageFeatureSource
        input_ports:
        - left_image
        - right_image (stereo)
        - depth_image (rgbd)
        output_ports:
        - pose_estimate
        - features

    `pose_estimate` is the robot's (x, y, theta) in the world as the source
    believes it, `features` the FeatureSet of the image. Subclasses implement
    `reset_source()` and `process(frame, latest) -> Published`; their
    `metrics(log)` includes the render figures of `render_metrics`.
    """

    def __init__(self, camera: CameraConfig, latency, start_pose, seed):
        super().__init__()
        self._camera, self._latency, self._seed = camera, latency, seed
        self._start = np.asarray(start_pose, float)
        self.render_seconds = []  # wall time of each frame's image evaluation (the rendering), for benchmarks
        self.left_input, self.right_input, self.depth_input = declare_image_inputs(self, camera.mode)
        self._state = self.DeclareAbstractState(AbstractValue.Make((self._initial(), self._initial())))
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
        return render_metrics(self.render_seconds)

    def _initial(self):
        return Published(-np.inf, self._start.copy(), empty_features())

    def _published(self, context):
        previous, latest = context.get_abstract_state(self._state).get_value()
        return latest if context.get_time() >= latest.time + self._latency - 1e-9 else previous

    def _reset(self, context, state):
        self.reset_source()
        self.render_seconds.clear()
        state.get_mutable_abstract_state(self._state).set_value((self._initial(), self._initial()))

    def _sample(self, context, state):
        frame, seconds = capture_frame(context, self.left_input, self.right_input, self.depth_input,
                                       self._camera.rate_hz, self._camera.pixel_noise_std, self._seed)
        self.render_seconds.append(seconds)
        _, latest = context.get_abstract_state(self._state).get_value()
        state.get_mutable_abstract_state(self._state).set_value((self._published(context), self.process(frame, latest)))

    def reset_source(self):
        raise NotImplementedError

    def process(self, frame, latest: Published) -> Published:
        raise NotImplementedError
