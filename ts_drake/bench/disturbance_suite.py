"""`ts-drake bench --suite disturbances`: each disturbance alone at a stated severity, then the mild ones
together, against the same methods and seeds undisturbed (its report: ts_drake.bench.robustness).
"""

import json

import numpy as np

SUITE = "disturbances"  # its name for --suite
TEMPLATES = ("STT", "LRU")
METHODS = ("slam", "ts", "ts_po", "ts_plus")
UNDISTURBED = "none"
COMBINED = "mild_combined"
SLIP_FACTOR = 3.0  # the slippery patch's slip std, times plant.slip_std
STRETCH_M = 4.0  # the textureless stretch and the slippery patch: this much of the path ...
CORRIDOR_HALF_WIDTH_M = 2.5  # ... and this far to each side of it (the corridor's walls)
BLACKOUT_S = 2.0  # mid-path
# The disturbances, mild ones first (see `disturbances`).
MILD = ("frame_drops", "latency_spikes", "pixel_noise", "exposure", "motion_blur", "calibration", "slippery")
HARD = ("blackout", "textureless")  # the SLAM must find itself again after these
ORDER = (*MILD, "walkers", *HARD)


def _stretch_box(trajectory):
    """A floor-plan box over STRETCH_M of the path around its middle, CORRIDOR_HALF_WIDTH_M to each side."""
    from ts_drake import se2

    arc = se2.travelled(trajectory.poses)
    middle = arc[-1] / 2
    xy = trajectory.poses[(arc >= middle - STRETCH_M / 2) & (arc <= middle + STRETCH_M / 2), :2]
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    across = int(np.argmin(hi - lo))  # the axis the stretch runs least along
    lo[across] -= CORRIDOR_HALF_WIDTH_M
    hi[across] += CORRIDOR_HALF_WIDTH_M
    return [round(float(v), 3) for v in (*lo, *hi)]


def disturbances(template):
    """{name: (scenario overrides as a dict, mild)} for a template, in the report's order."""
    from ts_drake.scenario import Scenario, load_scenario
    from ts_drake.trajectory.desired import make_trajectory

    g = make_trajectory(load_scenario(None, f"{{trajectory: {{name: {template}}}}}").trajectory)
    box = _stretch_box(g)
    mid = round(g.duration / 2, 3)
    slip = SLIP_FACTOR * Scenario().plant.slip_std
    return {
        "frame_drops": ({"disturbances": {"frame_drop_prob": 0.1}}, True),
        "latency_spikes": ({"disturbances": {"latency_spike_prob": 0.05, "latency_spike_s": 0.1}}, True),
        "pixel_noise": ({"camera": {"pixel_noise_std": 2.0}}, True),
        "exposure": ({"disturbances": {"exposure_gain_std": 0.3}}, True),
        "motion_blur": ({"disturbances": {"motion_blur": True, "exposure_s": 0.01}}, True),
        "calibration": ({"disturbances": {"calibration_error_pct": 1.0}}, True),
        "slippery": ({"disturbances": {"slip_patches": [[*box, slip]]}}, True),
        "walkers": ({"disturbances": {"walkers": 3}}, False),
        "blackout": ({"disturbances": {"blackouts": [[mid - BLACKOUT_S / 2, mid + BLACKOUT_S / 2]]}}, False),
        "textureless": ({"disturbances": {"textureless": [box]}}, False),
    }


def _merge(into, layer):
    for key, value in layer.items():
        if isinstance(value, dict):
            _merge(into.setdefault(key, {}), value)
        else:
            into[key] = value
    return into


def conditions(template):
    """{name: scenario text} of the suite on a template: undisturbed, each disturbance, the mild ones together."""
    table = disturbances(template)
    combined = {}
    for overrides, mild in table.values():
        if mild:
            _merge(combined, overrides)
    return {UNDISTURBED: "", **{name: json.dumps(o) for name, (o, _) in table.items()},
            COMBINED: json.dumps(combined)}


def suite_methods():
    """The suite's default methods."""
    return METHODS


def condition_names():
    """The suite's conditions, in the report's order."""
    return [UNDISTURBED, *ORDER, COMBINED]


def suite_trials(config):
    """The suite's trials (ts_drake.bench.trials.Trial) for a BenchConfig, trial index outermost."""
    from ts_drake.bench.trials import Trial, layered
    from ts_drake.disturbances import DisturbanceConfig
    from ts_drake.methods import METHODS as ALL_METHODS

    methods, templates, scenario_text, only = config.methods, config.templates, config.scenario_text, config.conditions
    out = []
    names = [n for n in TEMPLATES if not templates or n in templates]
    texts = {n: conditions(n) for n in names}
    for k in range(config.first_trial, config.trials):
        for name in names:
            for condition, text in texts[name].items():
                if only and condition not in only:
                    continue
                overrides = json.loads(text) if text else {}
                on_images = bool(DisturbanceConfig(**overrides.get("disturbances", {})).sensor_fields_set()
                                 or overrides.get("camera"))
                layers = layered(scenario_text, text)
                for method in methods or suite_methods():
                    if on_images and not ALL_METHODS[method].needs_images:
                        continue  # a fault of the images and no estimator to receive them (po, ro): nothing to run
                    out.append(Trial(method, name, k, layers, condition))
    return out
