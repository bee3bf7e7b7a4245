"""Seeded noise that depends only on (scenario seed, stream name, sample index).

Systems draw their k-th noise sample by index rather than from a stateful
generator, so a result does not depend on how often or in which order the
simulator evaluates them, and each noise source can be changed without
disturbing the others.
"""

import zlib

import numpy as np

_BLOCK = 4096


class SeededNoise:
    """Standard-normal samples of dimension `dim`, addressed by index k >= 0."""

    def __init__(self, seed, stream, dim):
        self._key = (int(seed) & 0xFFFFFFFF, zlib.crc32(stream.encode()))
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
