"""The bench report, computed from results.csv alone: summary.md, stats.md and the plots.

Means, intervals and tests use the trials that completed (a failed trial's metrics
cover only its run up to the failure); failures are counted beside them, and the
servo distance, which says how far a method got, uses every trial.
"""

from collections import Counter

import numpy as np

from ts_drake.bench.plots import ci_charts, paired_scatter, path_overlays
from ts_drake.bench.protocol import PAPER, PAPER_ACS, PAPER_POSE_QUERIES_PER_M, PAPER_VS_PLUS_DISTANCE_M, templates_of
from ts_drake.bench.rows import METRICS, completed, failed_or_crashed, mean_of, methods_of, select, suites_of, values
from ts_drake.bench.stats import mean_ci, paired_t, spearman, welch, within_group_spearman
from ts_drake.bench.store import write_atomic

PAPER_LABEL = "paper"  # column prefix of the paper's own numbers (Feng et al. 2022, simulation, 5 trials)
# TS+'s targets on the protocol seeds (issue 17, docs/ts_plus.md): (figure, metric, reference method, the most
# ts_plus / reference may be, the suites it applies to), each a ratio of suite averages.
TS_PLUS = "ts_plus"
TS_PLUS_TARGETS = (("ALE", "ale_cm", "ts", 0.8, ("short", "long")),
                   ("TE", "te_cm", "ts", 0.6, ("long",)),
                   ("ACS", "acs", "po", 1.5, ("short", "long")))


def _fmt(x, digits=2):
    return "—" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def template_mean(rows, method, template, key):
    """Mean of `key` over the completed trials of (method, template), and 'k/n failed' or '' (failed or
    crashed, of the trials run: an interrupted one is still to run)."""
    mine = select(rows, method, [template])
    ran = [r for r in mine if r["status"] != "interrupted"]
    failed = sum(failed_or_crashed(r) for r in ran)
    return mean_of(completed(mine), key), (f" ({failed}/{len(ran)} failed)" if failed else "")


def suite_average(rows, method, templates, key):
    """Mean of the per-template means, only when every template has one (as the paper's 'avg' rows)."""
    means = [template_mean(rows, method, n, key)[0] for n in templates]
    return float(np.mean(means)) if means and all(np.isfinite(means)) else np.nan


def paper_average(method, templates, index):
    v = [PAPER[n][method][index] for n in templates if method in PAPER.get(n, {})]
    return float(np.mean(v)) if len(v) == len(templates) else np.nan


def _table(header, body):
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header), *("| " + " | ".join(r) + " |" for r in body)]


def tracking_table(rows, suite, templates):
    methods = methods_of(select(rows, templates=templates))
    paper = [m for m in methods if any(m in PAPER.get(n, {}) for n in templates)]
    header = ["template"]
    for label in ("ALE", "TE"):
        header += [f"{m.upper()} {label}" for m in methods] + [f"{PAPER_LABEL} {m.upper()} {label}" for m in paper]
    body = []
    for name in [*templates, "avg"]:
        cells = [name]
        for index, key in ((0, "ale_cm"), (1, "te_cm")):
            for m in methods:
                if name == "avg":
                    cells.append(_fmt(suite_average(rows, m, templates, key)))
                else:
                    mean, failed = template_mean(rows, m, name, key)
                    cells.append(_fmt(mean) + failed)
            for m in paper:
                value = (paper_average(m, templates, index) if name == "avg"
                         else PAPER[name].get(m, (np.nan, np.nan))[index])
                cells.append(_fmt(value))
        body.append(cells)
    return _table(header, body)


