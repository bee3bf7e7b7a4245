#!/usr/bin/env python3
"""Hostile input, tried as a new user would: every number of the scenario tree at values nobody should give,
every path as the wrong kind of file, bench options against each other, and signals while a command works.

Usage: scripts/hostile_battery.py [--out docs/results/hostile_battery] [--skip-cli] [--run-accepted N]

Each probe ends in one of these outcomes; only the first three are acceptable:
- refused: a one-line error (exit 2, or ScenarioError in-process), no traceback;
- ran: a run or bench that ended with exit 0 or 3 (FAILED, with its reason), or an accepted scenario;
- stopped: ended by the signal it was sent (128 + N), with no traceback;
- traceback, hang (no end within the probe's time), crash (a native signal), other: defects.

The numeric probes are checked in-process (load_scenario, as every command does first); `--run-accepted N`
also runs N of the accepted ones on SS at 160 x 120, so that an accepted value is seen to run. The table of
counts and every probe's outcome go to OUT/battery.md and OUT/probes.csv.
"""

import argparse
import csv
import dataclasses
import os
import signal
import subprocess
import sys
import tempfile
import time
import typing
from collections import Counter
from pathlib import Path

from ts_drake.scenario import Scenario, ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[1]

GOOD = ("refused", "ran", "stopped")
NUMBERS = ("0", "-1", "1e-12", "1e300", ".nan", "-.inf", "'NaN'", "1e400", "abc")
METHODS_TRIED = ("po", "slam", "ts")
SMALL = "camera: {width: 160, height: 120}, outputs: {replay: false, plots: false, mcap: false}"


def numeric_leaves(cls=Scenario, prefix=""):
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            yield from numeric_leaves(kind, f"{prefix}{f.name}.")
            continue
        if typing.get_origin(kind) is typing.Union:
            kind = next(a for a in typing.get_args(kind) if a is not type(None))
        if kind in (int, float):
            yield f"{prefix}{f.name}"


def nested(path, value):
    text = value
    for part in reversed(path.split(".")):
        text = f"{{{part}: {text}}}"
    return text[1:-1]


def numeric_probes():
    """(kind, name, text) of every numeric field at each hostile value, for each method tried."""
    for path in numeric_leaves():
        for value in NUMBERS:
            for method in METHODS_TRIED:
                yield "number", f"{method}: {path} = {value}", f"{{method: {method}, {nested(path, value)}}}"


def classify_in_process(text):
    try:
        load_scenario(None, text)
        return "ran", "accepted"
    except ScenarioError as e:
        return ("refused", str(e)) if "\n" not in str(e) else ("other", f"multi-line: {e}")
    except RecursionError as e:
        return "traceback", f"RecursionError: {e}"
    except Exception as e:  # noqa: BLE001 - a defect, whatever it is
        return "traceback", f"{type(e).__name__}: {str(e)[:120]}"


def cli(args, timeout=120, signal_after=None, env=None, cwd=ROOT):
    """(outcome, detail) of `ts-drake ARGS`."""
    proc = subprocess.Popen([sys.executable, "-m", "ts_drake.cli", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, **(env or {})})
    try:
        if signal_after is not None:
            delay, sig = signal_after
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                proc.send_signal(sig)
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return "hang", f"no end within {timeout} s"
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("INFO:drake")
             and "sim s" not in line and not line.startswith("bench:")]
    last = lines[-1] if lines else ""
    if "Traceback" in err:
        return "traceback", last[:160]
    if proc.returncode < 0:
        return "crash", f"signal {-proc.returncode}"
    if proc.returncode == 2:
        return ("refused", last[:160]) if len(lines) == 1 else ("other", f"exit 2 with {len(lines)} lines")
    if proc.returncode in (0, 1, 3):
        return "ran", f"exit {proc.returncode}" + (f": {last[:120]}" if last else "")
    if proc.returncode > 128:
        return "stopped", f"exit {proc.returncode}: {last[:120]}"
    return "other", f"exit {proc.returncode}: {last[:120]}"


