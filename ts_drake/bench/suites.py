"""The bench's suites as data, like the methods: one `Suite` record per `ts-drake bench --suite NAME`, in one
registry. A suite says which templates, methods and conditions it runs, how its trials are made from a
BenchConfig, and which report it writes; bench.json records the suite of a folder, so `--resume` and
`--report-only` know it without guessing.
"""

from collections.abc import Callable
from dataclasses import dataclass

from ts_drake.bench import ablation_suite, disturbance_suite, fair_suite, gain_choice, protocol, sweeps
from ts_drake.bench.config import BenchConfig
from ts_drake.bench.robustness import robustness_chart, robustness_md
from ts_drake.bench.trials import Trial
from ts_drake.trajectory.templates import LONG, SHORT


@dataclass(frozen=True)
class Suite:
    name: str
    # One line for --suite's help.
    summary: str
    # The templates it runs (--templates picks some of them).
    templates: tuple[str, ...]
    # Its default methods on a template (--methods replaces them on every template).
    methods: Callable[[str], tuple[str, ...]]
    # The trials a configuration asks for, trial index outermost (a run cut short holds whole trials).
    trials: Callable[[BenchConfig], list[Trial]]
    # Writes its report into the folder: report(store, rows, header) -> the files written.
    report: Callable[..., list]
    # The named conditions its trials run under (a disturbance, a variant, a gain), which --conditions picks.
    conditions: tuple[str, ...] = ()

    def default_methods_text(self):
        """Its default methods, for --methods' help: one list, or one per template suite where they differ."""
        per = {}
        for name in self.templates:
            per.setdefault(self.methods(name), []).append(name)
        if len(per) == 1:
            return " ".join(next(iter(per)))
        return "; ".join(f"{' '.join(methods)} on {' '.join(names)}" for methods, names in per.items())


# The reports import matplotlib: each is imported when a report is written, so that the registry is cheap to
# read (the command line lists it).
def _protocol_report(store, rows, header):
    from ts_drake.bench.report import protocol_report

    return protocol_report(store, rows, header)


def _slam_report(store, rows, header):
    from ts_drake.bench.slam_report import slam_report

    return slam_report(store, rows, header)


def _protocol_suite(name, summary):
    def trials(c: BenchConfig):
        return protocol.protocol_trials(name, c.methods, c.trials, c.first_trial, c.templates, c.scenario_text)

    return Suite(name, summary, tuple(protocol.templates_of(name)), protocol.template_methods, trials,
                 _protocol_report)


def markdown_report(name, markdown, chart=None):
    """A suite's report: the file `name`, markdown(rows, header), and when there are rows the pictures that
    chart(rows, folder, header) writes."""
    def report(store, rows, header):
        from ts_drake.bench.store import write_atomic

        path = store.dir / name
        write_atomic(path, markdown(rows, header))
        return [path, *(chart(rows, store.dir, header) if chart is not None and rows else [])]

    return report


SUITES: dict[str, Suite] = {s.name: s for s in (
    _protocol_suite("short", "the paper's Table I: the five short templates"),
    _protocol_suite("long", "the paper's Table II: the four long templates"),
    _protocol_suite("all", "the paper's protocol: all nine templates"),
    Suite(fair_suite.SUITE, "the protocol on all nine templates with each controller at the gain the gain choice "
          "chose (--gains-from its folder)", tuple(SHORT + LONG), protocol.template_methods, fair_suite.suite_trials,
          _protocol_report),
    Suite(disturbance_suite.SUITE,
          "STT and LRU undisturbed, under each disturbance and under the mild ones together (docs/disturbances.md)",
          disturbance_suite.TEMPLATES, lambda _: disturbance_suite.METHODS, disturbance_suite.suite_trials,
          report=markdown_report("robustness.md", robustness_md, robustness_chart),
          conditions=tuple(disturbance_suite.condition_names())),
    Suite(ablation_suite.SUITE,
          "ts with each TS+ option alone, all nine templates, on development seeds 100 + k (docs/ts_plus.md)",
          tuple(ablation_suite.templates()), lambda _: ablation_suite.METHODS, ablation_suite.suite_trials,
          report=markdown_report("ablation.md", ablation_suite.ablation_md, ablation_suite.ablation_chart),
          conditions=tuple(ablation_suite.condition_names())),
    Suite("gains", "a controller's feedback gain against ALE, with the wheel slip and without: po (or --methods) "
          f"on all nine templates at k = {', '.join(f'{k:g}' for k in sweeps.GAINS)} (docs/results.md)",
          tuple(SHORT + LONG), lambda _: ("po",), sweeps.gain_trials,
          report=markdown_report("gains.md", sweeps.gains_md, sweeps.gains_chart),
          conditions=sweeps.gain_conditions()),
    Suite(gain_choice.SUITE, "each controller's gain by docs/analysis_plan.md's rule: po, slam (k = "
          f"{', '.join(f'{k:g}' for k in gain_choice.GRIDS['pose'])}), ts, ts_po (lambda = "
          f"{', '.join(f'{k:g}' for k in gain_choice.GRIDS['servo'])}) on all nine templates; run it on "
          "development seeds (--first-trial 100 --trials 103)", tuple(SHORT + LONG), lambda _: gain_choice.METHODS,
          gain_choice.suite_trials, report=markdown_report("gain_choice.md", gain_choice.gain_choice_md),
          conditions=gain_choice.condition_names()),
    Suite("replenishment", f"the replenishment threshold tau ({', '.join(map(str, sweeps.TAUS))}), with a 2 s horizon "
          "and without: ts on the long templates", tuple(LONG), lambda _: ("ts",), sweeps.replenishment_trials,
          report=markdown_report("replenishment.md", sweeps.replenishment_md),
          conditions=sweeps.replenishment_conditions()),
    Suite("slam", "the SLAM in closed loop on the long templates: drift, ATE, jumps, lifetime, per-frame ms",
          tuple(LONG), lambda _: ("slam",), sweeps.slam_trials, report=_slam_report),
)}


def suite_of_folder(store, rows):
    """The Suite whose results a folder holds: the one its bench.json names. A folder made before bench.json
    named its suite is recognised by its conditions, as the bench then did ("frame_drops" is both a disturbance
    and an ablation variant, so an ablation-only variant decides)."""
    name = store.suite()
    if name is not None:
        return SUITES[name]
    ablation_only = set(SUITES["ablation"].conditions) - set(SUITES["disturbances"].conditions)
    if any(r.get("condition") in ablation_only for r in rows):
        return SUITES["ablation"]
    return SUITES["disturbances"] if any(r.get("condition") for r in rows) else SUITES["all"]


def write_report(store, command_line, header=None):
    """Writes the report of the folder's suite from DIR/results.csv; returns the files written. `header`: the
    files' provenance lines (default: this command's)."""
    from ts_drake.bench.provenance import provenance
    from ts_drake.bench.store import read_csv

    rows = read_csv(store.dir / "results.csv")
    return suite_of_folder(store, rows).report(store, rows, header or provenance(command_line))
