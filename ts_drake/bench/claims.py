"""The claims tables of docs/analysis_plan.md. The protocol's family (C1-C10): each claim's paired ALE
difference by (template, seed) with its 95 % interval, the paired t-test (primary) and the Wilcoxon
signed-rank test (failures as the worst outcome), Holm's correction within the family, and the verdict against
the paper; also V1, VS+'s failures and the distance it servoed (`claims.md` of a protocol folder). The
disturbance family (D1-D11): the same test of log(ALE disturbed / ALE undisturbed), ts against slam, one claim
a disturbance (a section of the disturbance suite's robustness.md). A pair counts only when its trials ran
on one processor class (results.csv's `cpu`); the others are counted apart, to be rerun on one."""

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from ts_drake.bench import disturbance_suite
from ts_drake.bench.protocol import templates_of
from ts_drake.bench.rows import select
from ts_drake.bench.stats import paired_t

FAMILY_LEVEL = 0.05  # Holm's family-wise level


@dataclass(frozen=True)
class Claim:
    name: str
    suite: str  # "short", "long" or "disturbances"
    first: str  # the difference is first - second
    second: str
    paper: float | None  # the paper's difference of its table averages [cm]; None where it did not run both
    direction: int  # the paper's sign of the difference (-1: the first lower), 0 where it gives none
    condition: str = ""  # a disturbance claim's disturbance (its difference is of log ALE ratios)
    words: tuple[str, str] = ("lower", "higher")  # the verdict without a paper's direction, by the sign


# The paper's averages (Tables I and II, ALE cm): short PO 0.71, SLAM 1.34, TS 0.96; long PO 0.90,
# SLAM 6.17, TS 4.52, TS+PO 2.54.
CLAIMS = (
    Claim("C1", "short", "ts", "slam", 0.96 - 1.34, -1),
    Claim("C2", "long", "ts", "slam", 4.52 - 6.17, -1),
    Claim("C3", "short", "ts_po", "ts", None, 0),
    Claim("C4", "long", "ts_po", "ts", 2.54 - 4.52, -1),
    Claim("C5", "short", "ts", "po", 0.96 - 0.71, +1),
    Claim("C6", "long", "ts", "po", 4.52 - 0.90, +1),
    Claim("C7", "short", "ts_po", "po", None, 0),
    Claim("C8", "long", "ts_po", "po", 2.54 - 0.90, +1),
    Claim("C9", "short", "ts_plus", "ts", None, 0),
    Claim("C10", "long", "ts_plus", "ts", None, 0),
)
# One a disturbance of the suite, in its report's order (the paper ran none).
DISTURBANCE_CLAIMS = tuple(
    Claim(f"D{i}", disturbance_suite.SUITE, "ts", "slam", None, 0, condition,
          ("ts degrades less", "ts degrades more"))
    for i, condition in enumerate((*disturbance_suite.ORDER, disturbance_suite.COMBINED), start=1))


@dataclass(frozen=True)
class Outcome:
    """What one method gave on one (template, seed): the value the claim compares, or a failure."""
    value: float  # NaN when failed or unusable
    failed: bool
    cpu: str | None  # the processor class its trials ran on; None: on two
    usable: bool = True  # False: nothing to compare and no failure of the claim's (a failed reference trial)


@dataclass
class Result:
    claim: Claim
    pairs: int  # both completed, on one processor class
    dropped: int  # pairs with a failure, a trial missing, or trials on two processor classes
    failures: tuple[int, int]  # failed trials of the first and the second method, over the pairs on one class
    mixed: int = 0  # of the dropped, pairs whose trials ran on two processor classes (to be rerun on one)
    processors: tuple[str, ...] = ()  # the classes of the pairs tested
    mean: float = float("nan")
    low: float = float("nan")
    high: float = float("nan")
    p: float = float("nan")  # paired t-test
    wilcoxon_p: float = float("nan")  # failures as the worst outcome of their pair
    holm_p: float = float("nan")
    wilcoxon_holm_p: float = float("nan")  # the Wilcoxon p, Holm-corrected alike
    verdict: str = "not tested"


def _trials(rows, method, templates, condition=""):
    """{(template, seed): row} of a method's finished trials (failed ones included) under one condition."""
    return {(r["trajectory"], int(r["seed"])): r for r in select(rows, method, templates)
            if r["status"] == "done" and (r.get("condition") or "") == condition}


def _cpu(row):
    """The row's processor class; "" where the record names none (before records named it)."""
    return row.get("cpu") or ""


def _ale(row):
    """The row's ALE [cm]; NaN where a completed trial's record has none (a hand-made or broken one)."""
    value = row.get("ale_cm")
    return np.nan if value is None else float(value)


