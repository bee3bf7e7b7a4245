"""ts-drake: command-line entry point.

    ts-drake run [SCENARIO_FILE] [--scenario-text YAML] [--seed N] [--out DIR]
    ts-drake diagram [SCENARIO_FILE] [--scenario-text YAML] --out FILE.svg
    ts-drake bench [--suite short|long|all|fair|disturbances|ablation|gains|gain_choice|replenishment|slam]
                   [--methods ...] [--templates ...]
                   [--conditions ...] [--trials N] [--jobs N] [--executor local|ray] [--ray-address ADDR]
                   [--scenario-text YAML] [--gains-from DIR] [--reuse-from DIR] [--rerun-mixed]
                   [--out DIR] [--resume | --report-only]
    ts-drake bench-perf [--main SCENARIO] [--long SCENARIO] [--bench-dir DIR ...] [--out DIR]
    ts-drake make-world [--seed N] [--out DIR]
    ts-drake foxglove-layout [--out FILE]
    ts-drake mcap-preview RUN_MCAP [--time S] [--out FILE.png]
"""

import argparse
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

from ts_drake import DIAGRAMS_DIR, ROOT_DIR
from ts_drake.ending import (
    EXIT_INTERNAL,
    EXIT_RUN_FAILED,
    EXIT_TRIALS_CRASHED,
    EXIT_USAGE,
    HELP,
    RECEIVED,
    end_if_received,
    end_on_signals,
    ending_signal,
)

DEFAULT_SCENARIO = DIAGRAMS_DIR / "default.yaml"
# The exit statuses are ts_drake/ending.py's.


class CliError(Exception):
    """A user-facing error: printed as one line, exit status 2."""


def _load(args):
    from ts_drake.scenario import load_scenario

    return load_scenario(args.scenario, args.scenario_text, getattr(args, "seed", None))


def _default_out(scenario):
    return Path("out") / f"{scenario.trajectory.name}_{scenario.method}_seed{scenario.random_seed}"


def _out_path(text):
    """A non-empty --out path (an empty one would mean the current folder)."""
    if not text or not text.strip():
        raise CliError("--out must name a folder, got an empty path")
    if not text.isprintable():  # a newline would split the one-line errors that name it
        raise CliError(f"--out must be a path without control characters, got {text[:80]!r}")
    from ts_drake.scenario import NAME_MAX, PATH_MAX, path_fits

    if not path_fits(text):
        raise CliError(f"--out: a path of {len(text)} characters, or one of its names, is longer than the system "
                       f"allows (names of {NAME_MAX} bytes, paths of {PATH_MAX}), got {text[:40]!r}...")
    path = Path(text)
    if path.is_symlink() and not path.exists():
        raise CliError(f"--out {text} is a symbolic link to {os.readlink(path)}, which does not exist "
                       "(or loops)")
    return path


def cmd_run(args):
    from pydrake.common.yaml import yaml_dump_typed

    from ts_drake.folder_lock import release_folder
    from ts_drake.report.files import check_writable, hold_output_folder, write_run_outputs
    from ts_drake.simulation import run

    out_dir = _out_path(args.out) if args.out is not None else None
    scenario = _load(args)
    out_dir = out_dir or _default_out(scenario)
    end_if_received()  # the modules are loaded: a signal they swallowed ends the command before it runs
    created = not out_dir.exists()
    check_writable(out_dir)
    lock, made_lock = hold_output_folder(out_dir)
    try:
        result = run(scenario, progress=not args.quiet)
        end_if_received()
        written = write_run_outputs(out_dir, result, yaml_dump_typed(scenario), plots=scenario.outputs.plots)
    except BaseException:
        release_folder(out_dir, lock, remove=made_lock)
        if created and out_dir.is_dir() and not any(out_dir.iterdir()):
            out_dir.rmdir()  # a run that ends in an error leaves no empty folder behind
        raise
    release_folder(out_dir, lock, remove=made_lock)
    m = result.metrics
    status = f"FAILED ({m['failure_reason']})" if m["failed"] else "ok"
    servo = (f"servoed {m['servo_distance_m']:.1f} m, nF min {m['nf_min']}, {m['replenishments']} "
             f"replenishments, " if "servo_distance_m" in m else "")
    print(f"{m['method']} on {m['trajectory']} (seed {m['seed']}): ALE {m['ale_cm']:.2f} cm, "
          f"TE {m['te_cm']:.2f} cm, ACS {m['acs']:.3f}, ANCE {m['ance']:.4f}, {servo}"
          f"{m['length_m']:.1f} m in {m['sim_time_s']:.1f} sim s / {m['wall_time_s']:.1f} wall s: {status}")
    print(f"wrote {out_dir}/: " + ", ".join(sorted(written)))
    if args.json:
        from ts_drake.report.strict_json import dumps

        print(dumps(m))
    return EXIT_RUN_FAILED if m["failed"] else 0


DIAGRAM_FORMATS = ("svg", "png", "pdf")


