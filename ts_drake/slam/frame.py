"""The features of one image as tracking sees them (ORB-SLAM2's Frame): keypoints, descriptors, stereo."""

from dataclasses import dataclass

import numpy as np


@dataclass
class Features:
    """Keypoints of one left image (OpenCV pixel convention)."""

    uv: np.ndarray  # N x 2
    octave: np.ndarray  # N
    descriptors: np.ndarray  # N x 32 uint8
    u_right: np.ndarray  # N, NaN without a stereo match (RGB-D: a virtual right coordinate)
    depth: np.ndarray  # N, NaN without depth

    def __len__(self):
        return len(self.uv)


def hamming(a, b):
    """Row-wise Hamming distances between descriptor arrays (N x 32 uint8)."""
    return np.bitwise_count(np.bitwise_xor(a.view(np.uint64), b.view(np.uint64))).sum(axis=1)