def _outcomes(rows, claim, method):
    """{(template, seed): Outcome} of a method for a claim: its ALE [cm]; for a disturbance claim
    log(ALE disturbed / ALE undisturbed), failed when the disturbed trial failed, and unusable when the
    undisturbed one did (no ratio to take, and no failure of the disturbance's: its pair is dropped)."""
    if not claim.condition:
        return {k: Outcome(np.nan if r["failed"] else _ale(r), bool(r["failed"]), _cpu(r),
                           bool(r["failed"]) or np.isfinite(_ale(r)))
                for k, r in _trials(rows, method, templates_of(claim.suite)).items()}
    disturbed = _trials(rows, method, disturbance_suite.TEMPLATES, claim.condition)
    base = _trials(rows, method, disturbance_suite.TEMPLATES, disturbance_suite.UNDISTURBED)
    out = {}
    for k in sorted(set(disturbed) & set(base)):
        d, b = disturbed[k], base[k]
        cpu = _cpu(d) if _cpu(d) == _cpu(b) else None
        if b["failed"] or not _ale(b) > 0 or not (d["failed"] or _ale(d) > 0):
            out[k] = Outcome(np.nan, False, cpu, usable=False)
            continue
        value = np.nan if d["failed"] else math.log(_ale(d) / _ale(b))
        out[k] = Outcome(value, bool(d["failed"]), cpu)
    return out


def evaluate_claim(claim, rows):
    """The claim's figures before the correction."""
    first, second = (_outcomes(rows, claim, m) for m in (claim.first, claim.second))
    keys = sorted(set(first) & set(second))
    one_class = [k for k in keys if first[k].cpu is not None and first[k].cpu == second[k].cpu]
    mixed = len(keys) - len(one_class)
    one_class = [k for k in one_class if first[k].usable and second[k].usable]
    failed = {k: (first[k].failed, second[k].failed) for k in one_class}
    done = [k for k in one_class if not any(failed[k])]
    result = Result(claim, len(done), len(set(first) | set(second)) - len(done),
                    (sum(a for a, _ in failed.values()), sum(b for _, b in failed.values())),
                    mixed, tuple(sorted({first[k].cpu for k in done})))
    if len(done) < 2:
        return result
    a, b = ([outcomes[k].value for k in done] for outcomes in (first, second))
    d = np.subtract(a, b)
    result.mean, result.low, result.high, _, p = paired_t(a, b)
    result.p = 1.0 if not np.any(d) else p  # no difference at all: nothing to find
    # The Wilcoxon test: a pair where one failed ranks as the largest difference against the one that failed.
    worst = float(np.max(np.abs(d))) + 1.0
    ranked = [*d, *(worst if failed[k][0] else -worst for k in one_class if failed[k][0] != failed[k][1])]
    result.wilcoxon_p = float(stats.wilcoxon(ranked).pvalue) if np.any(ranked) else 1.0
    return result


def holm(p_values):
    """Holm's step-down adjusted p-values over the whole family: a claim left untested (NaN, which stays NaN)
    still counts in its size, as the plan fixes the family before the runs."""
    p = np.asarray(p_values, float)
    tested = np.flatnonzero(~np.isnan(p))
    adjusted = np.full(len(p), np.nan)
    order = tested[np.argsort(p[tested], kind="stable")]
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(p) - rank) * p[i]))
        adjusted[i] = running
    return adjusted


def verdict(result):
    if np.isnan(result.holm_p):
        return "not tested"
    # "A lower than B" is not claimed when A fails more often than B.
    lower_fails_more = result.failures[0] > result.failures[1] if result.mean < 0 else \
        result.failures[1] > result.failures[0]
    if result.holm_p >= FAMILY_LEVEL or lower_fails_more:
        return "not resolved"
    sign = 1 if result.mean > 0 else -1
    if result.claim.direction == 0:
        return result.claim.words[sign > 0]
    return "as in the paper" if sign == result.claim.direction else "unlike the paper"


def evaluate_family(rows, claims=CLAIMS):
    """Every claim's Result, corrected within the family."""
    results = [evaluate_claim(c, rows) for c in claims]
    for result, adjusted, wilcoxon in zip(results, holm([r.p for r in results]),
                                          holm([np.nan if np.isnan(r.p) else r.wilcoxon_p for r in results])):
        result.holm_p, result.wilcoxon_holm_p = float(adjusted), float(wilcoxon)
        result.verdict = verdict(result)
        if not np.isnan(adjusted) and (adjusted < FAMILY_LEVEL) != (wilcoxon < FAMILY_LEVEL):
            result.verdict += " (Wilcoxon disagrees)"  # the plan: the table says so, the primary decides
    return results


def vs_plus_line(rows):
    """V1: VS+'s failures and the distance it servoed on the short templates, or None without its rows."""
    trials = list(_trials(rows, "vs_plus", templates_of("short")).values())
    if not trials:
        return None
    distance = [r["servo_distance_m"] for r in trials if r.get("servo_distance_m") is not None]
    failed = sum(bool(r["failed"]) for r in trials)
    spread = f"median {np.median(distance):.2f} m (range {min(distance):.2f}-{max(distance):.2f})" if distance else \
        "no distance recorded"
    return (f"V1, VS+ on the short templates: failed {failed} of {len(trials)} trials; servoed {spread}. The paper: "
            "failed on every short path, 0.4 m servoed on average.")


