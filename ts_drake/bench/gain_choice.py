"""`--suite gain_choice`: each controller's gain, chosen by docs/analysis_plan.md's rule on development seeds.

The pose gain k = k_y = k_theta of eq. (14) for `po` and `slam`, the servo gain lambda of eq. (13) for `ts`
and `ts_po`, each over its grid, on all nine templates with the wheel slip. Run it on the development seeds:
`ts-drake bench --suite gain_choice --first-trial 100 --trials 103`. The rule, per method: among the gains
with no failed trial and a mean ACS at most ACS_LIMIT times the ACS at the paper's gain, the lowest mean ALE;
a tie (within TIE_CM) goes to the gain nearer the paper's; if none qualifies, the paper's gain.
"""

from ts_drake.bench.rows import mean_of
from ts_drake.bench.sweeps import condition_trials, controller_of, gain_layer, gain_of, rows_of
from ts_drake.trajectory.templates import LONG, SHORT

SUITE = "gain_choice"
GRIDS = {"pose": (0.5, 1.0, 2.0, 4.0, 7.0), "servo": (1.0, 2.0, 4.0, 7.0, 10.0)}  # [1/s]
PAPER_GAINS = {"pose": 1.0, "servo": 7.0}
METHODS = ("po", "slam", "ts", "ts_po")
SEEDS = (100, 101, 102)  # the plan's development seeds: --first-trial 100 --trials 103
ACS_LIMIT = 2.0  # a gain's mean ACS may be at most this many times the paper gain's
TIE_CM = 0.01  # mean ALEs closer than this are a tie


def condition_of(gain):
    return f"k{gain:g}"  # the gains sweep's name of a gain with the slip (sweeps.gain_of reads it)


def condition_names():
    """Every gain of either grid, as a condition (each method runs those of its own grid)."""
    return tuple(condition_of(k) for k in sorted(set(GRIDS["pose"]) | set(GRIDS["servo"])))


def _in_grid(method, condition):
    return gain_of(condition)[0] in GRIDS[controller_of(method)]


def suite_trials(c):
    """Trial index outermost, then template, gain and method; a method runs only its controller's grid."""
    return condition_trials(c, SHORT + LONG, METHODS, condition_names(), gain_layer, runs=_in_grid)


def gain_figures(rows, method):
    """{gain: (mean ALE cm, mean TE cm, mean ACS, failed, trials)} of a method's finished trials."""
    out = {}
    for gain in GRIDS[controller_of(method)]:
        mine = rows_of(rows, method, condition_of(gain))
        if mine:
            out[gain] = (mean_of(mine, "ale_cm"), mean_of(mine, "te_cm"), mean_of(mine, "acs"),
                         sum(bool(r["failed"]) for r in mine), len(mine))
    return out


def choose(figures, paper_gain):
    """(the chosen gain, why) by the plan's rule from gain_figures' {gain: (ALE, TE, ACS, failed, n)}."""
    if paper_gain not in figures:
        return paper_gain, "the paper's gain has no trials: kept"
    acs_limit = ACS_LIMIT * figures[paper_gain][2]
    allowed = {g: f for g, f in figures.items() if f[3] == 0 and f[2] <= acs_limit}
    if not allowed:
        return paper_gain, "no gain without failures and within the ACS limit: the paper's kept"
    best = min(f[0] for f in allowed.values())
    tied = [g for g, f in allowed.items() if f[0] <= best + TIE_CM]
    gain = min(tied, key=lambda g: (abs(g - paper_gain), g))
    return gain, (f"lowest mean ALE among {len(allowed)} of {len(figures)} gains with no failure and ACS <= "
                  f"{acs_limit:.3f}" + (f" ({len(tied)} tied within {TIE_CM} cm: the nearest the paper's)"
                                        if len(tied) > 1 else ""))


def chosen_gains(rows):
    """{method: chosen gain} of the methods in the rows."""
    methods = [m for m in METHODS if any(r["method"] == m for r in rows)]
    return {m: choose(gain_figures(rows, m), PAPER_GAINS[controller_of(m)])[0] for m in methods}


def provisional(rows, method):
    """What the method's choice still lacks ("" when every gain of its grid has every template on each of the
    plan's SEEDS), e.g. "14-27 of 27 trials a gain, not every gain run"; rows of other seeds are named."""
    other = sorted({int(r["seed"]) for r in rows} - set(SEEDS))
    if other:
        return f"seeds {', '.join(map(str, other))} are not the plan's {SEEDS[0]}-{SEEDS[-1]}"
    figures = gain_figures(rows, method)
    expected = len(SHORT + LONG) * len(SEEDS)  # every template on every seed
    counts = sorted({f[4] for f in figures.values()})
    every_gain = len(figures) == len(GRIDS[controller_of(method)])
    if counts == [expected] and every_gain:
        return ""
    run = f"{'-'.join(map(str, sorted({counts[0], counts[-1]})))} of {expected} trials a gain" if counts else \
        "no trials"
    return run + ("" if every_gain else ", not every gain run")


def gain_choice_md(rows, header):
    seeds = sorted({int(r["seed"]) for r in rows})
    lines = [*(f"<!-- {h} -->" for h in header), "# Each controller's gain, chosen by the analysis plan's rule", "",
             f"All nine templates, with the wheel slip, seeds {', '.join(map(str, seeds))}; means over the finished "
             f"trials. The rule (docs/analysis_plan.md): no failed trial, mean ACS at most {ACS_LIMIT:g} times the "
             f"paper gain's, then the lowest mean ALE (ties within {TIE_CM} cm: the gain nearer the paper's).", ""]
    for method in [m for m in METHODS if any(r["method"] == m for r in rows)]:
        figures = gain_figures(rows, method)
        paper = PAPER_GAINS[controller_of(method)]
        gain, why = choose(figures, paper)
        missing = provisional(rows, method)
        lines += [f"## {method}: {gain:g} (paper: {paper:g}){f', provisional: {missing}' if missing else ''}", "",
                  why, "",
                  "| gain | ALE cm | TE cm | ACS | failed |", "|---|---|---|---|---|"]
        for g, (ale, te, acs, failed, n) in figures.items():
            mark = " **chosen**" if g == gain else ""
            lines.append(f"| {g:g}{mark} | {ale:.3f} | {te:.2f} | {acs:.3f} | {failed} of {n} |")
        lines.append("")
    return "\n".join(lines)
