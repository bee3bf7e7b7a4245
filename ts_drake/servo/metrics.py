"""Trajectory-servoing metrics of a run: how far it servoed, how many features, how fast the law."""

import numpy as np

from ts_drake import se2


def servo_metrics(steps, min_features, log_times, true_poses):
    """servo_distance_m: distance travelled while at least `min_features` were matched;
    nf_min / nf_mean: matched features per step once a pool exists; control_ms_median: the law's time."""
    if not steps:
        return {"servo_distance_m": 0.0, "nf_min": 0, "nf_mean": 0.0, "control_ms_median": 0.0, "fallback_steps": 0}
    travelled = se2.travelled(true_poses)
    times = np.array([s.time for s in steps])
    servoing = np.array([s.matched >= min_features and not s.fallback for s in steps])
    # Each step's command holds until the next step (the last one until the end of the log).
    ends = np.append(times[1:], log_times[-1])
    distance = np.interp(ends, log_times, travelled) - np.interp(times, log_times, travelled)
    pooled = np.array([s.pool >= 0 for s in steps])
    counts = np.array([s.matched for s in steps])[pooled]
    law_ms = [1e3 * s.seconds for s in steps if not s.fallback]
    return {
        "servo_distance_m": float(distance[servoing].sum()),
        "nf_min": int(counts.min()) if len(counts) else 0,
        "nf_mean": float(counts.mean()) if len(counts) else 0.0,
        "control_ms_median": float(np.median(law_ms)) if law_ms else 0.0,
        "fallback_steps": int(np.sum(~servoing & pooled)),
    }
