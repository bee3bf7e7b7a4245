"""The docs against their data: every number of the protocol's tables in the README and docs/results.md is the
one its results.csv gives, through the bench's own report code (test_package checks that every link resolves)."""

import re
from pathlib import Path

import numpy as np
import pytest

from ts_drake.bench import report
from ts_drake.bench.rows import suites_of
from ts_drake.bench.store import read_csv

ROOT = Path(__file__).resolve().parents[1]
PROTOCOL = ROOT / "docs" / "results" / "protocol"
RESULTS_MD = ROOT / "docs" / "results.md"
README = ROOT / "README.md"
MAX_RESULTS_LINES = 400


def test_results_md_says_the_current_results_in_at_most_400_lines():
    assert len(RESULTS_MD.read_text().splitlines()) <= MAX_RESULTS_LINES


@pytest.fixture(scope="module")
def protocol_rows():
    return read_csv(PROTOCOL / "results.csv")


def test_results_md_holds_the_protocols_tables_as_its_csv_gives_them(protocol_rows):
    """The per-template and per-method tables, line for line as the bench's report makes them now."""
    text = RESULTS_MD.read_text()
    for suite, templates in suites_of(protocol_rows).items():
        for table in (report.tracking_table(protocol_rows, suite, templates),
                      report.methods_table(protocol_rows, suite, templates)):
            assert "\n".join(table) in text, f"results.md lacks the {suite} table that begins {table[0][:60]}"


def table_rows(text, first_header):
    """The body rows (lists of cells) of the markdown table whose header row starts with `first_header`."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(first_header))
    header = [c.strip() for c in lines[start].strip("|").split("|")]
    body = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        body.append([c.strip() for c in line.strip("|").split("|")])
    return header, body


METHOD_LABELS = {"PO": "po", "SLAM": "slam", "TS": "ts", "TS+PO": "ts_po", "TS_PO": "ts_po", "VS+": "vs_plus",
                 "VS_PLUS": "vs_plus", "TS+ (ours only)": "ts_plus", "TS+": "ts_plus", "TS_PLUS": "ts_plus"}


def numbers(cell):
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", cell)]


def headline_cells(header, body):
    """{(suite, metric, method): cell} of a headline table; a suite cell is carried down its rows."""
    cells, suite = {}, None
    for row in body:
        suite = row[0].split()[0] if row[0] else suite
        for label, cell in zip(header[2:], row[2:]):
            cells[(suite, row[1], METHOD_LABELS[label])] = cell
    return cells


@pytest.mark.parametrize("doc", [README, RESULTS_MD], ids=["README", "results.md"])
def test_the_headline_table_has_the_numbers_of_the_protocols_csv(doc, protocol_rows):
    made = headline_cells(*table_rows("\n".join(report.headline_table(protocol_rows)), "| suite | metric"))
    written = headline_cells(*table_rows(doc.read_text(), "| suite | metric"))
    assert written.keys() <= made.keys()
    for key, cell in written.items():
        if cell:  # a blank cell stands for the VS+ failure already given in its ALE row
            assert numbers(cell) == numbers(made[key]), f"{doc.name} {key}: {cell!r}, the CSV gives {made[key]!r}"
    assert sum(bool(c) for c in written.values()) >= 30


def as_shown(value, shown):
    """Whether `value`, rounded to as many significant digits as the text `shown` has, is what `shown` says."""
    digits = shown.lower().split("e")[0].replace("-", "").replace(".", "").lstrip("0")
    return float(f"{value:.{max(len(digits), 1)}g}") == float(shown)


def stats_figures(stats_text):
    """{(suite, method): (mean, lo, hi)}, {(suite, a, b): Welch p} and {(suite, a, b): paired p} of ALE."""
    means, welch, paired = {}, {}, {}
    for suite, section in re.findall(r"^## (Short|Long) templates\n(.*?)(?=^## |\Z)", stats_text, flags=re.M | re.S):
        ale = section.split("### ALE cm", 1)[1].split("### ", 1)[0]
        for m, mean, lo, hi in re.findall(r"^\| (\w+) \| \d+ \| ([\d.]+) \| \[([\d.]+), ([\d.]+)\] \|$", ale, re.M):
            means[(suite.lower(), m)] = (float(mean), float(lo), float(hi))
        for a, b, p in re.findall(r"^\| (\w+) vs (\w+) \| [^|]+\| [^|]+\| ([^|]+) \|$", ale, re.M):
            welch[(suite.lower(), a, b)] = float(p)
        for a, b, p in re.findall(r"^\| (\w+) - (\w+) \| \d+ \| [^|]+\| [^|]+\| ([^|]+) \|$", ale, re.M):
            paired[(suite.lower(), a, b)] = float(p)
    return means, welch, paired


def test_the_confidence_interval_table_has_the_figures_of_the_protocols_stats(protocol_rows):
    """results.md's ALE intervals and p-values, against stats.md made anew from results.csv."""
    means, welch, paired = stats_figures(report.stats_md(protocol_rows, []))
    header, body = table_rows(RESULTS_MD.read_text(), "| ALE cm | mean [95 % CI]")
    versus = [METHOD_LABELS[h.split()[1]] for h in header[2:]]
    checked = 0
    for row in body:
        suite, label = row[0].split(" ", 1)
        method = METHOD_LABELS[label]
        assert numbers(row[1]) == list(means[(suite, method)]), row
        for other, cell in zip(versus, row[2:]):
            if not cell:
                continue
            pair = next(k for k in ((suite, other, method), (suite, method, other)) if k in welch)
            shown_welch, shown_paired = (s.strip() for s in cell.split(";"))
            assert as_shown(welch[pair], shown_welch) and as_shown(paired[pair], shown_paired), (
                row[0], other, cell, welch[pair], paired[pair])
            checked += 1
    assert checked >= 15