def methods_table(rows, suite, templates):
    mine = select(rows, templates=templates)
    header = ["method", "trials", "failed", "ACS", f"{PAPER_LABEL} ACS", "servo distance m (all trials)",
              "path m", "replenishments per m", "pose queries per m", f"{PAPER_LABEL} pose queries per m",
              "nF mean", "feature lifetime frames", "control ms (median)", "wall s per trial"]
    body = []
    for m in methods_of(mine):
        trials = select(mine, m)
        done = completed(trials)
        paper_queries = PAPER_POSE_QUERIES_PER_M.get(m, np.nan)
        body.append([m, str(len(trials)), str(sum(failed_or_crashed(r) for r in trials)), _fmt(mean_of(done, "acs"), 3),
                     _fmt(PAPER_ACS.get(suite, {}).get(m, np.nan), 3), _fmt(mean_of(trials, "servo_distance_m")),
                     _fmt(mean_of(trials, "length_m")), _fmt(mean_of(done, "replenishments_per_m")),
                     _fmt(mean_of(done, "pose_queries_per_m"), 1), _fmt(paper_queries, 1),
                     _fmt(mean_of(done, "nf_mean"), 1),
                     _fmt(mean_of(done, "feature_lifetime_frames"), 1), _fmt(mean_of(done, "control_ms_median"), 3),
                     _fmt(mean_of(trials, "wall_time_s"), 0)])
    return _table(header, body)


def ts_plus_targets(rows, suite, templates):
    """Markdown lines: TS+'s targets on this suite, each as ts_plus / reference of the suite averages over all
    of the suite's templates, not only those present (none without ts_plus rows). A target holds only when
    no ts_plus trial of the suite failed or crashed and ts_plus ran every seed the reference ran."""
    if not select(rows, TS_PLUS, templates):
        return []
    templates, body = templates_of(suite), []
    mine_rows = select(rows, TS_PLUS, templates)
    failed = sum(failed_or_crashed(r) for r in mine_rows)
    for figure, key, reference, bound, suites in TS_PLUS_TARGETS:
        if suite not in suites:
            continue
        mine, theirs = suite_average(rows, TS_PLUS, templates, key), suite_average(rows, reference, templates, key)
        ratio = mine / theirs if np.isfinite(mine) and np.isfinite(theirs) and theirs > 0 else np.nan
        runs = {(r["trajectory"], r["seed"]) for r in mine_rows if r["status"] != "interrupted"}
        missing = {(r["trajectory"], r["seed"]) for r in select(rows, reference, templates)} - runs
        if failed:
            met = "no"
        elif not np.isfinite(ratio):
            met = "—"
        elif missing:
            met = "so far" if ratio <= bound else "no so far"
        else:
            met = "yes" if ratio <= bound else "no"
        body.append([figure, _fmt(mine, 3), f"{reference} {_fmt(theirs, 3)}", _fmt(ratio), f"<= {bound:g}",
                     str(failed), met])
    return ["### TS+'s targets", "", "Suite averages (the mean of the template means, every template of the suite "
            f"needed). A target holds only when no {TS_PLUS} trial failed or crashed and {TS_PLUS} ran every "
            "(template, seed) its reference ran (else \"so far\").", "",
            *_table(["figure", TS_PLUS, "reference", "ratio", "target", f"{TS_PLUS} trials failed", "met"], body), ""]


def _headline_cell(rows, method, suite, templates, key, index):
    """One method's suite average as 'ours / the paper's' (the paper's where it ran the method), or how far
    a method got when every one of its trials failed."""
    trials = [r for r in select(rows, method, templates) if r["status"] != "interrupted"]
    if trials and all(failed_or_crashed(r) for r in trials):
        return f"failed {len(trials)} of {len(trials)}, after {_fmt(mean_of(trials, 'servo_distance_m'))} m"
    ours = suite_average(rows, method, templates, key)
    if index is None:
        paper = PAPER_ACS.get(suite, {}).get(method, np.nan)
        ours_text, paper_text = _fmt(ours, 3), _fmt(paper, 3)
    else:
        paper = paper_average(method, templates, index)
        ours_text, paper_text = _fmt(ours), _fmt(paper)
    return ours_text + (f" / {paper_text}" if np.isfinite(paper) else "")


def headline_table(rows):
    """Markdown lines: each suite's averages of ALE, TE and ACS per method (the README's headline table)."""
    suites = suites_of(rows)
    methods = methods_of(rows)
    body = []
    for suite, templates in suites.items():
        for label, key, index in (("ALE cm", "ale_cm", 0), ("TE cm", "te_cm", 1), ("ACS", "acs", None)):
            cells = [suite if label == "ALE cm" else "", label]
            for m in methods:
                cells.append(_headline_cell(rows, m, suite, templates, key, index) if select(rows, m, templates)
                             else "")
            body.append(cells)
    return ["## Headline", "", "Suite averages (the mean of the template means, given when every template of the "
            f"suite has one), each as ours / the {PAPER_LABEL}'s where the paper ran the method.", "",
            *_table(["suite", "metric", *[m.upper() for m in methods]], body), ""]


