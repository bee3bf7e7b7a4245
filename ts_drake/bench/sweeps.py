"""The sweeps as bench suites: a controller's gain against the wheel slip (`--suite gains`), the replenishment
threshold and horizon (`--suite replenishment`), and the SLAM on the long templates (`--suite slam`). Each
condition is a named scenario layer, so a sweep has the bench's records, `--resume`, lock and report.
"""


from ts_drake.bench.rows import mean_of, values
from ts_drake.trajectory.templates import LONG, SHORT

GAINS = (0.5, 1.0, 2.0, 4.0, 5.0, 7.0)  # k_y = k_theta of eq. (14), or lambda of eq. (13) [1/s] (5, 7: TS's)
NO_SLIP = "_no_slip"  # a gain's condition without the wheel slip
TAUS = (5, 10, 20)  # replenishment.threshold
HORIZONS = (None, 2.0)  # replenishment.horizon_s; None: a pool serves until it runs out (the default)


def gain_conditions():
    """The gain sweep's conditions, each gain with the slip and without."""
    return tuple(f"k{k:g}{slip}" for k in GAINS for slip in ("", NO_SLIP))


def gain_of(condition):
    """(gain, slip on) of a gain condition."""
    slip = not condition.endswith(NO_SLIP)
    return float(condition.removesuffix(NO_SLIP)[1:]), slip


def controller_of(method):
    """Which gain a method's controller takes: "pose" (eq. (14)'s k) or "servo" (eq. (13)'s lambda)."""
    from ts_drake.methods import METHODS

    return "pose" if METHODS[method].controller == "pose" else "servo"


def gain_fields(method, k):
    """The scenario fields (YAML flow text, without braces) of gain k for a method: eq. (14)'s k_y = k_theta for
    a pose-based method, eq. (13)'s lambda for a servo method."""
    return f"pose_controller: {{k_y: {k:g}, k_theta: {k:g}}}" if controller_of(method) == "pose" \
        else f"servo: {{gain: {k:g}}}"


def gain_in(method, pose_controller, servo, template):
    """The gain a method runs at under these configs on a template: k (= k_y) of a pose controller, or the
    servo's lambda (its default: the authors' per path length)."""
    from ts_drake.servo.controller import servo_gain

    return pose_controller.k_y if controller_of(method) == "pose" else servo_gain(servo, template, 0.0)


def gain_layer(method, condition):
    """The scenario text of a gain condition for a method (gain_fields); without the slip, the plant does
    exactly what is commanded."""
    k, slip = gain_of(condition)
    return f"{{{gain_fields(method, k)}{'' if slip else ', plant: {slip_std: 0.0}'}}}"


def replenishment_conditions():
    return tuple(f"tau{tau}" + ("" if h is None else f"_h{h:g}") for tau in TAUS for h in HORIZONS)


def replenishment_of(condition):
    """(tau, horizon s or None) of a replenishment condition."""
    tau, _, horizon = condition[3:].partition("_h")
    return int(tau), (float(horizon) if horizon else None)


def replenishment_layer(method, condition):
    tau, horizon = replenishment_of(condition)
    return f"{{replenishment: {{threshold: {tau}, horizon_s: {'null' if horizon is None else f'{horizon:g}'}}}}}"


def condition_trials(config, templates, methods, conditions, layer, runs=lambda method, condition: True):
    """Every (trial index, template, condition, method) of a sweep for which runs(method, condition), trial index
    outermost; trial k runs seed k."""
    from ts_drake.bench.trials import Trial, layered

    out = []
    names = [n for n in templates if not config.templates or n in config.templates]
    chosen = [c for c in conditions if not config.conditions or c in config.conditions]
    for k in range(config.first_trial, config.trials):
        for name in names:
            for condition in chosen:
                for method in config.methods or methods:
                    if not runs(method, condition):
                        continue
                    out.append(Trial(method, name, k, layered(config.scenario_text, layer(method, condition)),
                                     condition))
    return out