def cmd_diagram(args):
    from ts_drake.diagram import build_loop

    scenario = _load(args)
    dot = shutil.which("dot")
    if dot is None:
        raise CliError("graphviz 'dot' not found (install the Debian package graphviz)")
    out = _out_path(args.out)
    if not out.parent.is_dir():
        raise CliError(f"output folder {out.parent} does not exist")
    loop = build_loop(scenario)
    graph = loop.diagram.GetGraphvizString(max_depth=2)
    fmt = out.suffix.lstrip(".").lower() or "svg"
    if fmt not in DIAGRAM_FORMATS:
        raise CliError(f"--out {out}: the diagram is written as {', '.join(DIAGRAM_FORMATS)} (by its suffix), "
                       f"not .{fmt}")
    done = subprocess.run([dot, f"-T{fmt}"], input=graph.encode(), capture_output=True)
    if done.returncode != 0:
        raise CliError(f"dot failed: {done.stderr.decode().strip().splitlines()[0]}")
    try:
        out.write_bytes(done.stdout)
    except OSError as e:
        raise CliError(f"cannot write {out} ({e.strerror})") from None
    print(f"wrote {out}")
    return 0


def _command_line():
    """The command as typed, for the headers of the bench's files."""
    return "ts-drake " + " ".join(sys.argv[1:])


def cmd_bench(args):
    from ts_drake.bench.config import BenchConfig
    from ts_drake.bench.run import bench

    args.out = _out_path(args.out)
    return EXIT_TRIALS_CRASHED if bench(BenchConfig.from_options(args), _command_line()) else 0


def cmd_bench_perf(args):
    from ts_drake.bench.perf_report import bench_perf

    _out_path(args.out)
    return bench_perf(args, _command_line())


def cmd_make_world(args):
    from ts_drake.world.build import write_world

    out = _out_path(args.out)
    try:
        print(write_world(out, args.seed))
    except OSError as e:
        raise CliError(f"cannot write the world into {out} ({e.strerror})") from None
    return 0


def cmd_foxglove_layout(args):
    from ts_drake.bench.store import write_atomic
    from ts_drake.report.foxglove_layout import layout_json

    out = _out_path(args.out)
    write_atomic(out, layout_json())
    print(f"wrote {out}")
    return 0


def cmd_mcap_preview(args):
    from ts_drake.report.mcap_preview import NotARunLog, preview

    out = _out_path(args.out)
    try:
        t = preview(args.mcap, args.time, out)
    except NotARunLog as e:
        raise CliError(str(e)) from None
    print(f"wrote {out} (t = {t:.2f} s)")
    return 0


class _OneLineErrors(argparse.ArgumentParser):
    """argparse, with a usage error on one line (as every other error) instead of the usage text and the error."""

    def error(self, message):
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(EXIT_USAGE)


