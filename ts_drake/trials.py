"""Many closed-loop runs, each in its own worker process.

Drake's Python systems are never freed in-process, so every trial gets a fresh
process (`maxtasksperchild=1`); results come back in the order asked.
"""

import multiprocessing
from dataclasses import dataclass


@dataclass(frozen=True)
class Trial:
    method: str
    trajectory: str
    seed: int
    scenario_text: str | tuple = ""  # YAML layered over the trial's scenario (a tuple: layered in turn)

    @property
    def key(self):
        """The trial's name, e.g. 'LRU-ts-3' (the bench's file name stem; its trial index is the seed)."""
        return f"{self.trajectory}-{self.method}-{self.seed}"


def trial_scenario(trial: Trial):
    """The trial's Scenario: its method, template and seed, no replay or plots, then its scenario text."""
    from ts_drake.scenario import layer_text, load_scenario

    scenario = load_scenario(None, f"{{method: {trial.method}, trajectory: {{name: {trial.trajectory}}}, "
                                   "outputs: {replay: false, plots: false}}", trial.seed)
    texts = (trial.scenario_text,) if isinstance(trial.scenario_text, str) else trial.scenario_text
    for text in texts:
        if text:
            scenario = layer_text(scenario, text)
    return scenario


def run_trial(trial: Trial):
    """Metrics of one trial."""
    from ts_drake.simulation import run

    return run(trial_scenario(trial), progress=False).metrics


def run_trials(trials, jobs=2, progress=True, ordered=True):
    """Runs the trials `jobs` at a time with a progress bar; yields their metrics, in the order asked
    or (`ordered` False) as they finish."""
    from tqdm import tqdm

    with multiprocessing.get_context("spawn").Pool(jobs, maxtasksperchild=1) as pool:
        results = (pool.imap if ordered else pool.imap_unordered)(run_trial, trials)
        yield from tqdm(results, total=len(trials), unit="trial", disable=not progress)
