"""One bench trial in its own process: `python -m ts_drake.bench.worker TRIAL_JSON RESULT_FILE`.

Drake's Python systems are never freed in-process, so every trial gets a fresh
interpreter. The result (metrics row and driven path) is pickled to RESULT_FILE
only when the trial ends; a crash leaves no file, and the driver records why.
"""

import json
import pickle
import sys

import numpy as np

from ts_drake.bench.protocol import BenchTrial

PATH_PERIOD_S = 0.1  # the driven path is kept at 10 Hz for the overlay plots


def execute(trial: BenchTrial):
    """Runs the trial; returns {"row": metrics, "path": {"t", "actual", "desired"}}."""
    from ts_drake.simulation import run
    from ts_drake.trials import Trial, trial_scenario

    scenario = trial_scenario(Trial(trial.method, trial.trajectory, trial.seed, trial.scenario_text))
    result = run(scenario, progress=False)
    step = max(1, round(PATH_PERIOD_S / scenario.outputs.log_period))
    path = {"t": result.times[::step], "actual": result.actual[::step], "desired": result.desired[::step]}
    row = {"trial": trial.trial, **result.metrics}
    return {"row": row, "path": {k: np.asarray(v, dtype=np.float32) for k, v in path.items()}}


def main(argv):
    trial = BenchTrial(**json.loads(argv[1]))
    out = execute(trial)
    tmp = argv[2] + ".part"
    with open(tmp, "wb") as f:
        pickle.dump(out, f)
    import os

    os.replace(tmp, argv[2])


if __name__ == "__main__":
    main(sys.argv)
