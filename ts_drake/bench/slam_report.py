"""The SLAM's figures per trial (slam.md of `--suite slam`), and two folders' SLAM runs paired by template and seed
(`scripts/bench_slam.py --against`: one render engine against another, say)."""

import numpy as np

from ts_drake.bench.store import BenchError, read_csv

# (results.csv column, heading, format) of slam.md's table.
COLUMNS = (("trajectory", "template", "{}"), ("seed", "seed", "{}"), ("slam_drift_pct", "drift %", "{:.2f}"),
           ("slam_ate_cm", "ATE cm", "{:.1f}"), ("slam_max_jump_cm", "max jump cm", "{:.1f}"),
           ("slam_max_jump_time_s", "at t s", "{:.2f}"), ("feature_lifetime_frames", "lifetime fr", "{:.1f}"),
           ("tracking_lost", "losses", "{}"), ("relocalisations", "relocalised", "{}"),
           ("slam_ms_median", "SLAM ms", "{:.1f}"),
           ("slam_detection_ms_median", "detect ms", "{:.1f}"), ("slam_stereo_ms_median", "stereo ms", "{:.1f}"),
           ("slam_tracking_ms_median", "track ms", "{:.1f}"),
           ("slam_backend_ms_per_keyframe", "BA ms/kf", "{:.0f}"), ("keyframes", "kfs", "{}"),
           ("ale_cm", "ALE cm", "{:.2f}"), ("te_cm", "TE cm", "{:.2f}"), ("failed", "failed", "{}"))

# The fidelity checks of a render engine (docs/performance.md): (column, name, True when lower is better).
FIDELITY = (("slam_drift_pct", "drift %", True), ("slam_ate_cm", "ATE cm", True),
            ("feature_lifetime_frames", "lifetime fr", False))


def slam_rows(rows, templates=None):
    """The completed-or-failed `slam` rows (crashed and interrupted trials have no SLAM figures)."""
    out = [dict(r) for r in rows if r["method"] == "slam" and r["status"] == "done"
           and (templates is None or r["trajectory"] in templates)]
    for r in out:
        for key in ("seed", "tracking_lost", "relocalisations", "keyframes"):
            r[key] = int(r[key])
    return out


def slam_table(rows):
    """Markdown: one row per `slam` trial (drift, ATE, the largest jump, lifetime, losses, per-frame ms by stage),
    the medians, and the counts."""
    lines = ["| " + " | ".join(c[1] for c in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    if not rows:
        return "No completed `slam` trial.\n"
    for r in rows:
        lines.append("| " + " | ".join(fmt.format(r.get(k, float("nan"))) for k, _, fmt in COLUMNS) + " |")
    med = {k: float(np.median([r[k] for r in rows])) for k, _, fmt in COLUMNS[2:-1]}
    lines.append("| median | | " + " | ".join(fmt.format(med[k]) for k, _, fmt in COLUMNS[2:-1]) + " | |")
    lines.append("")
    lines.append(f"max drift {max(r['slam_drift_pct'] for r in rows):.2f} % of path length; "
                 f"runs with a tracking loss: {sum(r['tracking_lost'] > 0 for r in rows)} of {len(rows)}; "
                 f"failed runs: {sum(r['failed'] for r in rows)}")
    return "\n".join(lines) + "\n"


def slam_report(store, rows, header):
    """--suite slam: the protocol's report and slam.md."""
    from ts_drake.bench.report import protocol_report
    from ts_drake.bench.store import write_atomic

    files = protocol_report(store, rows, header)
    path = store.dir / "slam.md"
    write_atomic(path, "\n".join([*(f"<!-- {h} -->" for h in header), "# The SLAM per trial", "",
                                  "Per-frame times are medians; with two trials at a time they share the cores.",
                                  "", slam_table(slam_rows(rows))]))
    return [path, *files]


def read_slam_rows(path, templates=None):
    return slam_rows(read_csv(path), templates)


def paired(rows, other_rows):
    """[(row, other row)] of the (template, seed)s both have, in `rows`' order."""
    other = {(r["trajectory"], r["seed"]): r for r in other_rows}
    pairs = [(r, other[(r["trajectory"], r["seed"])]) for r in rows if (r["trajectory"], r["seed"]) in other]
    if not pairs:
        raise BenchError("no (template, seed) in both results.csv files")
    return pairs


def comparison(rows, other_rows, name, other_name):
    """Markdown: `rows` against `other_rows`, paired by (template, seed)."""
    from scipy.stats import wilcoxon

    pairs = paired(rows, other_rows)
    head = ["template", "seed"] + [f"{label} {n}" for _, label, _ in FIDELITY for n in (name, other_name)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for a, b in pairs:
        cells = [a["trajectory"], str(a["seed"])] + [f"{r[k]:.2f}" for k, _, _ in FIDELITY for r in (a, b)]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"{len(pairs)} pairs. Failed runs: {sum(a['failed'] for a, _ in pairs)} ({name}), "
              f"{sum(b['failed'] for _, b in pairs)} ({other_name}).", "",
              f"| figure | median {name} | median {other_name} | median paired difference | Wilcoxon p | "
              f"{name} no worse |", "|---|---|---|---|---|---|"]
    for k, label, lower_is_better in FIDELITY:
        a, b = (np.array([p[i][k] for p in pairs]) for i in (0, 1))
        ma, mb = float(np.median(a)), float(np.median(b))
        p = wilcoxon(a, b).pvalue if np.any(a != b) else 1.0
        ok = ma <= mb if lower_is_better else ma >= mb
        shown = "< 0.001" if p < 0.001 else f"{p:.3f}"
        lines.append(f"| {label} | {ma:.2f} | {mb:.2f} | {float(np.median(a - b)):+.2f} | {shown} | "
                     f"{'yes' if ok else 'no'} |")
    return "\n".join(lines) + "\n"


def comparison_plot(rows, other_rows, name, other_name, path):
    """comparison.png: each fidelity figure of every pair, `other_name` across and `name` up, with the
    diagonal (below it, `name` has the lower value)."""
    from ts_drake.bench.plots import plt, save_figure

    pairs = paired(rows, other_rows)
    templates = sorted({a["trajectory"] for a, _ in pairs})
    fig, axes = plt.subplots(1, len(FIDELITY), figsize=(4 * len(FIDELITY), 4))
    for ax, (k, label, lower_is_better) in zip(axes, FIDELITY):
        for template in templates:
            chosen = [(b[k], a[k]) for a, b in pairs if a["trajectory"] == template]
            ax.plot(*zip(*chosen), "o", label=template)
        values = [v for a, b in pairs for v in (a[k], b[k])]
        lo, hi = min(values), max(values)
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8)
        ax.set_xlabel(f"{label}, {other_name}")
        ax.set_ylabel(f"{label}, {name}")
        ax.set_title(f"{label} ({'lower' if lower_is_better else 'higher'} is better)")
    axes[0].legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=90)