def path_probes(tmp):
    """(kind, name, args) of the file and folder arguments as every wrong kind of thing."""
    tmp = Path(tmp)
    os.mkfifo(tmp / "fifo")
    (tmp / "loop").symlink_to(tmp / "loop")
    (tmp / "dangling").symlink_to(tmp / "nowhere")
    (tmp / "folder").mkdir()
    (tmp / "huge.yaml").write_bytes(b"# " + b"x" * (3 << 20) + b"\nmethod: po\n")
    (tmp / "binary.yaml").write_bytes(bytes(range(256)))
    (tmp / "empty.yaml").write_text("")
    (tmp / "list.yaml").write_text("- method\n- po\n")
    (tmp / "a_file").write_text("x")
    (tmp / "w_loop.sdf").write_text('<sdf version="1.9"><world name="w"><include><uri>w_loop.sdf</uri></include>'
                                    '</world></sdf>')
    (tmp / "w_bad.sdf").write_text("<sdf><model")
    (tmp / "w_empty.sdf").write_text("")
    scenarios = {"folder": tmp / "folder", "FIFO": tmp / "fifo", "symlink loop": tmp / "loop",
                 "dangling symlink": tmp / "dangling", "3 MB": tmp / "huge.yaml", "binary": tmp / "binary.yaml",
                 "empty": tmp / "empty.yaml", "a list": tmp / "list.yaml", "/dev/zero": "/dev/zero",
                 "/dev/null": "/dev/null", "a 5000-character name": "x" * 5000}
    out = str(tmp / "o")
    for name, path in scenarios.items():
        for command in ("run", "diagram"):
            yield "path", f"{command}: scenario file is {name}", [command, str(path), "--out",
                                                                   out if command == "run" else f"{out}.svg"]
    outs = {"a file": tmp / "a_file", "a dangling symlink": tmp / "dangling", "a symlink loop": tmp / "loop",
            "a FIFO": tmp / "fifo", "with a newline": f"{tmp}/a\nb", "empty": "", "blank": "   ",
            "under a file": tmp / "a_file" / "sub", "/proc": "/proc/ts_drake", "a 5000-character name": "y" * 5000}
    for name, path in outs.items():
        yield "path", f"run: --out is {name}", ["run", "diagrams/po_short.yaml", "--out", str(path)]
        yield "path", f"bench: --out is {name}", ["bench", "--methods", "po", "--templates", "SS", "--trials", "1",
                                                  "--out", str(path)]
    worlds = {"a folder": tmp / "folder", "a FIFO named .sdf": tmp / "fifo", "including itself": tmp / "w_loop.sdf",
              "malformed XML": tmp / "w_bad.sdf", "empty": tmp / "w_empty.sdf", "missing": tmp / "none.sdf",
              "a symlink loop": tmp / "loop"}
    for name, path in worlds.items():
        yield "path", f"run: world is {name}", ["run", "--scenario-text", f"{{method: po, world: '{path}'}}",
                                                "--out", out]
    yield "path", "diagram: --out x.txt", ["diagram", "diagrams/po_short.yaml", "--out", str(tmp / "x.txt")]
    yield "path", "diagram: --out in a missing folder", ["diagram", "diagrams/po_short.yaml", "--out",
                                                         str(tmp / "none" / "x.svg")]


def option_probes(tmp):
    """(kind, name, args) of bench and bench-perf options against each other."""
    out = str(Path(tmp) / "b")
    po = ["--methods", "po", "--templates", "SS", "--trials", "1", "--out", out]
    combos = {
        "--report-only --suite long": ["--report-only", "--suite", "long", "--out", out],
        "--report-only --jobs 4": ["--report-only", "--jobs", "4", "--out", out],
        "--report-only --executor ray": ["--report-only", "--executor", "ray", "--out", out],
        "--report-only --scenario-text": ["--report-only", "--scenario-text", "{}", "--out", out],
        "--report-only on no folder": ["--report-only", "--out", out],
        "--resume on no folder": [*po, "--resume"],
        "--first-trial 5 --trials 5": ["--methods", "po", "--trials", "5", "--first-trial", "5", "--out", out],
        "--first-trial -1": ["--methods", "po", "--first-trial", "-1", "--out", out],
        "--jobs 0": [*po, "--jobs", "0"],
        "--jobs -3": [*po, "--jobs", "-3"],
        "--trials -1": ["--methods", "po", "--trials", "-1", "--out", out],
        "--trials 1e3": ["--methods", "po", "--trials", "1e3", "--out", out],
        "--ray-address without ray": [*po, "--ray-address", "127.0.0.1:1"],
        "--executor ray --ray-address nonsense": [*po, "--executor", "ray", "--ray-address", "::::"],
        "--conditions with --suite short": [*po, "--conditions", "blackout"],
        "--conditions unknown": ["--suite", "disturbances", "--methods", "slam", "--conditions", "fog", "--out", out],
        "--methods unknown": ["--methods", "po", "nope", "--out", out],
        "--methods twice": ["--methods", "ts", "ts", "--out", out],
        "--templates of another suite": ["--methods", "po", "--templates", "LRU", "--out", out],
        "--templates twice": ["--methods", "po", "--templates", "SS", "SS", "--out", out],
        "--scenario-text sets method": [*po, "--scenario-text", "{method: ts}"],
        "--scenario-text sets the seed": [*po, "--scenario-text", "{random_seed: 3}"],
        "--scenario-text not a mapping": [*po, "--scenario-text", "[1, 2]"],
        "--scenario-text bad value": [*po, "--scenario-text", "{camera: {rate_hz: -4}}"],
        "--suite ablation --methods po": ["--suite", "ablation", "--methods", "po", "--trials", "1", "--out", out],
        "--suite unknown": ["--suite", "fast", "--out", out],
    }
    for name, args in combos.items():
        yield "option", f"bench {name}", ["bench", *args]
    perf = {"--law-repeats 0": ["--law-repeats", "0"], "--law-repeats -5": ["--law-repeats", "-5"],
            "--main a folder": ["--main", str(tmp)], "--main po (no SLAM)": ["--main", "diagrams/po_short.yaml"],
            "--bench-dir missing": ["--bench-dir", str(Path(tmp) / "none")],
            "--scenario-text bad": ["--scenario-text", "{camera: {width: 3}}"]}
    for name, args in perf.items():
        yield "option", f"bench-perf {name}", ["bench-perf", "--skip-long", *args, "--out", str(Path(tmp) / "p")]
    run = {"--seed -1": ["--seed", "-1"], "--seed 2**40": ["--seed", str(2 ** 40)], "--seed abc": ["--seed", "abc"],
           "two scenario files": ["diagrams/po_short.yaml", "diagrams/po_short.yaml"],
           "--scenario-text empty mapping": ["diagrams/po_short.yaml", "--scenario-text", "{}"],
           "no such option": ["--fast"]}
    for name, args in run.items():
        yield "option", f"run {name}", ["run", *args, "--out", str(Path(tmp) / "r")]


