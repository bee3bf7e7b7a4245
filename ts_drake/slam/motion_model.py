"""The motion model: where the camera is predicted at a new frame, for the projection search to look around.

"constant_velocity" is ORB-SLAM2's: the last frame's velocity (a twist in the camera frame, per second)
carried on. While tracking is lost it extrapolates for at most `lost_extrapolation_s` after the last good
frame, then stands still. "commanded" is TS+'s coupling of the controller to the SLAM: the motion the
robot's commands made since the last frame, as the plant applied them (a CommandHistory), carried through
the camera's mount; before the first command it falls back on the constant velocity.
"""

import gtsam
import numpy as np

from ts_drake.commands import CommandHistory
from ts_drake.slam.geometry import invert, planar_transform

MOTION_PRIORS = ("constant_velocity", "commanded")
COMMANDS_KEPT = 64  # command changes kept: 2 s at 30 Hz, beyond any time the estimator goes without a frame


class MotionModel:
    def __init__(self, prior="constant_velocity", lost_extrapolation_s=0.5, camera_mount=None):
        """camera_mount: the camera in the robot frame (4 x 4), for the commanded prior."""
        if prior not in MOTION_PRIORS:
            raise ValueError(f"slam.motion_prior must be one of {', '.join(MOTION_PRIORS)}, got '{prior}'")
        if prior == "commanded" and camera_mount is None:
            raise ValueError("the commanded motion prior needs the camera's mount on the robot")
        self.prior = prior
        self.lost_extrapolation_s = lost_extrapolation_s
        self.camera_mount = None if camera_mount is None else np.asarray(camera_mount, float)
        self.commands = CommandHistory(COMMANDS_KEPT)
        self.velocity = None  # se(3) twist per second of the camera, in its own frame
        self.reset()

    def reset(self):
        self.commands.clear()
        self.velocity = None

    def start(self):
        """At the map's first frame: at rest."""
        self.velocity = np.zeros(6)

    def record_command(self, t, v, w):
        """The command (v, w) the plant applies from time t (kept only when it changes)."""
        self.commands.record(t, v, w)

    def commanded_motion(self, last_time, time_s):
        """The camera's motion T_prev_curr (4 x 4) from `last_time` to `time_s` under the recorded commands, or None
        without the commanded prior or before its first command."""
        if self.prior != "commanded" or last_time is None or not len(self.commands):
            return None
        X_RC = self.camera_mount
        return invert(X_RC) @ planar_transform(*(float(a) for a in self.commands.motion(last_time, time_s))) @ X_RC

    def predict(self, T_last, last_time, time_s, lost, last_good_time):
        """The camera pose predicted at `time_s` from the pose T_last of the frame at `last_time`."""
        motion = self.commanded_motion(last_time, time_s)
        if motion is not None:
            return T_last @ motion
        dt = time_s - last_time
        if lost:  # extrapolate up to lost_extrapolation_s after the last good frame, then stand still
            dt = max(0.0, min(time_s, last_good_time + self.lost_extrapolation_s) - last_time)
        return T_last @ gtsam.Pose3.Expmap(self.velocity * dt).matrix()

    def update(self, T_before, T_after, dt):
        """The velocity of the motion from T_before to T_after over dt seconds."""
        self.velocity = gtsam.Pose3.Logmap(gtsam.Pose3(invert(T_before) @ T_after)) / dt

    def stop(self):
        """Lost for longer than the extrapolation: predict no motion."""
        self.velocity = np.zeros(6)
