"""The range of every number in the scenario tree.

Each config dataclass lists its numeric fields' ranges in a class attribute `RANGES` (not a field, so YAML
never sets it), beside the fields whose meaning they follow from: a probability in [0, 1], a pyramid scale
above 1, an image a renderer can allocate. `check_ranges` applies them to a whole tree before anything runs;
rules between fields (a time step that divides a rate, a gain that keeps a discrete loop stable) are
scenario.py's. A test requires a range for every numeric field, so a new field cannot go without one.
"""

import dataclasses
import math
from dataclasses import dataclass

from ts_drake.yaml_schema import show


@dataclass(frozen=True)
class Range:
    low: float
    high: float
    unit: str = ""  # e.g. " m", " Hz"
    low_open: bool = False  # the low end itself is excluded
    high_open: bool = False

    def holds(self, value):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def __str__(self):
        return (f"in {'(' if self.low_open else '['}{self.low:g}, {self.high:g}{')' if self.high_open else ']'}"
                f"{self.unit}")


def closed(low, high, unit=""):
    """[low, high]."""
    return Range(low, high, unit)


def positive(high, unit=""):
    """(0, high]."""
    return Range(0, high, unit, low_open=True)


def probability():
    return Range(0, 1)


def check_ranges(config, error, where=""):
    """Raises `error` (one line naming the field's path) for the first number of the tree outside its range;
    None, where a field allows it, is no number and passes."""
    ranges = getattr(type(config), "RANGES", {})
    for f in dataclasses.fields(config):
        value, name = getattr(config, f.name), f"{where}{f.name}"
        if dataclasses.is_dataclass(value):
            check_ranges(value, error, f"{name}.")
        elif f.name in ranges and value is not None and not ranges[f.name].holds(value):
            raise error(f"{name} must be {ranges[f.name]}, got {show(value)}")


def numeric_fields_without_range(config_type, where=""):
    """Dotted paths of the numeric fields (int, float or optional ones) of a config tree that have no range."""
    import typing

    hints, ranges = typing.get_type_hints(config_type), getattr(config_type, "RANGES", {})
    missing = []
    for f in dataclasses.fields(config_type):
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            missing += numeric_fields_without_range(kind, f"{where}{f.name}.")
            continue
        if typing.get_origin(kind) is typing.Union:
            kind = next(a for a in typing.get_args(kind) if a is not type(None))
        if kind in (int, float) and f.name not in ranges:
            missing.append(f"{where}{f.name}")
    return missing