def signal_probes(tmp):
    """(kind, name, args, (delay, signal)) of signals while run and bench load, simulate and write."""
    slow = ("{method: po, trajectory: {name: LRU}, camera: {enabled: 'on', width: 160, height: 120}, "
            "outputs: {replay: false, plots: false, mcap: false}}")
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        for stage, delay in (("loading", 0.5), ("simulating", 6.0)):
            yield "signal", f"run: {sig.name} while {stage}", ["run", "--quiet", "--scenario-text", slow, "--out",
                                                              str(Path(tmp) / f"s-{sig.name}-{stage}")], (delay, sig)
        yield "signal", f"bench: {sig.name} while trials run", [
            "bench", "--methods", "po", "--templates", "SS", "SWT", "--trials", "2", "--jobs", "1", "--out",
            str(Path(tmp) / f"sb-{sig.name}")], (4.0, sig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="out/hostile_battery")
    parser.add_argument("--skip-cli", action="store_true", help="only the in-process numeric probes")
    parser.add_argument("--run-accepted", type=int, default=0, help="run this many accepted numeric probes")
    args = parser.parse_args()
    from tqdm import tqdm

    results = []
    numeric = list(numeric_probes())
    for kind, name, text in tqdm(numeric, desc="numbers", unit="probe"):
        results.append((kind, name, *classify_in_process(text)))
    accepted = [(n, t) for (k, n, t), r in zip(numeric, results) if r[2] == "ran" and not n.startswith("po")]
    step = max(1, len(accepted) // max(args.run_accepted, 1))
    small = Path(tempfile.mkdtemp(prefix="battery-run-")) / "small.yaml"  # the probe's text is layered over it
    small.write_text(f"{{trajectory: {{name: SS}}, {SMALL}}}\n")
    for name, text in tqdm(accepted[::step][:args.run_accepted], desc="accepted, run", unit="run"):
        results.append(("accepted, run", name, *cli(["run", "--quiet", str(small), "--scenario-text", text, "--out",
                                                      tempfile.mkdtemp(prefix="battery-run-")], timeout=300)))
    if not args.skip_cli:
        with tempfile.TemporaryDirectory(prefix="battery-") as tmp:
            probes = [(*p, None) for p in (*path_probes(tmp), *option_probes(tmp))] + list(signal_probes(tmp))
            for kind, name, cli_args, signal_after in tqdm(probes, desc="commands", unit="probe"):
                results.append((kind, name, *cli(cli_args, signal_after=signal_after)))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "probes.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["kind", "probe", "outcome", "detail"])
        writer.writerows(results)
    counts = Counter((kind, outcome) for kind, _, outcome, _ in results)
    kinds = list(dict.fromkeys(kind for kind, *_ in results))
    outcomes = [o for o in (*GOOD, "traceback", "hang", "crash", "other") if any(c[1] == o for c in counts)]
    lines = ["| probes | " + " | ".join(outcomes) + " | total |", "|---" * (len(outcomes) + 2) + "|"]
    for kind in kinds:
        row = [counts[(kind, o)] for o in outcomes]
        lines.append(f"| {kind} | " + " | ".join(map(str, row)) + f" | {sum(row)} |")
    total = [sum(counts[(k, o)] for k in kinds) for o in outcomes]
    lines.append("| all | " + " | ".join(map(str, total)) + f" | {sum(total)} |")
    bad = [r for r in results if r[2] not in GOOD]
    text = "\n".join(["# Hostile battery", "", f"`scripts/hostile_battery.py`, {time.strftime('%Y-%m-%d')}", "",
                      *lines, "", f"Defects: {len(bad)}", *[f"- {k}: {n}: {o} ({d})" for k, n, o, d in bad], ""])
    (out / "battery.md").write_text(text)
    print(text)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
