"""A trial: one closed-loop run of a method on a template with one seed, and its scenario.

Trials run in worker processes (ts_drake.bench.executors), one suite's at a time (ts_drake.bench.suites).
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Trial:
    method: str
    trajectory: str
    seed: int
    scenario_text: str | tuple = ""  # YAML layered over the trial's scenario (a tuple: layered in turn)
    condition: str = ""  # the named condition it runs under (a disturbance of --suite disturbances), or ""

    @property
    def key(self):
        """The trial's name, e.g. 'LRU-ts-3' or 'LRU-ts-3-walkers' (the bench's file name stem; its trial
        index is the seed)."""
        base = f"{self.trajectory}-{self.method}-{self.seed}"
        return f"{base}-{self.condition}" if self.condition else base


def layered(*texts):
    """A trial's scenario_text from scenario texts layered in turn, the empty ones left out: "" for none, the
    text itself for one (a trial's key does not change with how its text was put together), a tuple for more."""
    layers = tuple(t for t in texts if t)
    return layers if len(layers) > 1 else (layers[0] if layers else "")


def trial_scenario(trial: Trial):
    """The trial's Scenario: its method, template and seed, no replay, plots or MCAP log, then its scenario text."""
    from ts_drake.scenario import layer_text, load_scenario

    scenario = load_scenario(None, f"{{method: {trial.method}, trajectory: {{name: {trial.trajectory}}}, "
                                   "outputs: {replay: false, plots: false, mcap: false}}", trial.seed)
    texts = (trial.scenario_text,) if isinstance(trial.scenario_text, str) else trial.scenario_text
    for text in texts:
        if text:
            scenario = layer_text(scenario, text)
    return scenario
