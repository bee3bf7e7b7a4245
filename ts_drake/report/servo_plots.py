"""features.png: desired and tracked feature paths in the image plane, and the matched features nF over time."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def feature_paths(steps, count=25):
    """{id: (times, tracked uv M x 2, desired uv M x 2)} of the `count` ids matched in the most steps."""
    seen = {}
    for step in steps:
        for i, fid in enumerate(step.ids):
            seen.setdefault(int(fid), []).append((step.time, step.uv[i], step.uv_desired[i]))
    longest = sorted(seen, key=lambda fid: (-len(seen[fid]), fid))[:count]
    return {fid: (np.array([s[0] for s in seen[fid]]), np.array([s[1] for s in seen[fid]]),
                  np.array([s[2] for s in seen[fid]])) for fid in longest}


def plot_features(result, path, width=640, height=480):
    steps = result.log.loop.controller.steps
    m = result.metrics
    fig, (image, counts) = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw={"width_ratios": [1.25, 1]})
    colours = plt.cm.tab20(np.linspace(0, 1, 20))
    for k, (_, uv, uv_d) in enumerate(feature_paths(steps).values()):
        c = colours[k % 20]
        image.plot(uv_d[:, 0], uv_d[:, 1], "--", color=c, lw=1.0)
        image.plot(uv[:, 0], uv[:, 1], "-", color=c, lw=1.4)
        image.plot(*uv[-1], "o", color=c, ms=3)
    image.plot([], [], "k--", lw=1.0, label="desired S*(t)")
    image.plot([], [], "k-", lw=1.4, label="tracked S(t)")
    image.set_xlim(0, width)
    image.set_ylim(height, 0)
    image.set_aspect("equal")
    image.set_xlabel("u [px]")
    image.set_ylabel("v [px]")
    image.legend(loc="upper right", fontsize=8)
    image.set_title(f"{m['trajectory']} / {m['method']}: the 25 longest-matched features")

    t = np.array([s.time for s in steps])
    nf = np.array([s.matched for s in steps])
    fallback = np.array([s.fallback for s in steps])
    counts.plot(t, nf, "b-", lw=1.2, label="nF: matched in S and S*")
    counts.plot(t[fallback], nf[fallback], "r.", ms=3, label="feedforward fallback")
    pools = sorted({s.pool for s in steps if s.pool >= 0})
    for p in pools[1:]:
        counts.axvline(min(s.time for s in steps if s.pool == p), color="0.5", lw=0.8, ls=":")
    counts.set_xlabel("t [s]")
    counts.set_ylabel("features")
    counts.set_ylim(bottom=0)
    counts.grid(alpha=0.3)
    counts.legend(loc="upper right", fontsize=8)
    counts.set_title(f"nF min {m['nf_min']}, mean {m['nf_mean']:.0f}; servoed {m['servo_distance_m']:.2f} of "
                     f"{m['length_m']:.2f} m")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