class _ShowDefaults(argparse.HelpFormatter):
    """Help that ends each option with its default, unless the help already says it or there is none."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or any(action.default is x for x in (None, False, argparse.SUPPRESS)) \
                or action.default == "":
            return text
        return f"{text} (default: {action.default})".strip()


def _parser():
    parser = _OneLineErrors(prog="ts-drake", description="Trajectory servoing in a Drake diagram.",
                                     epilog=HELP)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_OneLineErrors)
    formatter = _ShowDefaults

    def scenario_args(p):
        p.add_argument("scenario", nargs="?", default=str(DEFAULT_SCENARIO.relative_to(Path.cwd()))
                       if DEFAULT_SCENARIO.is_relative_to(Path.cwd()) else str(DEFAULT_SCENARIO),
                       help="scenario YAML file")
        p.add_argument("--scenario-text", default="", help="YAML text layered over the file, e.g. '{method: ro}'")

    run = sub.add_parser("run", formatter_class=formatter, help="run one closed-loop simulation and write its outputs",
                         description="Runs one closed-loop simulation and writes its outputs. The default scenario "
                                     "renders the stereo pair at 640 x 480, 30 Hz, for the 70 s of LRU: about 3 "
                                     "minutes on 2 cores. Exit status 3: the run completed as FAILED.")
    scenario_args(run)
    run.add_argument("--seed", type=int, help="override random_seed")
    run.add_argument("--out", help="output folder; by default out/<trajectory>_<method>_seed<N>")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--json", action="store_true", help="also print metrics.json on one line")
    run.set_defaults(func=cmd_run)

    diagram = sub.add_parser("diagram", formatter_class=formatter, help="draw the system diagram with Graphviz")
    scenario_args(diagram)
    diagram.add_argument("--out", required=True, help="output file (.svg, .png or .pdf)")
    diagram.set_defaults(func=cmd_diagram)

    from ts_drake.bench.suites import SUITES

    bench = sub.add_parser("bench", formatter_class=formatter,
                           help="run a suite (the paper's protocol, say) as independent trials and write its report")
    bench.add_argument("--suite", choices=tuple(SUITES), default="short",
                       help="what to run: " + "; ".join(f"'{s.name}': {s.summary}" for s in SUITES.values()))
    bench.add_argument("--methods", nargs="+",
                       help="methods to run on every template of the suite (default: each suite's own: " +
                            "; ".join(f"{s.name} {s.default_methods_text()}" for s in SUITES.values()) + ")")
    bench.add_argument("--templates", nargs="+", help="only these templates of the suite")
    bench.add_argument("--conditions", nargs="+", help="only these of the suite's conditions: a disturbance, an "
                                                      "ablation variant, a gain, a tau (default: all)")
    bench.add_argument("--trials", type=int, default=5, help="trials per template and method; trial k uses seed k")
    bench.add_argument("--first-trial", type=int, default=0, help="run trials first..N-1 only (to split a protocol)")
    bench.add_argument("--jobs", type=int, help="trials at a time (default: 2 local, the cluster's CPUs on Ray)")
    bench.add_argument("--executor", choices=("local", "ray"), default="local",
                       help="local worker processes, or Ray tasks")
    bench.add_argument("--ray-address", help="Ray cluster address (default: start a local Ray instance)")
    bench.add_argument("--scenario-text", default="", help="YAML layered over every trial's scenario")
    bench.add_argument("--gains-from", type=Path, help="--suite fair: the folder of the gain choice (--suite "
                                                        "gain_choice) whose chosen gains it runs")
    bench.add_argument("--reuse-from", type=Path, help="take from this bench folder the done records of this run's "
                                                        "very trials run at this commit, instead of running them")
    bench.add_argument("--rerun-mixed", action="store_true",
                       help="with --resume: run again here each (template, seed)'s trials that ran on another "
                            "processor class where its trials ran on two (the old records kept aside)")
    bench.add_argument("--out", default=str(Path("out") / "bench"), help="results folder")
    bench.add_argument("--resume", action="store_true", help="keep the folder's finished trials and run the rest")
    bench.add_argument("--report-only", action="store_true",
                       help="run nothing: rewrite --out's results.csv and report from its trial records")
    bench.set_defaults(func=cmd_bench)

    perf = sub.add_parser("bench-perf", formatter_class=formatter,
                          help="per-frame time by stage, real-time factor, growth along 100 m")
    perf.add_argument("--main", default=str(DEFAULT_SCENARIO), help="scenario of the per-stage run")
    perf.add_argument("--long", default=str(DIAGRAMS_DIR / "ts_loop_100m.yaml"), help="scenario of the growth run")
    perf.add_argument("--skip-long", action="store_true", help="no growth run")
    perf.add_argument("--scenario-text", default="", help="YAML layered over both scenarios")
    perf.add_argument("--law-repeats", type=int, default=2000, help="TS law steps timed per feature count")
    perf.add_argument("--bench-dir", nargs="+", help="bench results folders whose wall time to report")
    perf.add_argument("--out", default=str(Path("out") / "perf"), help="output folder")
    perf.set_defaults(func=cmd_bench_perf)

    world = sub.add_parser("make-world", formatter_class=formatter,
                           help="draw the procedurally textured corridors world (the same seed, the same files)")
    world.add_argument("--seed", type=int, default=0, help="texture and layout seed")
    world.add_argument("--out", default=str(ROOT_DIR / "models" / "world" / "corridors"), help="the world's folder")
    world.set_defaults(func=cmd_make_world)

    layout = sub.add_parser("foxglove-layout", formatter_class=formatter,
                            help="write the Foxglove layout for run.mcap (Layouts > Import from file)")
    layout.add_argument("--out", default=str(ROOT_DIR / "docs" / "foxglove_layout.json"), help="the layout file")
    layout.set_defaults(func=cmd_foxglove_layout)

    preview = sub.add_parser("mcap-preview", formatter_class=formatter,
                             help="draw one moment of a run.mcap as Foxglove's layout shows it (no Foxglove needed)")
    preview.add_argument("mcap", help="a run's run.mcap")
    preview.add_argument("--time", type=float, help="the moment to draw, s (default: the middle of the run)")
    preview.add_argument("--out", default="preview.png", help="the picture (PNG)")
    preview.set_defaults(func=cmd_mcap_preview)
    return parser


def main(argv=None):
    end_on_signals()  # first: a SIGTERM while the modules load ends the command as it would later
    try:
        return _main(argv)
    except BaseException as e:
        signum = ending_signal(e)
        if signum is None:
            raise
        said = "interrupted" if signum == signal.SIGINT else f"ended by {signal.Signals(signum).name}"
        print(f"ts-drake: {said}; earlier results were left as they were", file=sys.stderr)
        return 128 + signum


def _main(argv):
    args = _parser().parse_args(argv)
    from ts_drake.bench.store import BenchError
    from ts_drake.report.files import OutputError
    from ts_drake.scenario import ScenarioError
    from ts_drake.sensors.x_display import NoXDisplay
    from ts_drake.world.build import WorldCacheError

    end_if_received()

    try:
        return args.func(args)
    except (CliError, ScenarioError, OutputError, BenchError, NoXDisplay, WorldCacheError) as e:
        print(f"ts-drake: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except Exception:
        if RECEIVED:
            raise  # what a signal turned into (main says so)
        import traceback

        traceback.print_exc()
        print("ts-drake: internal error (a bug in ts_drake: the traceback above says where)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
