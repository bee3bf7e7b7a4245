"""The claims table of docs/analysis_plan.md, from a protocol's rows: each claim's paired ALE difference by
(template, seed) with its 95 % interval, the paired t-test (primary) and the Wilcoxon signed-rank test
(failures as the worst outcome), Holm's correction within the family, and the verdict against the paper.
Also V1: VS+'s failures and the distance it servoed. `claims.md` of a protocol folder."""

from dataclasses import dataclass

import numpy as np
from scipy import stats

from ts_drake.bench.protocol import templates_of
from ts_drake.bench.rows import select
from ts_drake.bench.stats import paired_t

FAMILY_LEVEL = 0.05  # Holm's family-wise level


@dataclass(frozen=True)
class Claim:
    name: str
    suite: str  # "short" or "long"
    first: str  # the difference is first - second
    second: str
    paper: float | None  # the paper's difference of its table averages [cm]; None where it did not run both
    direction: int  # the paper's sign of the difference (-1: the first lower), 0 where it gives none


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


@dataclass
class Result:
    claim: Claim
    pairs: int  # both completed
    dropped: int  # pairs with a failure (or a trial missing)
    failures: tuple[int, int]  # failed trials of the first and the second method, over the pairs run
    mean: float = float("nan")
    low: float = float("nan")
    high: float = float("nan")
    p: float = float("nan")  # paired t-test
    wilcoxon_p: float = float("nan")  # failures as the worst outcome of their pair
    holm_p: float = float("nan")
    verdict: str = "not tested"


def _trials(rows, method, templates):
    """{(template, seed): row} of a method's finished trials (failed ones included)."""
    return {(r["trajectory"], int(r["seed"])): r for r in select(rows, method, templates)
            if r["status"] == "done" and not r.get("condition")}


def evaluate_claim(claim, rows):
    """The claim's figures before the correction."""
    first, second = (_trials(rows, m, templates_of(claim.suite)) for m in (claim.first, claim.second))
    keys = sorted(set(first) & set(second))
    failed = {k: (bool(first[k]["failed"]), bool(second[k]["failed"])) for k in keys}
    done = [k for k in keys if not any(failed[k])]
    result = Result(claim, len(done), len(set(first) | set(second)) - len(done),
                    (sum(a for a, _ in failed.values()), sum(b for _, b in failed.values())))
    if len(done) < 2:
        return result
    a, b = ([trials[k]["ale_cm"] for k in done] for trials in (first, second))
    d = np.subtract(a, b)
    result.mean, result.low, result.high, _, p = paired_t(a, b)
    result.p = 1.0 if not np.any(d) else p  # no difference at all: nothing to find
    # The Wilcoxon test: a pair where one failed ranks as the largest difference against the one that failed.
    worst = float(np.max(np.abs(d))) + 1.0
    ranked = [*d, *(worst if failed[k][0] else -worst for k in keys if failed[k][0] != failed[k][1])]
    result.wilcoxon_p = float(stats.wilcoxon(ranked).pvalue) if np.any(ranked) else 1.0
    return result


def holm(p_values):
    """Holm's step-down adjusted p-values (NaN stays NaN, and does not count in the family)."""
    p = np.asarray(p_values, float)
    tested = np.flatnonzero(~np.isnan(p))
    adjusted = np.full(len(p), np.nan)
    order = tested[np.argsort(p[tested], kind="stable")]
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(order) - rank) * p[i]))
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
        return "higher" if sign > 0 else "lower"
    return "as in the paper" if sign == result.claim.direction else "unlike the paper"


def evaluate_family(rows):
    """Every claim's Result, corrected within the family."""
    results = [evaluate_claim(c, rows) for c in CLAIMS]
    for result, adjusted in zip(results, holm([r.p for r in results])):
        result.holm_p = float(adjusted)
        result.verdict = verdict(result)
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


def claims_md(rows, header):
    lines = [*(f"<!-- {h} -->" for h in header), "# The claims", "",
             "As docs/analysis_plan.md fixes them: ALE (cm), first minus second, paired by (template, seed) over the "
             "pairs both completed; the paired t-test decides, Holm-corrected within the family of ten at "
             f"{FAMILY_LEVEL:g}; the Wilcoxon test counts a failure as its pair's worst outcome.", "",
             "| claim | suite | difference | the paper's | ours [95 % CI] | pairs (dropped) | failures | Wilcoxon p | "
             "p | Holm p | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in evaluate_family(rows):
        c = r.claim
        ours = "—" if np.isnan(r.mean) else f"{r.mean:+.2f} [{r.low:+.2f}, {r.high:+.2f}]"
        lines.append(f"| {c.name} | {c.suite} | {c.first} - {c.second} | "
                     f"{'not run' if c.paper is None else f'{c.paper:+.2f}'} | {ours} | {r.pairs} ({r.dropped}) | "
                     f"{r.failures[0]}, {r.failures[1]} | {_number(r.wilcoxon_p, '.2g')} | {_number(r.p, '.2g')} | "
                     f"{_number(r.holm_p, '.2g')} | {r.verdict} |")
    v1 = vs_plus_line(rows)
    return "\n".join(lines + ([""] if v1 is None else ["", v1, ""]))
