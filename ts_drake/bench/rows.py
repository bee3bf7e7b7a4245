"""The bench's rows (results.csv, typed): selecting them by suite, method and template."""

import numpy as np

from ts_drake.bench.protocol import templates_of
from ts_drake.methods import METHODS

METRICS = (("ale_cm", "ALE cm"), ("te_cm", "TE cm"))  # the tracking metrics of the tables and charts


def suites_of(rows):
    """{suite: its templates present in the rows, in the paper's order}, short first."""
    present = {r["trajectory"] for r in rows}
    suites = {s: [n for n in templates_of(s) if n in present] for s in ("short", "long")}
    return {s: names for s, names in suites.items() if names}


def methods_of(rows):
    """The methods present in the rows, in the order of ts_drake.methods."""
    present = {r["method"] for r in rows}
    return [m for m in METHODS if m in present]


def did_not_complete(row):
    """A failed trial (a result), or one that crashed or was interrupted (never a result)."""
    return bool(row["failed"]) or row["status"] != "done"


def failed_or_crashed(row):
    """A trial that did not complete and will not by --resume: failed (a result) or crashed. An interrupted
    one is still to run."""
    return did_not_complete(row) and row["status"] != "interrupted"


def completed(rows):
    return [r for r in rows if not did_not_complete(r)]


def select(rows, method=None, templates=None):
    return [r for r in rows if (method is None or r["method"] == method)
            and (templates is None or r["trajectory"] in templates)]


def values(rows, key):
    return [r[key] for r in rows if r.get(key) is not None]


def mean_of(rows, key):
    """The mean of a metric over the rows that have it; NaN for none."""
    v = values(rows, key)
    return float(np.mean(v)) if v else float("nan")
