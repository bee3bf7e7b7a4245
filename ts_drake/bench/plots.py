"""The bench's pictures: confidence-interval charts like the paper's Figs. 6 and 10, the paths, and the
heat maps of ratios (the disturbance suite's and the ablation's)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ts_drake.bench.rows import METRICS, completed, methods_of, select, suites_of, values  # noqa: E402
from ts_drake.bench.stats import mean_ci  # noqa: E402


def save_figure(fig, path, dpi=110):
    """Saves and closes a figure; the PNG is written whole (store.write_atomic) or not at all."""
    import io

    from ts_drake.bench.store import write_atomic

    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=dpi)
    finally:
        plt.close(fig)
    write_atomic(path, buffer.getvalue())


def footer(fig, header):
    """The command, commit and machine, in small print at the foot of a figure."""
    fig.text(0.01, 0.005, " | ".join(h.replace("`", "") for h in header), fontsize=6, color="0.4", va="bottom")


def ratio_heat_map(values, texts, rows, columns, title, path, header, vmax, cell_width=1.4, dpi=110,
                   label="ALE ratio"):
    """A heat map of ratios (rows x columns, nan where there is none) on a log colour scale from 1/vmax..vmax
    around 1 (red: worse), each cell with its text, saved to `path`; returns [path]."""
    from matplotlib.colors import LogNorm

    fig, ax = plt.subplots(figsize=(max(cell_width * len(columns) + 3, 7.0), 0.45 * len(rows) + 1.8))
    image = ax.imshow(values, cmap="RdYlGn_r", norm=LogNorm(vmin=min(0.5, 1 / vmax), vmax=vmax), aspect="auto")
    for i in range(len(rows)):
        for j in range(len(columns)):
            ax.text(j, i, texts[i][j], ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(columns)), columns, fontsize=8)
    ax.set_yticks(range(len(rows)), rows, fontsize=8)
    ax.set_title(title)
    fig.colorbar(image, ax=ax, label=label)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    footer(fig, header)
    save_figure(fig, path, dpi)
    return [path]


def _colours(methods):
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {m: cycle[i % len(cycle)] for i, m in enumerate(methods)}


def ci_charts(rows, out_dir: Path, header):
    """ci_<suite>.png: per template and pooled, each method's mean ALE and TE with its 95 % CI."""
    files = []
    for suite, templates in suites_of(rows).items():
        done = completed(select(rows, templates=templates))
        methods = methods_of(done)
        if not methods:
            continue
        colours = _colours(methods)
        fig, axes = plt.subplots(1, len(METRICS), figsize=(5.5 * len(METRICS), 4.2))
        groups = [*templates, "all"]
        width = 0.8 / len(methods)
        for ax, (key, label) in zip(axes, METRICS):
            for j, m in enumerate(methods):
                stats = [mean_ci(values(select(done, m, None if g == "all" else [g]), key)) for g in groups]
                mean = np.array([s[0] for s in stats])
                err = np.array([[s[0] - s[1], s[2] - s[0]] for s in stats]).T
                x = np.arange(len(groups)) + (j - (len(methods) - 1) / 2) * width
                ax.bar(x, mean, width, color=colours[m], label=m, alpha=0.85)
                ok = np.isfinite(err).all(axis=0)  # no bar where there is no interval (under 2 trials)
                ax.errorbar(x[ok], mean[ok], yerr=err[:, ok], fmt="none", ecolor="k", capsize=3, lw=1)
            ax.set_xticks(np.arange(len(groups)), groups)
            ax.set_ylabel(label)
            ax.set_title(f"{suite} templates: {label.split()[0]} with 95 % CI")
            ax.grid(axis="y", alpha=0.3)
        axes[0].legend()
        fig.tight_layout(rect=(0, 0.03, 1, 1))
        footer(fig, header)
        path = out_dir / f"ci_{suite}.png"
        save_figure(fig, path)
        files.append(path)
    return files


