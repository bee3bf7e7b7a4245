"""`ts-drake bench-perf`: runs the two profiled runs and writes perf.md, perf.json and perf.png.

The targets it prints beside its figures: the diagram's own overhead at most 10 % beyond render + SLAM
per frame, per-frame cost and memory flat along 100 m (last 10 % over first 10 % <= 1.2),
the TS law <= 0.2 ms per step with 200 features, and the paper protocol within 1.15x of
its render + SLAM time divided by the cores. Its "Targets" table holds the speed targets of
the main job and the protocol (TARGETS), each with the figure measured.
"""

import csv
import json
import os
import sys
from pathlib import Path

import numpy as np

from ts_drake.bench.perf import (
    STAGES,
    TS_PLUS_LAWS,
    growth,
    law_ms,
    measure,
    profilable_scenario,
    stage_medians_ms,
)
from ts_drake.bench.provenance import provenance
from ts_drake.bench.store import BenchError, read_csv, write_atomic
from ts_drake.report import strict_json

STAGE_LABELS = {"render": "render (stereo pair)", "slam_frontend": "SLAM front end (ORB + stereo)",
                "slam_tracking": "SLAM tracking", "slam_backend": "SLAM back end (median / mean per frame)",
                "ts_law": "TS law", "mcap_record": "MCAP log: the image's JPEG", "rest": "rest of the diagram",
                "total": "total per frame"}


PROTOCOL_RATIO = "protocol wall / ((render + SLAM) / cores)"
# (figure, comparison, target): the speed asked of the main job and of the protocol on 2 cores.
TARGETS = (("main job real-time factor", ">=", 1.0), ("render, stereo pair [ms]", "<=", 12.0),
           ("SLAM per frame: front end + tracking + back end mean [ms]", "<=", 15.0),
           ("SLAM front end (ORB + stereo) [ms]", "<=", 9.0),
           ("diagram beyond render + SLAM [ms per frame]", "<=", 3.0),
           ("MCAP log: share of the main job's wall time [%]", "<=", 5.0),
           ("protocol wall [min]", "<=", 90.0), (PROTOCOL_RATIO, "<=", 1.05))


def mcap_share(m):
    """The MCAP log's share of the main job's wall time [%]: compression during the run and the writing after
    it, over the run and the writing."""
    return 100.0 * (m["mcap_record_s"] + m["mcap_write_s"]) / (m["wall_time_s"] + m["mcap_write_s"])


def target_lines(figures):
    """Markdown rows of TARGETS with the measured `figures` (by name; absent ones are skipped)."""
    lines = ["## Targets", "", "| figure | measured | target | met |", "|---|---|---|---|"]
    for name, op, target in TARGETS:
        if name in figures:
            value = figures[name]
            met = value >= target if op == ">=" else value <= target
            lines.append(f"| {name} | {value:.2f} | {op} {target:g} | {'yes' if met else 'no'} |")
    return lines + [""]


def _elapsed(run):
    value = run["elapsed_s"] if isinstance(run, dict) and "elapsed_s" in run else None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
        raise ValueError(f"a run without a number elapsed_s: {json.dumps(run)[:60]}")
    return value


def protocol_time(bench_dirs):
    """Wall time of bench runs against their trials' render + SLAM seconds divided by the cores."""
    elapsed, work, trials = 0.0, 0.0, 0
    for d in bench_dirs:
        runs, results = Path(d) / "runs.json", Path(d) / "results.csv"
        if not runs.is_file():
            raise BenchError(f"--bench-dir {d} holds no bench run (no runs.json)")
        try:
            logged = json.loads(runs.read_text())
            elapsed += sum(_elapsed(r) for r in logged)
        except (OSError, ValueError, TypeError, UnicodeDecodeError) as e:
            raise BenchError(f"--bench-dir {d}: {runs.name} is not a list of runs with their elapsed_s "
                             f"({str(e).splitlines()[0][:80] or type(e).__name__})") from None
        try:
            rows = read_csv(results)
        except (OSError, ValueError, csv.Error, UnicodeDecodeError) as e:
            raise BenchError(f"--bench-dir {d}: cannot read {results.name} "
                             f"({getattr(e, 'strerror', None) or str(e)[:80] or type(e).__name__})") from None
        trials += len(rows)
        work += sum((r.get("render_s_total") or 0) + (r.get("slam_s_total") or 0) + (r.get("tracker_s_total") or 0)
                    for r in rows)
    cores = os.cpu_count()
    return {"trials": trials, "wall_s": elapsed, "render_slam_s": work, "cores": cores,
            "ratio": elapsed / (work / cores) if work else float("nan")}


