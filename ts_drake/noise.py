"""Every random draw of the project: seeded noise that depends only on (seed, stream, sample index).

Systems draw their k-th noise sample by index rather than from a stateful
generator, so a result does not depend on how often or in which order the
simulator evaluates them, and each noise source can be changed without
disturbing the others. What draws many numbers at once (pixel noise of a
frame, random wall points, textures) takes a `generator` keyed the same way.
"""

import zlib

import numpy as np

_BLOCK = 4096


class SeededNoise:
    """Standard-normal samples of dimension `dim`, addressed by index k >= 0."""

    def __init__(self, seed, stream, dim):
        self._key = (int(seed), zlib.crc32(stream.encode()))  # scenario seeds are below 2**31
        self._dim = dim
        self._blocks = {}

    def at(self, k):
        block, offset = divmod(int(k), _BLOCK)
        samples = self._blocks.get(block)
        if samples is None:
            rng = np.random.default_rng([*self._key, block])
            samples = self._blocks[block] = rng.standard_normal((_BLOCK, self._dim))
        return samples[offset]

    def constant(self, k=0):
        """A per-run draw (e.g. a calibration error), sample k of its own stream."""
        return self.at(k)


# Stream numbers of the generators below; each is part of the key that fixes its draws.
PIXEL_NOISE = 0xCA3E  # (seed, PIXEL_NOISE, frame): the pixel noise of one camera frame
WALL_POINTS = 0x6A11  # (seed, WALL_POINTS): the random wall points of exact features
WORLD_LAYOUT, WALL_TEXTURE, FLOOR_TEXTURE, CEILING_TEXTURE = 3, 7, 11, 13  # (stream, seed): the world's


def generator(*key):
    """A numpy Generator seeded by a key of non-negative integers (a scenario seed and a stream number)."""
    return np.random.default_rng(list(key))
