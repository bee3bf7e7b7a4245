"""`ts-drake bench --suite ablation`: TS+'s options, each alone, against the paper's TS, on development seeds.

Every variant is `ts` with one option layered on (VARIANTS), on all nine templates. Trial k uses seed
DEV_SEED + k, so `--trials 5` runs seeds 100-104: the options and the combination of `ts_plus` are chosen on
these seeds, never on the protocol's 0-4. It writes ablation.md (ALE, TE and ACS as ratios to `ts` on the
same seeds, per template and per suite) and ablation.png (a heat map of the ALE ratios).
"""

import json

import numpy as np

from ts_drake.bench.robustness import failure_reasons, ratio
from ts_drake.bench.rows import completed, did_not_complete, failed_or_crashed

SUITE = "ablation"  # its name for --suite
DEV_SEED = 100  # trial k runs seed DEV_SEED + k
CHOICE_TRIALS = 5  # the rule chooses ts_plus on seeds DEV_SEED .. DEV_SEED + 4, once all their trials are done
REFERENCE = "ts"  # the paper's law: the reference of every ratio
METHODS = ("ts",)
# name: scenario overrides. The smoothing's time constant is the wheels' response time (0.1 s), set
# before any run.
VARIANTS = {
    REFERENCE: {},
    "linear_velocity": {"servo": {"linear_velocity": True}},
    "weighting_depth": {"servo": {"weighting": "depth"}},
    "weighting_huber": {"servo": {"weighting": "huber"}},
    "weighting_tukey": {"servo": {"weighting": "tukey"}},
    "smoothing_0.1": {"servo": {"smoothing_s": 0.1}},
    "latency_compensation": {"servo": {"latency_compensation": True}},
    "motion_prior_commanded": {"slam": {"motion_prior": "commanded"}},
    # The commanded prior's case: frames dropped (as the disturbance suite's 10 %), with either prior.
    "frame_drops": {"disturbances": {"frame_drop_prob": 0.1}},
    "frame_drops_commanded": {"disturbances": {"frame_drop_prob": 0.1}, "slam": {"motion_prior": "commanded"}},
}
# Each variant's ratios are to this one (the frame-drop pair compares the priors under drops).
REFERENCE_OF = {"frame_drops_commanded": "frame_drops"}
# The method the rule chose (docs/ts_plus.md): the suite also runs it, as the variant of `ts` that its scenario
# makes (item 6 of the rule).
COMBINATION = "ts_plus"
# Variants run on the disturbance suite's templates only (the rest run on all nine).
ONLY_ON = {"frame_drops": ("STT", "LRU"), "frame_drops_commanded": ("STT", "LRU")}


def templates():
    from ts_drake.bench.protocol import templates_of

    return list(templates_of("all"))


def variants():
    """{name: scenario overrides}: VARIANTS, then COMBINATION."""
    import yaml

    from ts_drake.methods import METHODS

    return {**VARIANTS, COMBINATION: yaml.safe_load(METHODS[COMBINATION].scenario) or {}}


def condition_names():
    """The suite's variants, in the report's order."""
    return list(variants())


def suite_trials(config):
    """The suite's trials (ts_drake.bench.trials.Trial) for a BenchConfig, trial index outermost."""
    from ts_drake.bench.trials import Trial, layered

    methods, scenario_text, only = config.methods, config.scenario_text, config.conditions
    out = []
    names = [n for n in templates() if not config.templates or n in config.templates]
    for k in range(config.first_trial, config.trials):
        for name in names:
            for variant, overrides in variants().items():
                if name not in ONLY_ON.get(variant, (name,)) or (only and variant not in only):
                    continue
                text = layered(scenario_text, json.dumps(overrides) if overrides else "")
                for method in methods or METHODS:
                    out.append(Trial(method, name, DEV_SEED + k, text, variant))
    return out


def trials_missing_for_the_choice(rows, method=REFERENCE):
    """The (template, seed, variant) runs of the rule's variants on its CHOICE_TRIALS seeds that the rows do not
    hold done (interrupted ones are still to run); the rule chooses only when there are none."""
    done = {(r["trajectory"], int(r["seed"]), r.get("condition")) for r in rows
            if r["method"] == method and r["status"] != "interrupted"}
    from ts_drake.bench.config import BenchConfig

    config = BenchConfig(methods=(method,), trials=CHOICE_TRIALS, conditions=tuple(VARIANTS))
    expected = {(t.trajectory, t.seed, t.condition) for t in suite_trials(config)}
    return sorted(expected - done)


# -- the rule that chooses ts_plus (docs/ts_plus.md, written before any ablation result was seen) ------------

WEIGHTINGS = ("weighting_depth", "weighting_huber", "weighting_tukey")
ALE_TOLERANCE = 1.05  # "raises ALE on neither suite by more than 5 %"