def _plot(p, out, header):
    import matplotlib.pyplot as plt

    from ts_drake.bench.plots import footer, save_figure

    fig, (ax_c, ax_m) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    frames = np.maximum(p.chunk_frames, 1)
    bottom = np.zeros(len(frames))
    for stage in STAGES:
        ms = 1e3 * np.clip(p.chunk_stage[stage], 0, None) / frames
        ax_c.fill_between(p.chunk_distance_m, bottom, bottom + ms, step="post", label=STAGE_LABELS[stage], alpha=0.8)
        bottom += ms
    ax_c.set_ylabel("wall ms per frame")
    ax_c.set_title(f"{p.name}: per-frame cost by stage along the path")
    ax_c.legend(fontsize=7, loc="upper right")
    ax_c.grid(alpha=0.3)
    ax_m.plot(p.chunk_distance_m, p.chunk_rss_mb, "k", label="resident")
    ax_m.plot(p.chunk_distance_m, p.chunk_heap_mb, "C1", label="heap in use")
    ax_m.set_ylabel("memory [MB]")
    ax_m.legend()
    ax_m.set_xlabel("distance along the path [m]")
    ax_m.grid(alpha=0.3)
    footer(fig, header)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    save_figure(fig, out)


def bench_perf(args, command_line):
    if args.law_repeats < 1:
        raise BenchError(f"--law-repeats must be at least 1, got {args.law_repeats}")
    profilable_scenario(args.main, args.scenario_text)
    if not args.skip_long:
        profilable_scenario(args.long, args.scenario_text)
    protocol = protocol_time(args.bench_dir) if args.bench_dir else None
    header = provenance(command_line)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise BenchError(f"cannot create --out {out} ({e.strerror})") from None
    print("bench-perf: TS law timing", file=sys.stderr)
    law = law_ms(repeats=args.law_repeats)
    # Every option on (latency compensation and the previous w are passed), at 200 features.
    ts_plus_law = {w: law_ms((200,), args.law_repeats, options) for w, options in TS_PLUS_LAWS.items()}
    print(f"bench-perf: main job {args.main}", file=sys.stderr)
    main = measure(args.main, args.scenario_text, Path(args.main).stem)
    long = None
    if not args.skip_long:
        print(f"bench-perf: long run {args.long}", file=sys.stderr)
        long = measure(args.long, args.scenario_text, Path(args.long).stem)

    stages = stage_medians_ms(main)
    m = main.metrics
    rtf = m["sim_time_s"] / m["wall_time_s"]
    # Over the whole run: the diagram's own time (the chunks' wall time minus the timed stages) per render + SLAM time.
    render_slam = sum(float(np.sum(main.chunk_stage[k])) for k in ("render", "slam_frontend", "slam_tracking",
                                                                     "slam_backend"))
    overhead = float(np.sum(main.chunk_stage["rest"]) + np.sum(main.chunk_stage["ts_law"])) / render_slam
    lines = ["# Performance benchmark", "", *[f"- {h}" for h in header], "",
             f"## Per frame, {main.name} ({m['method']} on {m['trajectory']}, {m['length_m']:.1f} m, "
             f"{m.get('frames', 0)} frames)", "", "| stage | median ms per frame |", "|---|---|"]
    for stage in (*STAGES, "total"):
        value = (f"{stages[stage]:.1f} / {stages['slam_backend_mean']:.1f}" if stage == "slam_backend"
                 else f"{stages[stage]:.1f}")
        lines.append(f"| {STAGE_LABELS[stage]} | {value} |")
    lines += ["", f"- real-time factor: {rtf:.3f} ({m['sim_time_s']:.1f} sim s in {m['wall_time_s']:.1f} wall s)",
              f"- ALE {m['ale_cm']:.2f} cm, TE {m['te_cm']:.2f} cm, {m.get('replenishments', 0)} replenishments",
              f"- the diagram beyond render + SLAM: {100 * overhead:+.1f} % of their time per frame "
              f"(target <= 10 %; over the whole run: wall time minus render and SLAM, the TS law included)",
              *([f"- the MCAP log (outputs.mcap): {m['mcap_record_s']:.1f} s compressing images during the run + "
                 f"{m['mcap_write_s']:.1f} s writing run.mcap ({m['mcap_mb']:.0f} MB) after it: "
                 f"{mcap_share(m):.1f} % of the main job's wall time (target <= 5 %)"] if "mcap_write_s" in m else []),
              "", "## TS law per step", "", "| features | median ms | p90 ms |", "|---|---|---|",
              *[f"| {n} | {a:.3f} | {b:.3f} |" for n, (a, b) in law.items()], "", "(target: <= 0.2 ms at 200)", "",
              "## TS+ law per step, every option on", "",
              "linear velocity, smoothing 0.05 s, latency compensation and the weighting of the row (docs/ts_plus.md)",
              "", "| weighting | features | median ms | p90 ms |", "|---|---|---|---|",
              *[f"| {w} | {n} | {a:.3f} | {b:.3f} |" for w, rows in ts_plus_law.items() for n, (a, b) in rows.items()],
              "", "(target: <= 0.2 ms at 200)", ""]
    result = {"header": header, "stages_ms": stages, "real_time_factor": rtf, "overhead": overhead,
              "law_ms": {str(k): v for k, v in law.items()},
              "ts_plus_law_ms": {w: {str(k): v for k, v in rows.items()} for w, rows in ts_plus_law.items()},
              "main_metrics": m}
    if long is not None:
        g = growth(long)
        lm = long.metrics
        lines += [f"## Growth along {lm['length_m']:.0f} m ({long.name})", "",
                  f"- per-frame cost: {g['cost_first_ms']:.1f} ms in the first 10 %, {g['cost_last_ms']:.1f} ms in "
                  f"the last 10 %: ratio {g['cost_ratio']:.2f} (target <= 1.2)",
                  *([f"- per-frame cost in the last 10 % against the same stretch of the path when first driven "
                     f"(the same views): {g['cost_last_ms']:.1f} ms vs {g['cost_same_place_first_ms']:.1f} ms: "
                     f"ratio {g['cost_same_place_ratio']:.2f}"] if "cost_same_place_ratio" in g else []),
                  f"- resident memory: {g['rss_first_mb']:.0f} MB, then {g['rss_last_mb']:.0f} MB: ratio "
                  f"{g['rss_ratio']:.2f} (target <= 1.2)",
                  f"- malloc heap in use (C, C++ and numpy buffers): {g['heap_first_mb']:.0f} MB, then "
                  f"{g['heap_last_mb']:.0f} MB: ratio {g['heap_ratio']:.2f}; the SLAM map at the end: "
                  f"{lm['slam_map_mb']:.0f} MB "
                  f"({lm['map_points']} points, {lm['keyframes']} keyframes)",
                  f"- real-time factor {lm['sim_time_s'] / lm['wall_time_s']:.3f}; ALE {lm['ale_cm']:.2f} cm, "
                  f"{lm.get('replenishments', 0)} replenishments, failed: {lm['failed']}", "",
                  "![per-frame cost and memory along the path](perf.png)", ""]
        result["growth"] = g
        result["long_series"] = {"distance_m": long.chunk_distance_m.tolist(),
                                 "cost_ms_per_frame": (1e3 * long.chunk_seconds_per_frame()).tolist(),
                                 "rss_mb": long.chunk_rss_mb.tolist(), "heap_mb": long.chunk_heap_mb.tolist()}
        result["long_metrics"] = lm
        _plot(long, out / "perf.png", header)
    if protocol is not None:
        lines += ["## Bench protocol wall time", "",
                  f"- {protocol['trials']} trials in {protocol['wall_s'] / 60:.1f} min of bench runs; their render + "
                  f"SLAM time {protocol['render_slam_s'] / 60:.1f} min / {protocol['cores']} cores = "
                  f"{protocol['render_slam_s'] / protocol['cores'] / 60:.1f} min: ratio {protocol['ratio']:.2f} "
                  f"(target <= {next(t for f, _, t in TARGETS if f == PROTOCOL_RATIO):g})", ""]
        result["protocol"] = protocol
    figures = {"main job real-time factor": rtf, "render, stereo pair [ms]": stages["render"],
               "SLAM per frame: front end + tracking + back end mean [ms]":
                   stages["slam_frontend"] + stages["slam_tracking"] + stages["slam_backend_mean"],
               "SLAM front end (ORB + stereo) [ms]": stages["slam_frontend"],
               "diagram beyond render + SLAM [ms per frame]": stages["rest"]}
    if "mcap_write_s" in m:
        figures["MCAP log: share of the main job's wall time [%]"] = mcap_share(m)
    if protocol is not None:
        figures["protocol wall [min]"] = protocol["wall_s"] / 60
        figures["protocol wall / ((render + SLAM) / cores)"] = protocol["ratio"]
    lines += target_lines(figures)
    result["targets"] = figures
    text = "\n".join(lines)
    write_atomic(out / "perf.md", text)
    write_atomic(out / "perf.json", strict_json.dumps(json.loads(json.dumps(result, default=float)), indent=1) + "\n")
    print(text)
    return 0