def processors_lines(rows):
    """Markdown lines naming the processors the trials ran on, when there are several: a trial that renders
    gives another run on another processor, so its row is reproduced on its own (docs/results.md,
    docs/results/protocol_host_check)."""
    counts = Counter(r["cpu"] for r in rows if r.get("cpu"))
    if len(counts) < 2:
        return []
    ran = ", ".join(f"{cpu} ({n} trial{'s' if n != 1 else ''})" for cpu, n in sorted(counts.items()))
    return [f"The trials ran on more than one processor: {ran} (results.csv's `cpu`). A trial that renders "
            "gives another run on another processor (for some methods as different as another seed's), so each "
            "row is reproduced on its own processor and commit.", ""]


def summary_md(rows, header):
    lines = ["# Bench summary", "", *[f"- {h}" for h in header], "", *processors_lines(rows),
             f"ALE and TE in cm, means over the completed trials; columns headed '{PAPER_LABEL}' are the paper's "
             "own results (Feng et al. 2022, Tables I-II, simulation, 5 trials), not ours. "
             "'avg' is the mean of the template means, given when every template has one.", ""]
    if rows:
        lines += headline_table(rows)
    for suite, templates in suites_of(rows).items():
        lines += [f"## {suite.capitalize()} templates (Table {'I' if suite == 'short' else 'II'})", "",
                  *tracking_table(rows, suite, templates), "", *methods_table(rows, suite, templates), "",
                  *ts_plus_targets(rows, suite, templates)]
        if any(r["method"] == "vs_plus" for r in select(rows, templates=templates)):
            lines += [f"The paper's VS+ failed on every short path after about {PAPER_VS_PLUS_DISTANCE_M} m.", ""]
    failed = [r for r in rows if failed_or_crashed(r)]
    if failed:
        lines += ["## Failed trials", "", *[f"- {r['trajectory']} {r['method']} trial {r['trial']:.0f} "
                                            f"({r['status']}): {r['failure_reason']}" for r in failed], ""]
    return "\n".join(lines)



def stats_md(rows, header):
    lines = ["# Bench statistics", "", *[f"- {h}" for h in header], "", *processors_lines(rows),
             "95 % confidence intervals of the mean (Student's t) and two-sided Welch t-test p-values "
             "(scipy.stats.ttest_ind, equal_var=False), over the completed trials of each suite's templates "
             "pooled, as the paper's Figs. 6 and 10; then, since trial k of every method runs seed k, the paired "
             "t-test (scipy.stats.ttest_rel) of each pair over the (template, seed) runs both completed; "
             "per-template intervals below.", ""]
    for suite, templates in suites_of(rows).items():
        done = completed(select(rows, templates=templates))
        methods = methods_of(done)
        lines += [f"## {suite.capitalize()} templates", ""]
        for key, label in METRICS:
            body = []
            for m in methods:
                v = values(select(done, m), key)
                mean, lo, hi = mean_ci(v)
                body.append([m, str(len(v)), _fmt(mean), f"[{_fmt(lo)}, {_fmt(hi)}]"])
            lines += [f"### {label}", "", *_table(["method", "n", "mean", "95 % CI"], body), ""]
            pairs = []
            for i, a in enumerate(methods):
                for b in methods[i + 1:]:
                    va, vb = values(select(done, a), key), values(select(done, b), key)
                    t, p = welch(va, vb)
                    pairs.append([f"{a} vs {b}", _fmt(np.mean(va) - np.mean(vb) if va and vb else np.nan),
                                  _fmt(t), "—" if not np.isfinite(p) else f"{p:.2g}"])
            if pairs:
                lines += [*_table(["pair", "mean difference", "Welch t", "p"], pairs), ""]
            same = []  # the same (template, seed): the same plant and sensor noise draws
            for i, a in enumerate(methods):
                for b in methods[i + 1:]:
                    runs_a, runs_b = ({(r["trajectory"], r["seed"]): r.get(key) for r in select(done, m)}
                                      for m in (a, b))
                    both = sorted(set(runs_a) & set(runs_b))
                    mean, lo, hi, t, p = paired_t([runs_a[k] for k in both], [runs_b[k] for k in both])
                    if np.isfinite(mean) and np.isfinite(lo):  # two pairs or more; no t when every difference
                        # is the same (no spread to test against)
                        same.append([f"{a} - {b}", str(len(both)), f"{_fmt(mean)} [{_fmt(lo)}, {_fmt(hi)}]", _fmt(t),
                                     "—" if not np.isfinite(p) else f"{p:.2g}"])
            if same:
                lines += ["Paired by (template, seed), both completed:", "",
                          *_table(["pair", "pairs", "mean difference [95 % CI]", "paired t", "p"], same), ""]
            body = []
            for name in templates:
                cells = [name]
                for m in methods:
                    mean, lo, hi = mean_ci(values(select(done, m, [name]), key))
                    cells.append(f"{_fmt(mean)} [{_fmt(lo)}, {_fmt(hi)}]")
                body.append(cells)
            lines += [*_table(["template", *methods], body), ""]
        lines += slam_error_correlation(done, methods)
    return "\n".join(lines)


