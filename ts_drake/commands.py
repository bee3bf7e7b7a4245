"""The robot's commands (v, w) as they were applied, and the planar motion they made.

Shared by the SLAM's commanded motion prior (ts_drake.slam.motion_model), which keeps the commands as the
plant applied them, and the servo law's latency compensation (ts_drake.servo.controller), which keeps its
own commands in its Drake state. Each command is held from its start time until the next one starts.
"""

import numpy as np

from ts_drake.se2 import motion_under_commands


class CommandHistory:
    """The last `capacity` commands, as (start time, v, w) rows, oldest first."""

    def __init__(self, capacity, rows=()):
        self.capacity = capacity
        self._rows = [tuple(row) for row in rows][-capacity:]

    def __len__(self):
        return len(self._rows)

    @property
    def rows(self):
        return list(self._rows)

    def clear(self):
        self._rows.clear()

    def record(self, t, v, w, only_changes=True):
        """Adds the command applied from time t; with `only_changes`, only when (v, w) differs from the last."""
        if only_changes and self._rows and (self._rows[-1][1], self._rows[-1][2]) == (v, w):
            return
        self._rows.append((t, v, w))
        del self._rows[:-self.capacity]

    def motion(self, t_from, t_to):
        """The planar motion (x, y, theta) over [t_from, t_to] under these commands, in the robot frame at t_from."""
        return motion_under_commands(self._rows, t_from, t_to)

    def as_array(self):
        """The rows as a (capacity, 3) array, the unused oldest rows NaN: a fixed-size vector for a Drake state."""
        out = np.full((self.capacity, 3), np.nan)
        if self._rows:
            out[-len(self._rows):] = self._rows
        return out

    @staticmethod
    def from_array(rows):
        """The history of as_array's (capacity, 3) array."""
        rows = np.asarray(rows, float)
        return CommandHistory(len(rows), [tuple(r) for r in rows if np.isfinite(r[0])])
