#!/usr/bin/env python3
"""The SLAM's ATE and largest jump per trial, of two bench results.csv files side by side.

Usage: analysis/compare_slam.py BEFORE_CSV AFTER_CSV [--method slam] [--labels before after]
                               [--out out/compare_slam]

Writes table.md (one row per template and seed: ATE, largest jump, the method's ALE, before -> after,
and the counts against the targets ATE <= 10 cm and jump <= 5 cm) and slam_before_after.png (both
figures per trial, the targets drawn). Trials are matched by template and seed; only those in both
files are compared.
"""

import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ATE_TARGET_CM, JUMP_TARGET_CM = 10.0, 5.0


def rows(path, method):
    """{(template, seed): row} of the done trials of `method` in a bench results.csv."""
    with open(path) as f:
        reader = csv.DictReader(line for line in f if not line.startswith("#"))
        return {(r["trajectory"], int(r["seed"])): r for r in reader
                if r["method"] == method and r["status"] == "done" and r.get("slam_ate_cm")}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--method", default="slam")
    parser.add_argument("--labels", nargs=2, default=["before", "after"])
    parser.add_argument("--out", default="out/compare_slam")
    args = parser.parse_args()
    for path in (args.before, args.after):
        if not Path(path).is_file():
            sys.exit(f"compare_slam: {path} is not a file")
    before, after = rows(args.before, args.method), rows(args.after, args.method)
    keys = sorted(set(before) & set(after))
    if not keys:
        sys.exit(f"compare_slam: no {args.method} trial is in both files")
    figures = {name: np.array([[float(before[k][column]), float(after[k][column])] for k in keys])
               for name, column in (("ate", "slam_ate_cm"), ("jump", "slam_max_jump_cm"), ("ale", "ale_cm"))}
    a, b = args.labels
    lines = [f"`{args.method}`: {a} = {args.before}, {b} = {args.after}", "",
             f"| template | seed | ATE cm, {a} -> {b} | largest jump cm, {a} -> {b} | ALE cm, {a} -> {b} |",
             "|---|---|---|---|---|"]
    for i, (template, seed) in enumerate(keys):
        cells = [f"{figures[n][i, 0]:.1f} -> {figures[n][i, 1]:.1f}" for n in ("ate", "jump")]
        lines.append(f"| {template} | {seed} | {cells[0]} | {cells[1]} | "
                     f"{figures['ale'][i, 0]:.2f} -> {figures['ale'][i, 1]:.2f} |")
    n = len(keys)
    for column, label in ((0, a), (1, b)):
        ate, jump = figures["ate"][:, column], figures["jump"][:, column]
        lines.append(f"\n- {label}: ATE <= {ATE_TARGET_CM:g} cm in {int(np.sum(ate <= ATE_TARGET_CM))}"
                     f" of {n} (largest {ate.max():.1f}); jump <= {JUMP_TARGET_CM:g} cm in "
                     f"{int(np.sum(jump <= JUMP_TARGET_CM))} of {n} (largest "
                     f"{jump.max():.1f}); mean ALE {figures['ale'][:, column].mean():.2f} cm")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table.md").write_text("\n".join(lines) + "\n")

    fig, axes = plt.subplots(2, 1, figsize=(12, 6.5), sharex=True)
    x = np.arange(n)
    for ax, name, target, title in ((axes[0], "ate", ATE_TARGET_CM, "SLAM ATE [cm]"),
                                    (axes[1], "jump", JUMP_TARGET_CM, "largest frame-to-frame jump [cm]")):
        ax.bar(x - 0.2, figures[name][:, 0], 0.4, label=a, color="0.6")
        ax.bar(x + 0.2, figures[name][:, 1], 0.4, label=b, color="tab:blue")
        ax.axhline(target, color="tab:red", lw=1, ls="--", label=f"target {target:g} cm")
        ax.set_ylabel(title)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xticks(x, [f"{t} {s}" for t, s in keys], rotation=60, fontsize=8)
    fig.suptitle(f"{args.method}: {a} vs {b}, per trial (template, seed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "slam_before_after.png", dpi=100)
    print(f"wrote {out / 'table.md'}, {out / 'slam_before_after.png'}")


if __name__ == "__main__":
    main()
