"""What one `ts-drake bench` invocation runs, typed: the CLI makes a BenchConfig from its arguments, and
`bench.run.bench` takes nothing else."""

import dataclasses
from dataclasses import dataclass
from pathlib import Path


@dataclass
class BenchConfig:
    # The suite to run, a name of bench.suites.SUITES.
    suite: str = "short"
    # Run these methods on every template of the suite; None: the suite's own methods for each template.
    methods: tuple[str, ...] | None = None
    # Only these templates of the suite; None: all of them.
    templates: tuple[str, ...] | None = None
    # Only these of the suite's conditions (a disturbance, an ablation variant, a gain); None: all of them.
    conditions: tuple[str, ...] | None = None
    # Trials per template, method and condition: trials first_trial..trials-1 (the suite maps trial k to its seed).
    trials: int = 5
    first_trial: int = 0
    # Trials at a time; None: 2 locally, the cluster's CPUs on Ray.
    jobs: int | None = None
    # "local" worker processes or "ray" tasks, on the cluster at `ray_address` (None: a local Ray instance).
    executor: str = "local"
    ray_address: str | None = None
    # YAML layered over every trial's scenario.
    scenario_text: str = ""
    # --suite fair: the folder of the gain choice (--suite gain_choice) whose chosen gains it runs.
    gains_from: Path | None = None
    # Take from this folder the done records of this run's very trials (the same trial, run at this commit)
    # instead of running them again: the reproduction's trials that the fair comparison shares.
    reuse_from: Path | None = None
    # Run again here the trials of each (template, seed) whose records ran on more than one processor class,
    # those not of this machine's class (their records kept in trials/other_processor/): pairs of one class.
    rerun_mixed: bool = False
    # The results folder.
    out: Path = Path("out") / "bench"
    # Keep the folder's finished trials and run the rest.
    resume: bool = False
    # Run nothing: rewrite the folder's results.csv and report from its trial records.
    report_only: bool = False

    @classmethod
    def from_options(cls, options):
        """A BenchConfig from an object with an attribute per field (argparse's Namespace); lists become tuples."""
        values = {f.name: getattr(options, f.name) for f in dataclasses.fields(cls) if hasattr(options, f.name)}
        for name in ("methods", "templates", "conditions"):
            if values.get(name) is not None:
                values[name] = tuple(values[name])
        return cls(**values)


# The options a run takes (all but the folder and --report-only), each with its default: --report-only takes
# none of them.
RUN_OPTIONS = {f.name: f.default for f in dataclasses.fields(BenchConfig) if f.name not in ("out", "report_only")}
