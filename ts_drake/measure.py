"""The metrics of a simulated run, as metrics.json holds them.

The tracking metrics (ts_drake.metrics) come from the logged signals; every
system of the diagram that reports figures of its own (the SLAM, the VS+
tracker, the servo controller and its supervisor, the pose controller, the
frame grabber) does so through one method, `metrics(log) -> dict`, which
`measure` calls in the order the systems were added.
"""

from ts_drake import metrics


def reporting_systems(log):
    """The diagram's systems that report metrics of their own."""
    return [s for s in log.loop.diagram.GetSystems() if callable(getattr(s, "metrics", None))]


def measure(log):
    """metrics.json of a run (a ts_drake.simulation.SimulationLog): its labels, the paper's tracking
    metrics, the outcome, then each system's."""
    s, length = log.scenario, log.trajectory.length
    out = {
        "method": s.method,
        "trajectory": s.trajectory.name,
        "seed": s.random_seed,
        **metrics.tracking_metrics(log.times, log.actual, log.desired, log.command_times, log.command[:, 1],
                                   length),
        "length_m": length,
        "sim_time_s": log.sim_time_s,
        "wall_time_s": log.wall_time_s,
        "failed": bool(log.failure_reason),
        "failure_reason": log.failure_reason,
    }
    for system in reporting_systems(log):
        out.update(system.metrics(log))
    return out