def choose_ts_plus(rows, method=REFERENCE):
    """(scenario overrides of the chosen combination, one line of reasons per option) by the rule, from the
    ablation's rows: each option's suite ratios (short, long) to `ts` on the same runs. Ratios skip the runs
    that failed, so an option that fails a run `ts` completes (nominal, or with frame drops) never enters."""
    suites = [t for _, t in _suites(templates())]

    def ratios(variant, key):
        return [ratio(rows, method, t, variant, key, REFERENCE) for t in suites]

    def fmt(values):
        return ", ".join("—" if not np.isfinite(v) else f"{v:.3f}" for v in values)

    def failures_caused(variant, reference=REFERENCE):
        """The (template, seed) runs that `reference` completed and `variant` did not (ratios skip them)."""
        def runs(condition):
            return {(r["trajectory"], r["seed"]): r for r in rows
                    if r["method"] == method and r.get("condition") == condition}

        ref, var = runs(reference), runs(variant)
        return [k for k in sorted(ref) if k in var and not did_not_complete(ref[k]) and failed_or_crashed(var[k])]

    def caused(*variants):
        n = sum(len(failures_caused(v, REFERENCE_OF.get(v, REFERENCE))) for v in variants)
        return f"; it failed {n} runs that {REFERENCE} completed: out" if n else ""

    servo, slam, reasons = {}, {}, []
    ale, te = ratios("linear_velocity", "ale_cm"), ratios("linear_velocity", "te_cm")
    chosen = all(v < 1 for v in te) and all(v <= ALE_TOLERANCE for v in ale) and not caused("linear_velocity")
    reasons.append(f"1. linear_velocity: TE ratios (short, long) {fmt(te)}, ALE {fmt(ale)}: "
                   f"{'in' if chosen else 'out'} (TE below 1 on both, ALE at most {ALE_TOLERANCE} on both)"
                   + caused("linear_velocity"))
    if chosen:
        servo["linear_velocity"] = True
    means = {w: float(np.mean(ratios(w, "ale_cm"))) for w in WEIGHTINGS}
    eligible = [w for w in WEIGHTINGS if not caused(w)]  # those that fail nothing ts completes
    best = min(eligible or WEIGHTINGS, key=lambda w: means[w] if np.isfinite(means[w]) else np.inf)
    chosen = bool(eligible) and means[best] < 1 and all(v <= ALE_TOLERANCE for v in ratios(best, "ale_cm"))
    reasons.append("2. weighting: mean ALE ratios " + ", ".join(f"{w[10:]} {means[w]:.3f}" for w in WEIGHTINGS)
                   + "".join(f" ({w[10:]}{caused(w)})" for w in WEIGHTINGS if caused(w))
                   + f"; the lowest, {best[10:]}, {fmt(ratios(best, 'ale_cm'))}: {'in' if chosen else 'none'} "
                   f"(its mean below 1 and neither ratio above {ALE_TOLERANCE})")
    if chosen:
        servo["weighting"] = best[len("weighting_"):]
    acs, ale = ratios("smoothing_0.1", "acs"), ratios("smoothing_0.1", "ale_cm")
    chosen = all(v < 1 for v in acs) and all(v <= ALE_TOLERANCE for v in ale) and not caused("smoothing_0.1")
    reasons.append(f"3. smoothing_0.1: ACS ratios {fmt(acs)}, ALE {fmt(ale)}: {'in' if chosen else 'out'} "
                   f"(ACS below 1 on both, ALE at most {ALE_TOLERANCE} on both)" + caused("smoothing_0.1"))
    if chosen:
        servo["smoothing_s"] = 0.1
    ale = ratios("latency_compensation", "ale_cm")
    chosen = float(np.mean(ale)) < 1 and not caused("latency_compensation")
    reasons.append(f"4. latency_compensation: ALE ratios {fmt(ale)}: {'in' if chosen else 'out'} (their mean below 1)"
                   + caused("latency_compensation"))
    if chosen:
        servo["latency_compensation"] = True
    nominal = ratio(rows, method, templates(), "motion_prior_commanded", "slam_prediction_cm_median", REFERENCE)
    dropped = ratio(rows, method, list(ONLY_ON["frame_drops_commanded"]), "frame_drops_commanded",
                    "slam_prediction_cm_median", "frame_drops")
    ale = ratios("motion_prior_commanded", "ale_cm")
    prior = caused("motion_prior_commanded", "frame_drops_commanded")
    chosen = nominal < 1 and dropped < 1 and all(v <= ALE_TOLERANCE for v in ale) and not prior
    reasons.append(f"5. motion_prior commanded: SLAM prediction ratios {fmt([nominal, dropped])} (nominal, with "
                   f"frame drops), ALE {fmt(ale)}: {'in' if chosen else 'out'} (prediction below 1 in both, ALE at "
                   f"most {ALE_TOLERANCE} on both suites)" + prior)
    if chosen:
        slam["motion_prior"] = "commanded"
    return {k: v for k, v in (("servo", servo), ("slam", slam)) if v}, reasons


# -- the report -------------------------------------------------------------------------------------------


def _present(rows):
    present = [v for v in variants() if any(r.get("condition") == v for r in rows)]
    present += sorted({r["condition"] for r in rows if r.get("condition")} - set(present))
    names = [n for n in templates() if any(r["trajectory"] == n for r in rows)]
    return present, names


