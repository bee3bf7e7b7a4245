"""The paper's protocol: which methods run on which templates, and the paper's own results.

Trial k of every method on a template uses random seed k (a ts_drake.trials.Trial
with seed k), so methods are compared on the same plant noise and sensor noise draws.
"""

from ts_drake.bench.trials import Trial
from ts_drake.trajectory.templates import TEMPLATES

# The paper's methods per suite (Tables I and II; VS+ only on the short paths, TS+PO only on the long).
PAPER_METHODS = {"short": ("po", "slam", "ts", "vs_plus"), "long": ("po", "slam", "ts", "ts_po")}
# The project's protocol: the paper's, with TS+PO on the short paths too, and TS+ (beyond the paper) on both.
# VS+ stays on the short paths, where the paper ran it (it fails within half a metre).
SUITE_METHODS = {"short": ("po", "slam", "ts", "ts_po", "vs_plus", "ts_plus"),
                 "long": ("po", "slam", "ts", "ts_po", "ts_plus")}


def suite_methods(suite):
    """The methods the protocol runs on a suite's templates ('short' or 'long')."""
    return SUITE_METHODS[suite]


def template_methods(template):
    """The methods the protocol runs on a template."""
    return SUITE_METHODS[TEMPLATES[template].suite]

# The paper's Tables I and II (simulation, mean of 5 trials, cm): template -> {method: (ALE, TE)}.
PAPER = {
    "SS": {"po": (0.70, 1.06), "slam": (0.84, 1.53), "ts": (0.88, 2.05)},
    "SWT": {"po": (0.71, 1.24), "slam": (1.35, 2.23), "ts": (1.23, 2.87)},
    "SST": {"po": (0.55, 2.07), "slam": (1.64, 3.33), "ts": (0.82, 2.47)},
    "STS": {"po": (0.86, 1.97), "slam": (1.68, 4.14), "ts": (0.91, 2.18)},
    "STT": {"po": (0.75, 4.34), "slam": (1.21, 4.99), "ts": (0.96, 2.42)},
    "LRU": {"po": (0.53, 8.57), "slam": (3.88, 10.66), "ts": (4.00, 6.42), "ts_po": (1.47, 4.15)},
    "LLU": {"po": (0.86, 5.54), "slam": (8.21, 29.48), "ts": (5.18, 15.75), "ts_po": (1.61, 4.02)},
    "LST": {"po": (1.13, 6.01), "slam": (5.03, 7.60), "ts": (3.00, 1.76), "ts_po": (2.03, 6.61)},
    "LZZ": {"po": (1.06, 7.83), "slam": (7.54, 9.28), "ts": (5.90, 9.00), "ts_po": (5.04, 12.21)},
}
# The paper's mean ACS per suite, and its VS+ finding.
PAPER_ACS = {"short": {"po": 0.174, "slam": 0.174, "ts": 1.300},
             "long": {"po": 0.151, "slam": 0.148, "ts": 0.565, "ts_po": 0.518}}
PAPER_VS_PLUS_DISTANCE_M = 0.4  # VS+ failed on every short path after ~0.4 m
PAPER_POSE_QUERIES_PER_M = {"ts": 1.5}


def templates_of(suite, names=None):
    """Template names of a suite ('short', 'long' or 'all'), optionally only `names`."""
    return [n for n, t in TEMPLATES.items() if suite in ("all", t.suite) and (not names or n in names)]


def protocol_trials(suite, methods=None, trials=5, first_trial=0, templates=None, scenario_text=""):
    """The suite's trials, trial index outermost so that a cut-short run holds whole trials.

    `methods` None means each template's protocol methods (`suite_methods`); given methods run on every
    template of the suite.
    """
    out = []
    for k in range(first_trial, trials):
        for name in templates_of(suite, templates):
            for method in methods or suite_methods(TEMPLATES[name].suite):
                out.append(Trial(method, name, k, scenario_text))
    return out
