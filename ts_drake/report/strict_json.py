"""JSON that strict parsers read: a number that is not finite (NaN, an infinity) is written as null.

Python's json writes NaN and Infinity, which are not JSON; metrics.json and `run --json` use this instead.
A null metric has no value for the run (nothing measured it, or it overflowed), docs/usage.md.
"""

import json
import math


def finite(value):
    """`value` with every non-finite float, at any depth, replaced by None."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    if hasattr(value, "item") and getattr(value, "shape", None) == ():  # a numpy scalar
        return finite(value.item())
    return value


def dumps(value, **kwargs):
    return json.dumps(finite(value), allow_nan=False, **kwargs)