def _number(value, fmt):
    return "—" if value is None or np.isnan(value) else format(value, fmt)


def _pairs_cell(r):
    """Pairs tested (dropped), with the processor classes they ran on and those on two."""
    on = ", ".join(p or "unnamed" for p in r.processors) or "—"
    return f"{r.pairs} ({r.dropped}) | {on}" + (f"; {r.mixed} on two, dropped" if r.mixed else "")


def _paper(claim):
    return "not run" if claim.paper is None else f"{claim.paper:+.2f}"


def _ours(result):
    """The mean difference with its 95 % interval."""
    r = result
    return "—" if np.isnan(r.mean) else f"{r.mean:+.2f} [{r.low:+.2f}, {r.high:+.2f}]"


def both_ways_lines(reproduction, fair):
    """The claims table answered both ways (markdown lines): from the rows of the reproduction (the paper's
    gains) and of the fair comparison (each method's chosen gain), side by side."""
    lines = ["| claim | suite | difference | the paper's | at the paper's gains [95 % CI] | Holm p | verdict | "
             "at the chosen gains [95 % CI] | Holm p | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    for a, b in zip(evaluate_family(reproduction), evaluate_family(fair)):
        c = a.claim
        lines.append(f"| {c.name} | {c.suite} | {c.first} - {c.second} | {_paper(c)} | {_ours(a)} | "
                     f"{_number(a.holm_p, '.2g')} | {a.verdict} | {_ours(b)} | {_number(b.holm_p, '.2g')} | "
                     f"{b.verdict} |")
    return lines


def claims_md(rows, header, notes=()):
    """claims.md: the family's table, after the plan's summary and `notes` (lines: the gains run, say)."""
    lines = [*(f"<!-- {h} -->" for h in header), "# The claims", "",
             "As docs/analysis_plan.md fixes them: ALE (cm), first minus second, paired by (template, seed) over the "
             "pairs both completed on one processor class; the paired t-test decides, Holm-corrected within the "
             f"family of ten at {FAMILY_LEVEL:g} (an untested claim still counts in the ten); the Wilcoxon test counts "
             "a failure as its pair's worst outcome, and where its p, corrected alike, falls on the other side of "
             "the level the verdict says so.", "",
             *(line for note in notes for line in (note, "")),
             "| claim | suite | difference | the paper's | ours [95 % CI] | pairs (dropped) | processor | failures | "
             "Wilcoxon p | p | Holm p | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in evaluate_family(rows):
        c = r.claim
        lines.append(f"| {c.name} | {c.suite} | {c.first} - {c.second} | {_paper(c)} | {_ours(r)} | {_pairs_cell(r)} | "
                     f"{r.failures[0]}, {r.failures[1]} | {_number(r.wilcoxon_p, '.2g')} | {_number(r.p, '.2g')} | "
                     f"{_number(r.holm_p, '.2g')} | {r.verdict} |")
    v1 = vs_plus_line(rows)
    return "\n".join(lines + ([""] if v1 is None else ["", v1, ""]))


def disturbance_claims_lines(rows):
    """The disturbance family's table (markdown lines): per disturbance, ts's ALE ratio over slam's as a ratio
    of the two (below 1: ts degrades less), its 95 % interval, the tests and the verdict."""
    lines = ["## Does TS degrade less than the SLAM-based controller?", "",
             "As docs/analysis_plan.md fixes them: per (template, seed), log(ALE disturbed / ALE undisturbed) of ts "
             "minus that of slam, over the pairs where all four trials completed on one processor class (an "
             "undisturbed trial that failed drops its pair; a disturbed one that failed is its method's failure, "
             "the worst outcome of its pair in the Wilcoxon test). Shown as the ratio of the two ALE ratios "
             "(exp of the mean difference); the paired t-test decides, Holm-corrected within the family of "
             f"{len(DISTURBANCE_CLAIMS)} at {FAMILY_LEVEL:g}. With six pairs the Wilcoxon p is at least 2/64, so it "
             "cannot pass that level: a claim the t-test resolves reads \"Wilcoxon disagrees\".", "",
             "| claim | disturbance | ts ratio / slam ratio [95 % CI] | pairs (dropped) | processor | failures | "
             "Wilcoxon p | p | Holm p | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in evaluate_family(rows, DISTURBANCE_CLAIMS):
        ours = "—" if np.isnan(r.mean) else \
            f"{np.exp(r.mean):.2f} [{_number(np.exp(r.low), '.2f')}, {_number(np.exp(r.high), '.2f')}]"
        lines.append(f"| {r.claim.name} | {r.claim.condition} | {ours} | {_pairs_cell(r)} | "
                     f"{r.failures[0]}, {r.failures[1]} | {_number(r.wilcoxon_p, '.2g')} | {_number(r.p, '.2g')} | "
                     f"{_number(r.holm_p, '.2g')} | {r.verdict} |")
    return lines + [""]
