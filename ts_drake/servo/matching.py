"""Feature correspondence by persistent id: the task of trajectory servoing pairs S and S* by id."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Matched:
    """The ids in both S and S*, and their rows in each."""

    ids: np.ndarray
    tracked: np.ndarray  # rows in S
    desired: np.ndarray  # rows in S*

    def __len__(self):
        return len(self.ids)


def match(tracked, desired):
    """The features of S (`tracked`) and S* (`desired`), anything with unique `ids`, that share an id."""
    ids, i, j = np.intersect1d(np.asarray(tracked.ids), np.asarray(desired.ids), assume_unique=True,
                               return_indices=True)
    return Matched(ids, i, j)