def rows_of(rows, method, condition):
    """The finished trials of a method under a condition."""
    return [r for r in rows if r["method"] == method and r.get("condition") == condition and r["status"] == "done"]


def _header_lines(header, title, rows):
    from ts_drake.bench.rows import methods_of

    seeds = sorted({int(r["seed"]) for r in rows})
    templates = list(dict.fromkeys(r["trajectory"] for r in rows))
    return [*(f"<!-- {h} -->" for h in header), f"# {title}", "",
            f"{', '.join(methods_of(rows))} on {', '.join(templates)}, seeds {', '.join(map(str, seeds))}; means over "
            "the templates and seeds of the trials that ran (failed ones included, crashed ones not).", ""]


def gains_md(rows, header):
    from ts_drake.bench.rows import methods_of

    lines = _header_lines(header, "The feedback gain against the wheel slip", rows)
    for method in methods_of(rows):
        lines += [f"## {method}", "", "| gain | slip | ALE cm | TE cm | ACS | failed |", "|---|---|---|---|---|---|"]
        for condition in gain_conditions():
            mine = rows_of(rows, method, condition)
            if mine:
                k, slip = gain_of(condition)
                lines.append(f"| {k:g} | {'on' if slip else 'off'} | {mean_of(mine, 'ale_cm'):.3f} | "
                             f"{mean_of(mine, 'te_cm'):.2f} | {mean_of(mine, 'acs'):.3f} | "
                             f"{sum(bool(r['failed']) for r in mine)} of {len(mine)} |")
        lines.append("")
    return "\n".join(lines)


def gains_chart(rows, folder, header):
    from ts_drake.bench.plots import footer, plt, save_figure
    from ts_drake.bench.rows import methods_of

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for method in methods_of(rows):
        for slip, style in ((True, "o-"), (False, "s--")):
            points = [(gain_of(c)[0], mean_of(rows_of(rows, method, c), "ale_cm")) for c in gain_conditions()
                      if gain_of(c)[1] == slip and rows_of(rows, method, c)]
            if points:
                ax.plot(*zip(*points), style, label=f"{method}, slip {'on' if slip else 'off'}")
    ax.set_xscale("log")
    ax.set_xlabel("gain (pose-based: k_y = k_theta; servo: lambda) [1/s]")
    ax.set_ylabel("ALE [cm], mean")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    footer(fig, header)
    fig.tight_layout()
    path = folder / "ale_vs_gain.png"
    save_figure(fig, path, dpi=100)
    return [path]


def replenishment_md(rows, header):
    from ts_drake.bench.rows import methods_of

    lines = _header_lines(header, "The replenishment threshold and horizon", rows)
    for method in methods_of(rows):
        lines += [f"## {method}", "", "| tau | horizon s | ALE cm | TE cm | ACS | replenishments per m | nF min | "
                  "failed |", "|---|---|---|---|---|---|---|---|"]
        for condition in replenishment_conditions():
            mine = rows_of(rows, method, condition)
            if mine:
                tau, horizon = replenishment_of(condition)
                nf = values(mine, "nf_min")
                lines.append(f"| {tau} | {'whole' if horizon is None else f'{horizon:g}'} | "
                             f"{mean_of(mine, 'ale_cm'):.2f} | {mean_of(mine, 'te_cm'):.2f} | "
                             f"{mean_of(mine, 'acs'):.3f} | "
                             f"{mean_of(mine, 'replenishments_per_m'):.2f} | {f'{min(nf):.0f}' if nf else '—'} | "
                             f"{sum(bool(r['failed']) for r in mine)} of {len(mine)} |")
        lines.append("")
    return "\n".join(lines)


def gain_trials(c):
    return condition_trials(c, SHORT + LONG, ("po",), gain_conditions(), gain_layer)


def replenishment_trials(c):
    return condition_trials(c, LONG, ("ts",), replenishment_conditions(), replenishment_layer)


def slam_trials(c):
    from ts_drake.bench.protocol import protocol_trials

    return protocol_trials("long", c.methods or ("slam",), c.trials, c.first_trial, c.templates, c.scenario_text)
