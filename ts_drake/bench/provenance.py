"""Where a bench file came from: the command, the commit and the machine, in every report's header."""

import itertools
import os
import platform
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def commit():
    """The checkout's commit, with '-dirty' when it has uncommitted changes; 'unknown' outside git."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return head + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def cpu_model():
    """The processor's model name (/proc/cpuinfo), or what `platform` knows where there is none."""
    try:
        return next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def machine():
    from importlib.metadata import version

    return (f"{platform.node()}: {cpu_model()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"drake {version('drake')}")


def provenance(command_line):
    """The three header lines every report file carries."""
    return [f"command: `{command_line}`", f"commit: {commit()}", f"machine: {machine()}"]


def rewritten_provenance(command_line, run_commands, row_commits):
    """The header of a report rewritten from a folder's records (--report-only): the commands and commits
    that ran its trials (a command run several times in a row, as a long run resumed is, named once with
    its count), then what rewrote it."""
    runs = [(c, len(list(group))) for c, group in itertools.groupby(run_commands)]
    ran = "; then ".join(f"`{c}`" + (f" ({n} runs)" if n > 1 else "") for c, n in runs) or "unknown"
    return [f"command: {ran}", f"commit: {', '.join(row_commits) or 'unknown'}",
            f"report: rewritten by `{command_line}` at commit {commit()} on {machine()}"]
