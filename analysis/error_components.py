#!/usr/bin/env python3
"""A run's tracking error beside its estimator's error, along and across the desired path.

Usage: analysis/error_components.py RUN_DIR [--every 5] [--out RUN_DIR/error_components.png]

RUN_DIR is a `ts-drake run` output folder (desired.tum, actual.tum, estimate.tum; run.mcap, when the run
wrote one, gives the replenishment times). Both errors are split along the desired heading (+: ahead)
and across it (+: to the left):
- the tracking error, actual - desired;
- minus the estimator's error, -(estimate - actual);
and the table adds the estimator's heading error.
A servo that poses its pools at the estimate steers the robot onto the path as seen from that estimate,
so where the pool's pose is off by e, the robot settles towards -e. The plot draws both, with the
replenishments; the table prints them every --every s.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np  # noqa: E402

from ts_drake.report.files import read_tum  # noqa: E402
from ts_drake.se2 import along_track_offsets, lateral_offsets, wrap_angle  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def error_components(desired, actual, estimate):
    """{name: (along, across)} of the tracking error and of minus the estimator's error, in metres; the
    poses are N x 3 (x, y, yaw) at the same times, the heading is the desired one."""
    def split(reference_xy):
        frames = np.column_stack([reference_xy, desired[:, 2]])  # at the reference, with the desired heading
        return along_track_offsets(actual, frames), lateral_offsets(actual, frames)

    return {"tracking error": split(desired[:, :2]), "minus the estimator's error": split(estimate[:, :2])}


def heading_error(actual, estimate):
    """The estimator's heading error, estimate - actual yaw wrapped to [-pi, pi) [rad]: a heading off by d
    makes the estimate's position error grow across the path at d per metre driven."""
    return wrap_angle(estimate[:, 2] - actual[:, 2])


def replenishment_times(mcap_path):
    """Simulated times [s] of the replenishments logged in a run.mcap's /status channel."""
    from mcap.reader import make_reader

    with open(mcap_path, "rb") as f:
        return [m.log_time * 1e-9 for _, _, m in make_reader(f).iter_messages(topics=["/status"])
                if json.loads(m.data).get("replenished")]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--every", type=float, default=5.0, help="table period [s]")
    parser.add_argument("--out", type=Path, help="the plot (default RUN_DIR/error_components.png)")
    args = parser.parse_args()
    files = {n: args.run_dir / f"{n}.tum" for n in ("desired", "actual", "estimate")}
    missing = [str(p) for p in files.values() if not p.is_file()]
    if missing:
        sys.exit(f"error_components: {', '.join(missing)} not found (a run of a method with an estimator writes "
                 "estimate.tum)")
    tracks = {n: read_tum(p) for n, p in files.items()}
    times = tracks["actual"][0]
    poses = {n: track[1] for n, track in tracks.items()}
    if not all(len(p) == len(times) for p in poses.values()):
        sys.exit("error_components: desired.tum, actual.tum and estimate.tum differ in length")
    parts = error_components(poses["desired"], poses["actual"], poses["estimate"])
    mcap = args.run_dir / "run.mcap"
    pools = replenishment_times(mcap) if mcap.is_file() else []

    heading = np.degrees(heading_error(poses["actual"], poses["estimate"]))
    print("| t [s] | tracking error along [cm] | across | minus the estimator's error along | across "
          "| estimator's heading error [deg] |")
    print("|---|---|---|---|---|---|")
    for t in np.arange(0.0, times[-1] + 1e-9, args.every):
        i = min(int(np.searchsorted(times, t)), len(times) - 1)
        (ta, tc), (ea, ec) = parts["tracking error"], parts["minus the estimator's error"]
        print(f"| {times[i]:.1f} | {100 * ta[i]:.1f} | {100 * tc[i]:.1f} | {100 * ea[i]:.1f} | {100 * ec[i]:.1f} "
              f"| {heading[i]:.2f} |")
    if pools:
        print("replenishments at " + ", ".join(f"{t:.1f}" for t in pools) + " s")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4), sharex=True)
    for k, (ax, title) in enumerate(zip(axes, ("along the path (+: ahead)", "across the path (+: left)"))):
        for (name, comps), style in zip(parts.items(), ("r-", "b:")):
            ax.plot(times, 100 * comps[k], style, label=name)
        for t in pools:
            ax.axvline(t, color="c", lw=0.8)
        ax.axhline(0, color="gray", lw=0.8)
        ax.set(title=title, xlabel="t [s]", ylabel="cm")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    fig.suptitle(f"{args.run_dir.name}" + (f" (replenishments: {len(pools)}, cyan)" if pools else ""))
    fig.tight_layout()
    out = args.out or args.run_dir / "error_components.png"
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
