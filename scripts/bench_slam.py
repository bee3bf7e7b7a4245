#!/usr/bin/env python3
"""SLAM benchmark: closed-loop `slam` runs on the long templates, with drift, ATE, lifetime and timing.

Usage: scripts/bench_slam.py [--templates LRU LLU LST LZZ] [--seeds 3] [--jobs 1]
                             [--scenario-text YAML] [--out out/bench_slam]
       scripts/bench_slam.py --from-csv out/bench/results.csv [--out DIR] [--against OTHER/results.csv]

Each (template, seed) is one closed-loop run of the paper's `slam` baseline at
the scenario's camera settings (default 640x480 stereo at 30 Hz) in its own
worker process. Prints per-run drift (final error / path length), ATE (RMS
position error, no alignment), mean feature lifetime, tracking losses and the
per-frame SLAM time (rendering excluded) as medians by stage: detection (ORB on
both images), stereo matching, tracking, back end (per keyframe). With
--jobs 2 the two runs share the two cores, which inflates the timings; use
--jobs 1 for timing figures. --from-csv tabulates the `slam` rows of a results.csv instead
(a `ts-drake bench` folder's, or this script's), without running anything.

--against pairs those rows with another results.csv's by template and seed (for example the same runs
with another render engine) and writes comparison.md: drift, ATE and feature lifetime of each pair, the
medians, the median paired difference with a Wilcoxon signed-rank test, and whether the first is no worse
on the three (drift and ATE medians no higher, lifetime median no shorter); comparison.png plots the pairs.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np  # noqa: E402

from ts_drake.bench.executors import run_trials  # noqa: E402
from ts_drake.bench.store import BenchError, read_csv  # noqa: E402
from ts_drake.bench.trials import Trial  # noqa: E402
from ts_drake.trajectory.templates import LONG  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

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


def slam_rows(path, templates):
    rows = [r for r in read_csv(path) if r["method"] == "slam" and r["trajectory"] in templates]
    for r in rows:
        r["seed"], r["tracking_lost"] = int(r["seed"]), int(r["tracking_lost"])
        r["relocalisations"], r["keyframes"] = int(r["relocalisations"]), int(r["keyframes"])
    return rows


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
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--templates", nargs="+", default=list(LONG))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--scenario-text", default="")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "bench_slam")
    parser.add_argument("--from-csv", type=Path, help="tabulate the slam rows of this results.csv; run nothing")
    parser.add_argument("--against", type=Path, help="with --from-csv: pair its rows with this results.csv's")
    args = parser.parse_args()
    if args.against and not args.from_csv:
        parser.error("--against needs --from-csv")
    args.out.mkdir(parents=True, exist_ok=True)
    if args.from_csv:
        rows = slam_rows(args.from_csv, args.templates)
    else:
        trials = [Trial("slam", name, seed, args.scenario_text) for name in args.templates
                  for seed in range(args.seeds)]
        rows = list(run_trials(trials, args.jobs))
        keys = sorted({k for r in rows for k in r})
        with open(args.out / "results.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, keys)
            writer.writeheader()
            writer.writerows(rows)
    lines = ["| " + " | ".join(c[1] for c in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        lines.append("| " + " | ".join(fmt.format(r.get(k, float("nan"))) for k, _, fmt in COLUMNS) + " |")
    med = {k: float(np.median([r[k] for r in rows])) for k, _, fmt in COLUMNS[2:-1]}
    lines.append("| median | | " + " | ".join(fmt.format(med[k]) for k, _, fmt in COLUMNS[2:-1]) + " | |")
    lines.append("")
    lines.append(f"max drift {max(r['slam_drift_pct'] for r in rows):.2f} % of path length; "
                 f"runs with a tracking loss: {sum(r['tracking_lost'] > 0 for r in rows)} of {len(rows)}; "
                 f"failed runs: {sum(r['failed'] for r in rows)}")
    table = "\n".join(lines) + "\n"
    (args.out / "table.md").write_text(table)
    print(table)
    if args.against:
        other_rows, names = slam_rows(args.against, args.templates), (args.from_csv.parent.name,
                                                                      args.against.parent.name)
        text = comparison(rows, other_rows, *names)
        (args.out / "comparison.md").write_text(text)
        comparison_plot(rows, other_rows, *names, args.out / "comparison.png")
        print(text)


if __name__ == "__main__":
    try:
        main()
    except BenchError as e:  # a crashed trial: one line, exit status 2
        sys.exit(f"{Path(__file__).name}: error: {e}")
