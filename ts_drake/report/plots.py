"""tracking.png: top view of desired vs driven path, and the lateral error over time."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ts_drake.report.replay import replenishment_positions, shows_estimate  # noqa: E402
from ts_drake.se2 import lateral_offsets  # noqa: E402
from ts_drake.world.layout import walls  # noqa: E402


def plot_tracking(result, path):
    m = result.metrics
    fig, (top, err) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1, 1.3]})
    desired, actual = result.trajectory.poses, result.actual
    pad = 1.0
    lo = np.minimum(desired[:, :2].min(axis=0), actual[:, :2].min(axis=0)) - pad
    hi = np.maximum(desired[:, :2].max(axis=0), actual[:, :2].max(axis=0)) + pad
    for w in walls():
        top.plot([w.x0, w.x1], [w.y0, w.y1], color="0.3", lw=4, solid_capstyle="butt")
    top.plot(desired[:, 0], desired[:, 1], "g-", lw=2, label="desired g*(t)")
    top.plot(actual[:, 0], actual[:, 1], "r--", lw=1.5, label="driven")
    if shows_estimate(result.log.loop.method) and result.estimate is not None:
        top.plot(result.estimate[:, 0], result.estimate[:, 1], "b:", lw=1.2, label=f"{m['method']} estimate")
    top.plot(*desired[0, :2], "ko", ms=6)
    supervisor = result.log.loop.supervisor
    marks = [r.time for r in supervisor.replenishments] if supervisor is not None else []
    if marks:
        xy = replenishment_positions(result.log)
        top.plot(xy[:, 0], xy[:, 1], "c^", ms=6, mec="k", mew=0.5, label=f"replenishment ({len(marks)})")
    top.set_xlim(lo[0], hi[0])
    top.set_ylim(lo[1], hi[1])
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.legend(loc="best", fontsize=8)
    top.set_title(f"{m['trajectory']} / {m['method']} / seed {m['seed']}")

    lateral = 100.0 * lateral_offsets(result.actual, result.desired)
    err.plot(result.times, lateral, "r-", lw=1)
    err.axhline(0.0, color="0.5", lw=0.8)
    for t in marks:
        err.axvline(t, color="c", lw=0.7, alpha=0.7)
    err.set_xlabel("t [s]")
    err.set_ylabel("lateral error y~ [cm]")
    status = f"FAILED: {m['failure_reason']}" if m["failed"] else ""
    err.set_title(f"ALE {m['ale_cm']:.2f} cm, TE {m['te_cm']:.2f} cm, ACS {m['acs']:.3f} {status}")
    err.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
