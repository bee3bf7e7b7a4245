"""The SLAM map: map points with persistent ids, and keyframes.

Map points live in growable numpy arrays (one row per point ever created), so
projection of the whole map into a frame is a few vectorised operations, and a
point's row index is its id: ids are never reused, and a culled point keeps its
row with `alive` False.
"""

import sys
from dataclasses import dataclass

import numpy as np


@dataclass
class Keyframe:
    index: int  # keyframe number
    frame: int  # frame number it was taken at
    T_MC: np.ndarray  # 4 x 4 pose of the left camera in the map frame
    point_ids: np.ndarray  # observed map points
    u_left: np.ndarray  # their observations (OpenCV pixels)
    v: np.ndarray
    u_right: np.ndarray  # NaN for observations without stereo
    octave: np.ndarray


class MapPoints:
    def __init__(self, capacity=4096):
        self.count = 0
        self.position = np.zeros((capacity, 3))  # in the map frame
        self.descriptor = np.zeros((capacity, 32), np.uint8)
        self.alive = np.zeros(capacity, bool)
        self.first_keyframe = np.zeros(capacity, np.int64)
        self.visible = np.zeros(capacity, np.int64)  # frames it was predicted in view
        self.found = np.zeros(capacity, np.int64)  # frames it was tracked in
        self.observations = np.zeros(capacity, np.int64)  # keyframes observing it
        self.tracked_frames = np.zeros(capacity, np.int64)  # total frames tracked (its lifetime)
        self.rejected = np.zeros(capacity, np.int64)  # its observations refused as outliers
        # Where it was made (for evaluation against the scene, never used by the estimator): the time of
        # the keyframe's image and the point in that camera's frame.
        self.created_s = np.zeros(capacity)
        self.created_p_C = np.zeros((capacity, 3))

    def _grow(self, needed):
        capacity = len(self.alive)
        if needed <= capacity:
            return
        new = max(needed, 2 * capacity)
        for name in ("position", "descriptor", "alive", "first_keyframe", "visible", "found", "observations",
                     "tracked_frames", "rejected", "created_s", "created_p_C"):
            old = getattr(self, name)
            grown = np.zeros((new, *old.shape[1:]), old.dtype)
            grown[:capacity] = old
            setattr(self, name, grown)

    def add(self, positions, descriptors, keyframe, time_s=np.nan, p_C=None):
        """Creates points (`positions` in the map frame; `p_C` the same in the camera of the keyframe's image,
        taken at `time_s`); returns their ids."""
        n = len(positions)
        self._grow(self.count + n)
        ids = np.arange(self.count, self.count + n)
        self.position[ids] = positions
        self.descriptor[ids] = descriptors
        self.alive[ids] = True
        self.first_keyframe[ids] = keyframe
        self.visible[ids] = 1
        self.found[ids] = 1
        self.observations[ids] = 1
        self.tracked_frames[ids] = 1
        self.rejected[ids] = 0
        self.created_s[ids] = time_s
        self.created_p_C[ids] = np.nan if p_C is None else p_C
        self.count += n
        return ids

    @property
    def alive_ids(self):
        return np.nonzero(self.alive[: self.count])[0]


class SlamMap:
    def __init__(self):
        self.points = MapPoints()
        self.keyframes: list[Keyframe] = []
        self._observers: dict[int, list[int]] = {}  # point id -> keyframe indices

    def add_keyframe(self, keyframe: Keyframe):
        self.keyframes.append(keyframe)
        for pid in keyframe.point_ids:
            self._observers.setdefault(int(pid), []).append(keyframe.index)
        self.points.observations[keyframe.point_ids] = [len(self._observers[int(p)]) for p in keyframe.point_ids]

    def nbytes(self):
        """Approximate memory of the map [bytes]: point arrays, keyframe arrays, the observer lists.

        An estimate: each observer entry counts as a small int object, though Python shares those.
        """
        points = sum(getattr(self.points, name).nbytes for name in vars(self.points) if name != "count")
        keyframes = sum(getattr(kf, name).nbytes for kf in self.keyframes
                        for name in ("T_MC", "point_ids", "u_left", "v", "u_right", "octave"))
        observers = sys.getsizeof(self._observers) + sum(sys.getsizeof(v) + 28 * len(v)
                                                         for v in self._observers.values())
        return points + keyframes + observers

    def observers(self, point_id):
        return self._observers.get(int(point_id), [])

    def remove_observation(self, keyframe_index, point_id):
        kf = self.keyframes[keyframe_index]
        keep = kf.point_ids != point_id
        for name in ("point_ids", "u_left", "v", "u_right", "octave"):
            setattr(kf, name, getattr(kf, name)[keep])
        observers = self._observers.get(int(point_id), [])
        if keyframe_index in observers:
            observers.remove(keyframe_index)
        self.points.observations[point_id] = len(observers)
        if not observers:
            self.points.alive[point_id] = False

    def cull(self, current_keyframe, min_found_ratio=0.25, grace_keyframes=2):
        """Removes points that are rarely found where predicted, or not re-observed soon after creation."""
        p = self.points
        ids = p.alive_ids
        ratio = p.found[ids] / np.maximum(p.visible[ids], 1)
        unreliable = (p.visible[ids] >= 5) & (ratio < min_found_ratio)
        young_unseen = ((current_keyframe - p.first_keyframe[ids]) >= grace_keyframes) & (p.observations[ids] < 2)
        culled = ids[unreliable | young_unseen]
        p.alive[culled] = False
        return culled
