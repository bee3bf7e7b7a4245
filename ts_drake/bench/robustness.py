"""The disturbance suite's report: the analysis plan's disturbance claims; ALE and TE as ratios to the same
method and seeds undisturbed, the failures, the time lost and the relocalisations (robustness.md), the
targets, and the heat map (robustness.png)."""

import numpy as np

from ts_drake.bench.claims import disturbance_claims_lines
from ts_drake.bench.disturbance_suite import COMBINED, HARD, MILD, ORDER, TEMPLATES, UNDISTURBED, suite_methods
from ts_drake.bench.rows import completed, failed_or_crashed, select
from ts_drake.bench.store import CRASHED, INTERRUPTED

# The targets (docs/disturbances.md): the worst ALE ratio over the mild disturbances and their combination, per
# method that has one (issue 16 for ts, issue 17 for ts_plus) ...
MILD_ALE_RATIO_TARGET = {"ts": 2.0, "ts_plus": 1.5}
# ... and, after a blackout or a textureless stretch, the SLAM tracks again within this long [s].
RECOVERY_S = 1.0
# metrics.json's figures of the SLAM's points on walkers (ts_drake.slam.system.walker_point_metrics)
WALKER_FIGURES = (("walker_points", "points made on walkers"),
                  ("walker_outliers_rejected", "their observations refused as outliers"),
                  ("walker_points_left", "left in the map at the end"),
                  ("walker_points_stale", "of those, on a walker that has moved since"))


def paired(rows, method, template, condition, key, reference=UNDISTURBED):
    """[(disturbed, undisturbed)] values of `key` over the (template, seed) pairs where both completed.
    `template`: one name or a list of them."""
    templates = [template] if isinstance(template, str) else list(template)

    def by_run(c):
        return {(r["trajectory"], r["seed"]): r[key] for r in completed(rows) if r["method"] == method
                and r["trajectory"] in templates and r.get("condition") == c and r.get(key) is not None}

    disturbed, base = by_run(condition), by_run(reference)
    return [(disturbed[k], base[k]) for k in sorted(set(disturbed) & set(base))]


def ratio(rows, method, template, condition, key, reference=UNDISTURBED):
    """mean(key, condition) / mean(key, reference) over the pairs of `paired`; nan without any."""
    pairs = paired(rows, method, template, condition, key, reference)
    base = np.mean([b for _, b in pairs]) if pairs else 0.0
    return float(np.mean([d for d, _ in pairs]) / base) if base > 0 else np.nan


def seed_ratios(rows, method, template, condition, key):
    """The lowest and the highest of the per-seed ratios, formatted ("—" without a pair); one seed: its ratio."""
    each = sorted(d / b for d, b in paired(rows, method, template, condition, key) if b > 0)
    if not each:
        return "—"
    return f"{each[0]:.2f}" if len(each) == 1 else f"{each[0]:.2f}-{each[-1]:.2f}"


def _cells(rows):
    """(condition order, [(method, template)] columns) present in the rows."""
    conditions_ = []
    for r in rows:
        if r.get("condition") and r["condition"] not in conditions_:
            conditions_.append(r["condition"])
    order = [UNDISTURBED, *ORDER, COMBINED]
    conditions_.sort(key=lambda c: order.index(c) if c in order else len(order))
    columns = [(m, t) for t in TEMPLATES for m in suite_methods()
               if any(r["method"] == m and r["trajectory"] == t for r in rows)]
    # Other methods (--methods) after the suite's, template by template as theirs.
    extra = sorted({(r["method"], r["trajectory"]) for r in rows} - set(columns),
                   key=lambda mt: (TEMPLATES.index(mt[1]) if mt[1] in TEMPLATES else len(TEMPLATES), mt[0]))
    return conditions_, columns + extra


def failure_reasons(rows):
    """Markdown lines naming each failed trial of a condition and its reason (none: no lines)."""
    reasons = [f"- {r['trajectory']} {r['method']} seed {r['seed']:g} `{r['condition']}`: {r['failure_reason']}"
               for r in rows if failed_or_crashed(r) and r.get("condition")]
    return ["## Why the failed trials failed", "", *reasons, ""] if reasons else []


def largest_loss_s(trials):
    """The most seconds a trial lost outside its blackouts; nan without any trial that reports it."""
    losses = [r["time_lost_s"] - (r.get("blackout_s") or 0.0) for r in trials if r.get("time_lost_s") is not None]
    return max(losses) if losses else np.nan


def largest_loss(trials):
    """largest_loss_s formatted; "—" without any trial that reports it."""
    loss = largest_loss_s(trials)
    return "—" if np.isnan(loss) else f"{loss:.2f}"