PERMUTATIONS = 10_000  # draws of the within-template permutation test (docs/analysis_plan.md)


def slam_error_correlation(done, methods):
    """Markdown lines: per method that ran a SLAM, Spearman's rho of each tracking metric with the trial's SLAM
    ATE over the completed trials (a servo replenished from the SLAM pose inherits its error; one replenished
    from the exact pose should not, although its SLAM runs alongside)."""
    body, within = [], []
    for m in methods:
        mine = select(done, m)
        ate = [r.get("slam_ate_cm") for r in mine]
        with_ate = sum(a is not None for a in ate)
        if with_ate < 3:
            continue
        cells = [m, str(with_ate), _fmt(mean_of(mine, "slam_ate_cm"))]
        inside = [m, str(with_ate)]
        for key, _ in METRICS:
            rho, p = spearman([r.get(key) for r in mine], ate)
            cells += [_fmt(rho), "—" if not np.isfinite(p) else f"{p:.2g}"]
            rho, p, groups = within_group_spearman([r.get(key) for r in mine], ate, [r["trajectory"] for r in mine],
                                                   PERMUTATIONS)
            inside += [str(groups), _fmt(rho), "—" if not np.isfinite(p) else f"{p:.2g}"]
        body.append(cells)
        within.append(inside)
    if not body:
        return []
    header = ["method", "trials", "SLAM ATE cm (mean)"]
    header_within = ["method", "trials"]
    for _, label in METRICS:
        header += [f"{label.split()[0]} rho", "p"]
        header_within += ["templates", f"{label.split()[0]} rho within", "permutation p"]
    return ["### Against the SLAM's error", "", "Spearman's rank correlation (scipy.stats.spearmanr) of each "
            "trial's tracking metric with its SLAM ATE, over the completed trials of the suite's templates pooled.",
            "", *_table(header, body), "",
            "Pooled, a correlation can come from the templates alone (a harder path has both the larger SLAM error "
            "and the larger tracking error). Within templates: each template's trials ranked on their own, and "
            f"the permutation test that shuffles within templates ({PERMUTATIONS:,} draws, seeded): the evidence the "
            "analysis plan takes for a mechanism.", "", *_table(header_within, within), ""]


def protocol_report(store, rows, header):
    """The paper's protocol's report in the store's folder: summary.md, stats.md, claims.md (the analysis plan's
    claims table) and the plots."""
    from ts_drake.bench.claims import claims_md
    from ts_drake.bench.fair_suite import gains_line, gains_run

    files = [store.dir / "summary.md", store.dir / "stats.md", store.dir / "claims.md"]
    write_atomic(files[0], summary_md(rows, header))
    write_atomic(files[1], stats_md(rows, header))
    gains = gains_run(store)
    write_atomic(files[2], claims_md(rows, header, [gains_line(gains)] if gains else []))
    if rows:
        files += ci_charts(rows, store.dir, header)
        files += path_overlays(rows, store, header)
        bounds = {key: (bound, suites) for _, key, reference, bound, suites in TS_PLUS_TARGETS if reference == "ts"}
        files += paired_scatter(rows, store.dir, header, "ts", TS_PLUS, bounds)
    return files
