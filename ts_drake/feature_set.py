"""FeatureSet: the tracked features of one image, as the feature sources publish them."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FeatureSet:
    """Tracked features of one image. Pixels in Drake's convention (pixel centres at i + 0.5)."""

    frame: int  # image number; -1 before the first publication
    time: float  # when the image was taken [s]
    tracking: bool  # False while the source is lost
    ids: np.ndarray  # persistent feature ids (SLAM: map point ids)
    uv: np.ndarray  # left-image pixels (N x 2)
    depth: np.ndarray  # depth in the left camera [m]
    p_C: np.ndarray  # points in the left camera frame (N x 3)
    p_M: np.ndarray  # points in the source's map frame (N x 3); the camera frame for map-less sources

    def __deepcopy__(self, memo):
        return self  # immutable; Drake copies abstract state on every update

    def __len__(self):
        return len(self.ids)


@dataclass(frozen=True)
class Published:
    """One publication of a feature source: the robot pose it believes and the feature set."""

    time: float
    pose: np.ndarray  # planar robot pose (x, y, theta) in the world
    features: FeatureSet

    def __deepcopy__(self, memo):
        return self


def empty_features():
    return FeatureSet(-1, -np.inf, False, np.zeros(0, int), np.zeros((0, 2)), np.zeros(0), np.zeros((0, 3)),
                      np.zeros((0, 3)))