def test_the_gain_table_has_the_means_of_the_gain_sweeps_csv():
    """results.md's gain sweep: each cell the mean ALE over the templates and seeds of its (gain, slip) rows."""
    import csv

    folder = ROOT / "docs" / "results" / "gain_sweep"
    means = {}
    for column, name in ((("po", "on"), "po_results.csv"), (("ts", "on"), "ts_exact_features_results.csv")):
        with open(folder / name) as f:
            for r in csv.DictReader(f):
                means.setdefault((column[0], float(r["k"]), r["slip"]), []).append(float(r["ale_cm"]))
    header, body = table_rows(RESULTS_MD.read_text(), "| gain | PO ALE cm, slip on")
    columns = [("po", "on"), ("po", "off"), ("ts", "on"), ("ts", "off")]
    checked = 0
    for row in body:
        k = float(row[0])
        for (method, slip), cell in zip(columns, row[1:]):
            if cell:
                shown = re.search(r"\d+\.\d+", cell).group(0)
                assert f"{np.mean(means[(method, k, slip)]):.3f}" == shown, (method, k, slip, cell)
                checked += 1
    assert checked == 18


def test_the_po_ro_table_has_the_means_of_its_csv():
    """results.md's PO and RO table: each template's mean over its trials, failed ones included, and the suite
    averages as the mean of the template means."""
    rows = read_csv(ROOT / "docs" / "results" / "po_ro" / "results.csv")
    header, body = table_rows(RESULTS_MD.read_text(), "| template | PO ALE cm | RO ALE cm")
    keys = [("po", "ale_cm", 2), ("ro", "ale_cm", 2), ("po", "te_cm", 2), ("ro", "te_cm", 2), ("po", "acs", 3),
            ("ro", "acs", 3)]

    def mean(template, method, key):
        return np.mean([r[key] for r in rows if r["trajectory"] == template and r["method"] == method])

    suites = {"avg short": ("SS", "SWT", "SST", "STS", "STT"), "avg long": ("LRU", "LLU", "LST", "LZZ")}
    for row in body:
        for (method, key, digits), cell in zip(keys, row[1:]):
            templates = suites.get(row[0], (row[0],))
            made = np.mean([mean(t, method, key) for t in templates])
            assert f"{made:.{digits}f}" == cell, (row[0], method, key, cell, made)
    assert len(body) == 11


def test_the_replenishment_table_is_its_folders_report():
    """results.md's replenishment table, line for line as the suite's report makes it from its results.csv."""
    from ts_drake.bench.sweeps import replenishment_md

    rows = read_csv(ROOT / "docs" / "results" / "replenishment_exact" / "results.csv")
    made = replenishment_md(rows, [])
    table = made[made.index("| tau | horizon s |"):].strip()
    assert table in RESULTS_MD.read_text()