def path_overlays(rows, store, header):
    """paths_<template>.png: the desired path and every trial's driven path per method, and the position error."""
    files = []
    for templates in suites_of(rows).values():
        for name in templates:
            mine = [r for r in select(rows, templates=[name]) if r["status"] == "done"]
            methods = methods_of(mine)
            colours = _colours(methods)
            fig, (ax_xy, ax_e) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1, 1.3]})
            desired_drawn = False
            for r in mine:
                path = store.path(f"{name}-{r['method']}-{int(r['trial'])}")
                if path is None:
                    continue
                if not desired_drawn:
                    ax_xy.plot(path["desired"][:, 0], path["desired"][:, 1], "k--", lw=1.2, label="desired")
                    desired_drawn = True
                first = r["trial"] == min(x["trial"] for x in select(mine, r["method"]))
                c = colours[r["method"]]
                ax_xy.plot(path["actual"][:, 0], path["actual"][:, 1], color=c, lw=0.8, alpha=0.7,
                           label=r["method"] if first else None)
                error = 100 * np.linalg.norm(path["actual"][:, :2] - path["desired"][:, :2], axis=1)
                ax_e.plot(path["t"], error, color=c, lw=0.7, alpha=0.7, label=r["method"] if first else None)
            ax_xy.set_aspect("equal")
            ax_xy.set_xlabel("x [m]")
            ax_xy.set_ylabel("y [m]")
            ax_xy.set_title(f"{name}: desired and driven paths (every trial)")
            ax_xy.legend(fontsize=8)
            ax_e.set_xlabel("t [s]")
            ax_e.set_ylabel("position error |p - p*| [cm]")
            ax_e.set_title("position error per trial")
            ax_e.grid(alpha=0.3)
            ax_e.legend(fontsize=8)
            fig.tight_layout(rect=(0, 0.03, 1, 1))
            footer(fig, header)
            out = store.dir / f"paths_{name}.png"
            save_figure(fig, out)
            files.append(out)
    return files


def paired_scatter(rows, out_dir: Path, header, reference="ts", method="ts_plus", bounds=None):
    """<method>_vs_<reference>.png: each (template, seed) both completed as one point, the reference's metric
    against the method's, per metric (columns) and suite (marker), with y = x and the targets' bounds
    (`bounds`: {metric key: (ratio, the suites it applies to)}) as lines; [] when no run pairs up."""
    pairs = {}
    for suite, templates in suites_of(rows).items():
        done = completed(select(rows, templates=templates))
        theirs = {(r["trajectory"], r["seed"]): r for r in select(done, reference)}
        mine = {(r["trajectory"], r["seed"]): r for r in select(done, method)}
        both = sorted(set(theirs) & set(mine))
        if both:
            pairs[suite] = [(theirs[k], mine[k]) for k in both]
    if not pairs:
        return []
    fig, axes = plt.subplots(1, len(METRICS), figsize=(5.2 * len(METRICS), 4.8))
    for ax, (key, label) in zip(axes, METRICS):
        top = 0.0
        for (suite, runs), marker in zip(pairs.items(), ("o", "s")):
            x = np.array([a.get(key, np.nan) for a, _ in runs], float)
            y = np.array([b.get(key, np.nan) for _, b in runs], float)
            ax.scatter(x, y, marker=marker, s=22, alpha=0.8, label=f"{suite} ({len(runs)} runs)")
            top = max(top, np.nanmax(x), np.nanmax(y))
        line = np.array([0.0, 1.05 * top])
        ax.plot(line, line, "k-", lw=0.8, label="equal")
        if bounds and key in bounds:
            bound, suites = bounds[key]
            only = "" if set(pairs) <= set(suites) else f" ({', '.join(suites)})"
            ax.plot(line, bound * line, "k--", lw=0.8, label=f"target {bound:g}x{only}")
        ax.set_xlim(0, line[1])
        ax.set_ylim(0, line[1])
        ax.set_aspect("equal")
        ax.set_xlabel(f"{reference} {label}")
        ax.set_ylabel(f"{method} {label}")
        ax.set_title(f"{label.split()[0]}: {method} against {reference}, same seed")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    footer(fig, header)
    path = out_dir / f"{method}_vs_{reference}.png"
    save_figure(fig, path)
    return [path]
