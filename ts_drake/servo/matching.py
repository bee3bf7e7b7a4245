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
    """The features of S (`tracked`) and S* (`desired`), anything with unique `ids`, that share an id,
    in the order of their ids (np.intersect1d's answer, found by a binary search, which costs less)."""
    t, d = np.asarray(tracked.ids), np.asarray(desired.ids)
    order_t, order_d = np.argsort(t, kind="stable"), np.argsort(d, kind="stable")
    t_sorted, d_sorted = t[order_t], d[order_d]
    if len(d) == 0:
        return Matched(t_sorted[:0], order_t[:0], order_d)
    at = np.minimum(np.searchsorted(d_sorted, t_sorted), len(d) - 1)
    shared = d_sorted[at] == t_sorted
    return Matched(t_sorted[shared], order_t[shared], order_d[at[shared]])
