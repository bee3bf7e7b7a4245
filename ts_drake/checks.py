"""What every config's `check_...` function raises and the checks they share.

Each config dataclass has its checks beside it (`plant.unicycle.check_plant`, `servo.controller.check_servo`,
...): one-line `ConfigError`s naming the field by its path in the scenario. `scenario.validate` calls them
section by section, then checks the rules between sections, and reports every one as a ScenarioError.
"""

import math

from ts_drake.yaml_schema import show

MAX_RATE_HZ = 1000.0  # any rate above this is no sensor or controller a ground robot has


class ConfigError(ValueError):
    """A bad value of a config field: the message is one line and names the field."""


def require(ok, message):
    if not ok:
        raise ConfigError(message)


def is_finite_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def positive(value, name, unit=""):
    require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
            f"{name} must be a positive number{unit}, got {show(value)}")


def non_negative(value, name):
    require(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0,
            f"{name} must be >= 0, got {show(value)}")


def rate(value, name):
    positive(value, name, " [Hz]")
    require(value <= MAX_RATE_HZ, f"{name} must be at most {MAX_RATE_HZ:g} Hz, got {show(value)}")


def pose_list(values, name, allow_empty):
    """[x, y, yaw_deg], or [] where `allow_empty`."""
    if allow_empty and len(values) == 0:
        return
    require(len(values) == 3 and all(isinstance(v, (int, float)) and math.isfinite(v) for v in values),
            f"{name} must be [x, y, yaw_deg] (three finite numbers), got {show(values)}")
