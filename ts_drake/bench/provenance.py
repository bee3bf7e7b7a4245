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


def _cpuinfo(field):
    return next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith(field))


def vector_isa(flags):
    """The widest x86 vector extension among /proc/cpuinfo's `flags` (a set), for naming the processor."""
    for flag, name in (("avx512f", "AVX-512"), ("avx2", "AVX2"), ("avx", "AVX"), ("sse4_2", "SSE4.2")):
        if flag in flags:
            return name
    return None


def cpu_model():
    """The processor's model name (/proc/cpuinfo) with its widest vector extension, e.g. 'AMD EPYC, AVX-512',
    or what `platform` knows where there is no /proc/cpuinfo. Virtual machines often give only the vendor's
    brand ('AMD EPYC'), the same for hosts whose renders differ (docs/performance.md: the fingerprint)."""
    try:
        name = _cpuinfo("model name")
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()
    try:
        isa = vector_isa(set(_cpuinfo("flags").split()))
    except StopIteration:
        isa = None
    return f"{name}, {isa}" if isa else name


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
