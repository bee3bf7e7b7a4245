#!/usr/bin/env python3
"""What the estimator receives under each of the disturbance suite's image disturbances: one left image each.

Usage: analysis/disturbance_gallery.py [--trajectory STT] [--seed 0] [--out docs/images/disturbances_STT.png]

The robot stands on the desired path (no controller), and each image goes through the same functions as
in the simulation (ts_drake.sensors.frame_grabber and ts_drake.sensors.faults), with the suite's
severities (ts_drake.bench.disturbance_suite.conditions) and the scenario's seed:
- undisturbed and `textureless`, at the middle of the path, where the plain stretch is;
- `pixel_noise` there too, as a 4x crop of its busiest eighth (2 grey levels hardly show at full size);
- `exposure`, at the frame within 2 s of the middle whose gain is furthest from 1;
- `motion_blur`, where the path turns fastest;
- `walkers`, when the first walker crosses the path.
A blackout's frame is black and a dropped one never arrives, so neither is drawn.
"""

import argparse
from pathlib import Path

import numpy as np  # noqa: E402

from ts_drake import noise  # noqa: E402
from ts_drake.bench.disturbance_suite import conditions  # noqa: E402
from ts_drake.bench.trials import Trial, trial_scenario  # noqa: E402
from ts_drake.scenario import rendered_world_sdf, world_sdf  # noqa: E402
from ts_drake.sensors import faults  # noqa: E402
from ts_drake.sensors.frame_grabber import add_pixel_noise  # noqa: E402
from ts_drake.trajectory.desired import make_trajectory  # noqa: E402
from ts_drake.world.floor_plan import floor_plan  # noqa: E402
from ts_drake.world.views import CameraViews  # noqa: E402
from ts_drake.world.walkers import walker_paths  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def scenario_of(template, condition, seed):
    """The scenario of the suite's `ts` trial of that condition and seed."""
    return trial_scenario(Trial("ts", template, seed, conditions(template)[condition], condition))


def left_image(scenario, t, walkers=()):
    """The rendered left image at the desired pose at time t (walkers posed at t)."""
    views = CameraViews(rendered_world_sdf(scenario), scenario.camera, walkers=walkers)
    views.set_time(t)
    views.set_pose(make_trajectory(scenario.trajectory).pose(t))
    return views.color()


def frame_index(scenario, t):
    return int(round(t * scenario.camera.rate_hz))


def panels(template, seed):
    """[(title, image)] of the gallery."""
    base = scenario_of(template, "none", seed)
    g = make_trajectory(base.trajectory)
    middle = frame_index(base, g.duration / 2) / base.camera.rate_hz  # a frame's time, as in the loop
    out = [(f"undisturbed, t = {middle:.1f} s", left_image(base, middle))]

    s = scenario_of(template, "pixel_noise", seed)
    k = frame_index(s, middle)
    noisy = add_pixel_noise(out[0][1], s.camera.pixel_noise_std, noise.generator(seed, noise.PIXEL_NOISE, k))
    bh, bw = noisy.shape[0] // 8, noisy.shape[1] // 8  # the crop: the undisturbed image's busiest eighth
    blocks = out[0][1][:8 * bh, :8 * bw].reshape(8, bh, 8, bw, 3).astype(float)
    i, j = np.unravel_index(np.argmax(blocks.std(axis=(1, 3, 4))), (8, 8))
    crop = noisy[i * bh:(i + 1) * bh, j * bw:(j + 1) * bw]
    out.append((f"pixel noise {s.camera.pixel_noise_std:g} grey levels (a {bw} x {bh} crop, 4x)",
                np.kron(crop, np.ones((4, 4, 1), np.uint8))))

    s = scenario_of(template, "exposure", seed)
    times = [t for t in np.arange(middle - 2, middle + 2, 1 / s.camera.rate_hz) if 0 <= t <= g.duration]
    fates = [(faults.frame_fate(s.disturbances, seed, frame_index(s, t), t), t) for t in times]
    fate, t = max(fates, key=lambda ft: abs(np.log(ft[0].gain)))
    out.append((f"exposure: gain {fate.gain:.2f}, t = {t:.2f} s", faults.expose(left_image(s, t), fate)))

    s = scenario_of(template, "motion_blur", seed)
    t = frame_index(s, g.times[np.argmax(np.abs(g.w))]) / s.camera.rate_hz
    w_yaw = float(g.twist(t)[1])  # the desired yaw rate; in the loop the blur follows the robot's own
    K, yaw_axis_C = faults.blur_model(s.camera)
    blurred = faults.rotation_blur(left_image(s, t), K, yaw_axis_C * w_yaw, s.disturbances.exposure_s)
    out.append((f"motion blur: {s.disturbances.exposure_s * 1e3:.0f} ms at {w_yaw:.2f} rad/s, t = {t:.2f} s",
                blurred))

    s = scenario_of(template, "walkers", seed)
    walkers = walker_paths(g, floor_plan(world_sdf(s)), s.disturbances.walkers, seed)
    t = frame_index(s, walkers[0].crossing_time) / s.camera.rate_hz
    out.append((f"walkers: the first crossing, t = {t:.2f} s", left_image(s, t, walkers)))

    s = scenario_of(template, "textureless", seed)
    out.append((f"textureless stretch, t = {middle:.1f} s", left_image(s, middle)))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectory", default="STT")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    out = args.out or ROOT / "docs" / "images" / f"disturbances_{args.trajectory}.png"

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    images = panels(args.trajectory, args.seed)
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.2))
    for ax, (title, image) in zip(axes.flat, images):
        ax.imshow(image)
        ax.set_title(title, fontsize=10)
        ax.axis("off")
    fig.suptitle(f"The left image the estimator receives, {args.trajectory}, seed {args.seed} "
                 "(analysis/disturbance_gallery.py)")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