def _suites(names):
    from ts_drake.bench.protocol import templates_of

    return [(suite, [n for n in templates_of(suite) if n in names]) for suite in ("short", "long")]


# The means table's columns beyond the tracking metrics: the weights' effect, and the SLAM's prediction, error,
# drift and time lost (the commanded motion prior's effect on tracking and drift), over the completed runs.
EXTRA_MEANS = (("features_downweighted", "features downweighted"), ("slam_prediction_cm_median", "SLAM prediction cm"),
               ("slam_ate_cm", "SLAM ATE cm"), ("slam_drift_pct", "SLAM drift %"), ("time_lost_s", "SLAM time lost s"))


def ablation_md(rows, header):
    variants, names = _present(rows)
    suites = [(s, t) for s, t in _suites(names) if t]
    methods = sorted({r["method"] for r in rows})

    def fmt(x):
        return "—" if not np.isfinite(x) else f"{x:.2f}"

    out = [*(f"<!-- {h} -->" for h in header), "# TS+ ablation on the development seeds", "",
           f"Each option alone, layered on `{REFERENCE}` (the paper's law). Ratios are the mean over the (template, "
           f"seed) runs where both completed, of the variant, to the mean of `{REFERENCE}` on the same runs "
           f"(`frame_drops_commanded` is compared with `frame_drops`). Seeds: {DEV_SEED} and up.", ""]
    for method in methods:
        for key, title in (("ale_cm", "ALE"), ("te_cm", "TE"), ("acs", "ACS"), ("slam_ate_cm", "SLAM ATE"),
                           ("slam_drift_pct", "SLAM drift")):
            head = ["variant", *[f"{s} suite" for s, _ in suites], *names]
            out += [f"## {title} ratio ({method})", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            for v in variants:
                ref = REFERENCE_OF.get(v, REFERENCE)
                cells = [fmt(ratio(rows, method, t, v, key, ref)) for _, t in suites]
                cells += [fmt(ratio(rows, method, n, v, key, ref)) for n in names]
                out.append("| " + " | ".join([v, *cells]) + " |")
            out.append("")
        out += [f"## Means of the completed runs ({method})", "",
                "Each variant's own runs: `frame_drops` and `frame_drops_commanded` ran on STT and LRU only. The "
                "columns after `failed` pool both suites.", "",
                "| variant | " + " | ".join(f"{s} ALE cm | {s} TE cm | {s} ACS" for s, _ in suites)
                + " | failed | " + " | ".join(label for _, label in EXTRA_MEANS) + " |",
                "|" + "---|" * (2 + 3 * len(suites) + len(EXTRA_MEANS))]
        for v in variants:
            mine = [r for r in rows if r["method"] == method and r.get("condition") == v]
            cells = []
            for _, t in suites:
                done = [r for r in completed(mine) if r["trajectory"] in t]
                for key in ("ale_cm", "te_cm", "acs"):
                    values = [r[key] for r in done if r.get(key) is not None]
                    cells.append(fmt(float(np.mean(values))) if values else "—")
            failed = sum(failed_or_crashed(r) for r in mine)
            ran = sum(r["status"] != "interrupted" for r in mine)
            extra = []
            for key, _ in EXTRA_MEANS:
                values = [r[key] for r in completed(mine) if r.get(key) is not None]
                extra.append(fmt(float(np.mean(values))) if values else "—")
            out.append("| " + " | ".join([v, *cells, f"{failed}/{ran}", *extra]) + " |")
        out.append("")
    missing = trials_missing_for_the_choice(rows)
    out += ["## The rule's choice of `ts_plus`", ""]
    if missing:
        out += [f"Not made yet: {len(missing)} of the ablation's trials on seeds {DEV_SEED}-"
                f"{DEV_SEED + CHOICE_TRIALS - 1} are still to run (the rule chooses on all of them, never on a "
                "part).", ""]
    else:
        overrides, reasons = choose_ts_plus(rows)
        out += ["The rule of docs/ts_plus.md, applied to the suite ratios above (`choose_ts_plus`):", "",
                *reasons, "", f"`ts_plus` = `ts` with `{json.dumps(overrides)}`", ""]
    return "\n".join(out + failure_reasons(rows))


def ablation_chart(rows, folder, header):
    """ablation.png: the ALE ratio of each variant to `ts` per template (log colour scale)."""
    from ts_drake.bench.plots import ratio_heat_map

    variants, names = _present(rows)
    method = METHODS[0] if any(r["method"] == METHODS[0] for r in rows) else rows[0]["method"]
    values = np.array([[ratio(rows, method, n, v, "ale_cm", REFERENCE_OF.get(v, REFERENCE)) for n in names]
                       for v in variants])
    texts = [["—" if not np.isfinite(x) else f"{x:.2f}" for x in row] for row in values]
    return ratio_heat_map(values, texts, variants, names,
                          f"ALE of each option / {REFERENCE} ({method}, development seeds)", folder / "ablation.png",
                          header, vmax=2.0, cell_width=1.0, dpi=120)
