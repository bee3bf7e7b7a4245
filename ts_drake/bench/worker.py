"""One bench trial in its own process: `python -m ts_drake.bench.worker TRIAL_JSON RESULT_FILE`.

Drake's Python systems are never freed in-process, so every trial gets a fresh
interpreter. The result (metrics row and driven path) is pickled to RESULT_FILE
only when the trial ends; a crash leaves no file, and the driver records why.
"""

import json
import pickle
import platform
import sys
from pathlib import Path

import numpy as np

from ts_drake.bench.provenance import cpu_model
from ts_drake.bench.store import write_atomic
from ts_drake.bench.trials import Trial

PATH_PERIOD_S = 0.1  # the driven path is kept at 10 Hz for the overlay plots


def where():
    """{"node": the Ray node id (under Ray) or the host name, "cpu": its processor (wall times differ between
    processors), "code": the ts_drake package that ran}."""
    import ts_drake

    node = platform.node()
    if "ray" in sys.modules:
        import ray

        if ray.is_initialized():
            node = ray.get_runtime_context().get_node_id()
    return {"node": node, "cpu": cpu_model(), "code": str(Path(ts_drake.__file__).resolve().parent)}


def execute(trial: Trial):
    """Runs the trial; returns {"row": metrics and the node, "path": {"t", "actual", "desired"},
    "worker": where(), "mcap": the MCAP log's bytes or None}."""
    from ts_drake.bench.trials import trial_scenario
    from ts_drake.report.mcap_log import mcap_bytes
    from ts_drake.simulation import run

    scenario = trial_scenario(trial)
    result = run(scenario, progress=False)
    step = max(1, round(PATH_PERIOD_S / scenario.outputs.log_period))
    path = {"t": result.times[::step], "actual": result.actual[::step], "desired": result.desired[::step]}
    worker = where()
    return {"row": {**result.metrics, "node": worker["node"]},
            "path": {k: np.asarray(v, dtype=np.float32) for k, v in path.items()}, "worker": worker,
            "mcap": mcap_bytes(result.log)}


def main(argv):
    out = execute(Trial(**json.loads(argv[1])))
    write_atomic(argv[2], pickle.dumps(out))


if __name__ == "__main__":
    main(sys.argv)