def robustness_md(rows, header):
    conditions_, columns = _cells(rows)
    head = ["disturbance", *[f"{m} {t}" for m, t in columns]]

    def table(title, cell):
        lines = [f"## {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for c in conditions_:
            lines.append("| " + " | ".join([c, *[cell(m, t, c) for m, t in columns]]) + " |")
        return lines + [""]

    def mine(m, t, c):
        return trials_of(rows, m, t, (c,))

    def fmt(x):
        return "—" if not np.isfinite(x) else f"{x:.2f}"

    def mean_of(m, t, c, key, trials=None):
        v = [r[key] for r in (mine(m, t, c) if trials is None else trials) if r.get(key) is not None]
        return fmt(float(np.mean(v))) if v else "—"

    def failures(m, t, c):  # failed or crashed, of the trials run (an interrupted one is still to run)
        trials = [r for r in mine(m, t, c) if r["status"] != INTERRUPTED]
        failed = [r for r in trials if failed_or_crashed(r)]
        return f"{len(failed)}/{len(trials)}" if trials else "—"

    out = [*(f"<!-- {h} -->" for h in header), "# Robustness to disturbances", "",
           "Ratios are the mean over the seeds where both runs completed, of the disturbed run, to the mean of "
           "the same method and seeds undisturbed (`none`). Mild disturbances: frame drops, latency spikes, "
           "pixel noise, exposure, motion blur, calibration, slippery floor; `mild_combined` has them all.", ""]
    out += disturbance_claims_lines(rows)
    out += table("ALE ratio", lambda m, t, c: fmt(ratio(rows, m, t, c, "ale_cm")))
    out += ["The closed loop is chaotic (a rounding difference can change a trial as much as another seed does), "
            "so the spread over the seeds matters: per seed, the lowest and the highest ALE ratio.", ""]
    out += table("ALE ratio per seed (lowest-highest)", lambda m, t, c: seed_ratios(rows, m, t, c, "ale_cm"))
    out += table("TE ratio", lambda m, t, c: fmt(ratio(rows, m, t, c, "te_cm")))
    out += table("ALE [cm] (completed trials)", lambda m, t, c: mean_of(m, t, c, "ale_cm", completed(mine(m, t, c))))
    out += table("Failed trials", failures)
    out += table("Time lost [s] (mean)", lambda m, t, c: mean_of(m, t, c, "time_lost_s"))
    out += ["Beyond the blackouts: the most time lost in one trial outside them (time lost minus blackout "
            "seconds). After a blackout this bounds how long the SLAM took to find itself once the light was back.",
            ""]
    out += table("Time lost beyond the blackouts [s] (largest)", lambda m, t, c: largest_loss(mine(m, t, c)))
    out += table("Relocalisations (mean)", lambda m, t, c: mean_of(m, t, c, "relocalisations"))
    out += table("SLAM ATE [cm] (mean)", lambda m, t, c: mean_of(m, t, c, "slam_ate_cm"))
    if any(r.get("off_ground_poses") is not None for r in rows):
        out += table("First poses off the ground (mean per trial)",
                     lambda m, t, c: mean_of(m, t, c, "off_ground_poses"))
    walker_rows = [r for r in rows if r.get("condition") == "walkers"]
    walkers = [(key, title) for key, title in WALKER_FIGURES if any(r.get(key) is not None for r in walker_rows)]
    if walkers:
        out += ["## The walkers' points in the SLAM's map (mean per trial)", "",
                "Map points made on a walker, judged against the scene (`walker_point_metrics`), the observations of "
                "them refused as outliers, those left in the map at the end, and of those the stale ones (their "
                "walker has moved on since they were made).", "",
                "| figure | " + " | ".join(f"{m} {t}" for m, t in columns) + " |", "|" + "---|" * (len(columns) + 1)]
        out += ["| " + " | ".join([title, *[mean_of(m, t, "walkers", key) for m, t in columns]]) + " |"
                for key, title in walkers] + [""]
    return "\n".join(out + failure_reasons(rows) + targets_md(rows))


def robustness_chart(rows, folder, header):
    """robustness.png: a heat map of the ALE ratios (log colour scale), failed trials marked."""
    from ts_drake.bench.plots import ratio_heat_map

    conditions_, columns = _cells(rows)
    values_ = np.array([[ratio(rows, m, t, c, "ale_cm") for m, t in columns] for c in conditions_])
    texts = []
    for i, c in enumerate(conditions_):
        texts.append([])
        for j, (m, t) in enumerate(columns):
            trials = [r for r in trials_of(rows, m, t, (c,)) if r["status"] != INTERRUPTED]  # those run
            failed = sum(failed_or_crashed(r) for r in trials)
            text = "—" if not np.isfinite(values_[i, j]) else f"{values_[i, j]:.2f}"
            texts[-1].append(text + (f"\n{failed}/{len(trials)} failed" if failed else ""))
    return ratio_heat_map(values_, texts, conditions_, [f"{m}\n{t}" for m, t in columns],
                          "ALE, disturbed / undisturbed (same method and seeds)", folder / "robustness.png", header,
                          vmax=8.0)


def trials_of(rows, method, template, conditions):
    """The rows of one method on one template under any of `conditions`."""
    return [r for r in select(rows, method, [template]) if r.get("condition") in conditions]


def _verdict(missed, pending, holds, final=True):
    """A target's verdict: "no" on a miss, "yes" when it holds with nothing left to run, else "so far".
    final=False: a miss that a trial still to run can undo (a mean ratio), so "no so far" while one is."""
    if missed:
        return "no so far" if pending and not final else "no"
    return "yes" if holds and not pending else "so far"


def targets_md(rows):
    """The targets' section: per method and template, the worst mild ALE ratio against its target, the hard
    disturbances' completion and recovery, and the crashed trials. A failed or crashed trial misses a target;
    an interrupted one is still to run (--resume), so it leaves the verdict open."""
    _, columns = _cells(rows)

    def misses(trials):
        return [r for r in trials if failed_or_crashed(r)]

    seeds = sorted({r["seed"] for r in rows})  # the folder's: a cell without one of them is still to run

    def pending(trials, conditions_=()):
        missing = [(c, s) for c in conditions_ for s in seeds
                   if not any(r.get("condition") == c and r["seed"] == s for r in trials)]
        return [r for r in trials if r["status"] == INTERRUPTED] + missing

    lines = ["## Targets", "", f"Over the seeds in this folder ({', '.join(f'{s:g}' for s in seeds)}); a target "
             "with a trial still to run on one of them holds only \"so far\".", "",
             f"The worst ALE ratio over the {len(MILD)} mild disturbances and `{COMBINED}`; the target holds when "
             "every one of them has a ratio, none is above the target, and no trial of them failed or crashed (a "
             "ratio above it with a trial still to run is \"no so far\": that trial can bring the mean back).", "",
             "| method | template | worst mild ALE ratio | under | conditions with a ratio | failed trials | target | "
             "met |", "|---|---|---|---|---|---|---|---|"]
    for m, t in columns:
        if m not in MILD_ALE_RATIO_TARGET:
            continue
        ratios = {c: ratio(rows, m, t, c, "ale_cm") for c in (*MILD, COMBINED)}
        ratios = {c: v for c, v in ratios.items() if np.isfinite(v)}
        trials = trials_of(rows, m, t, (UNDISTURBED, *MILD, COMBINED))
        failed, target = misses(trials), MILD_ALE_RATIO_TARGET[m]
        if not ratios and not failed:
            continue
        worst = max(ratios, key=ratios.get) if ratios else None
        value = ratios[worst] if ratios else np.nan
        met = ("no" if failed else
               _verdict(value > target, pending(trials, (UNDISTURBED, *MILD, COMBINED)), len(ratios) == len(MILD) + 1,
                        final=False))
        lines.append(f"| {m} | {t} | {'—' if worst is None else f'{value:.2f}'} | {worst or '—'} | "
                     f"{len(ratios)} of {len(MILD) + 1} | {len(failed)} | <= {target:g} | {met} |")
    lines += ["", f"After a blackout or on a textureless stretch, the method completes and the SLAM tracks again "
              f"within {RECOVERY_S:g} s. The time lost beyond the blackouts bounds that delay from above (on the "
              "textureless stretch it also counts the time without texture); a method without a SLAM reports none.",
              "", "| method | template | disturbance | completed | largest time lost beyond the blackouts [s] | met |",
              "|---|---|---|---|---|---|"]
    for m, t in columns:
        for c in HARD:
            trials = trials_of(rows, m, t, (c,))
            if not trials:
                continue
            loss = largest_loss_s(trials)
            met = "—" if np.isnan(loss) and not misses(trials) else _verdict(
                misses(trials) or loss > RECOVERY_S, pending(trials, (c,)), True)
            ran = sum(r["status"] != INTERRUPTED for r in trials)
            lines.append(f"| {m} | {t} | {c} | {len(completed(trials))} of {ran} | {largest_loss(trials)} | "
                         f"{met} |")
    crashed = [r for r in rows if r["status"] == CRASHED]
    lines += ["", f"Crashed trials: {len(crashed)} of {len(rows)}."
              + "".join(f" {r['trajectory']} {r['method']} seed {r['seed']:g} `{r.get('condition')}`: "
                        f"{r['failure_reason']}." for r in crashed)
              + f" Interrupted, to run again with --resume: {len(pending(rows))}.", ""]
    return lines
