"""FrameTrackerSystem: the VS+ frame-to-frame tracker as an image feature source with latency."""

import numpy as np

from ts_drake.disturbances import DisturbanceConfig
from ts_drake.feature_set import FeatureSet, Published
from ts_drake.features.frame_to_frame import FrameToFrameTracker, FrameTrackerConfig
from ts_drake.sensors.camera import CameraConfig
from ts_drake.sensors.faults import miscalibrated
from ts_drake.sensors.image_source import ImageFeatureSource
from ts_drake.slam.camera_model import stereo_rig


class FrameTrackerSystem(ImageFeatureSource):
    """The VS+ tracker as an image feature source.

    .. pydrake_system::

        name: FrameTrackerSystem
        input_ports:
        - left_image
        - right_image (stereo)
        - depth_image (rgbd)
        - robot_twist (with motion blur)
        output_ports:
        - pose_estimate
        - features

    In `features` p_M is the camera frame (there is no map); `pose_estimate`
    is the start pose throughout: the tracker estimates no pose.
    """

    def __init__(self, camera: CameraConfig, config: FrameTrackerConfig, *, start_pose, seed,
                 disturbances: DisturbanceConfig | None = None, recording=None):
        super().__init__(camera, latency=config.latency, start_pose=start_pose, seed=seed, disturbances=disturbances,
                         recording=recording)
        rig = miscalibrated(stereo_rig(camera), disturbances or DisturbanceConfig(), seed)
        self.tracker = FrameToFrameTracker(rig, config, seed)
        self.seconds = []  # the tracker's wall time of every frame, for metrics (not state)

    def reset_source(self):
        self.tracker.reset()
        self.seconds.clear()

    def process(self, frame, latest):
        tracked = self.tracker.process(frame.left, frame.right, frame.depth)
        self.seconds.append(tracked.seconds)
        features = FeatureSet(frame.index, frame.time, len(tracked.ids) > 0, tracked.ids, tracked.uv + 0.5,
                              tracked.depth, tracked.p_C, tracked.p_C)
        return Published(frame.time, latest.pose, features)

    def metrics(self, log):
        lifetimes = self.tracker.track_frames
        return {
            "feature_lifetime_frames": float(lifetimes.mean()) if len(lifetimes) else 0.0,
            "tracker_ms_median": 1e3 * float(np.median(self.seconds)) if self.seconds else 0.0,
            "tracker_s_total": float(sum(self.seconds)),
            **super().metrics(log),
        }
