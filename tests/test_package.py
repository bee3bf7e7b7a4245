"""The package's shape: imports point one way, every LeafSystem documents its ports, ruff is clean,
and nothing refers to files outside the repository."""

import ast
import functools
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "ts_drake"


def module_name(path):
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}


def imported_modules(path):
    """The package's modules that `path` imports, at any depth (function-level imports included)."""
    package = module_name(path) if path.name == "__init__.py" else module_name(path).rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + [base]).strip(".")
            # `from package import module` imports the module; `from module import name` the module.
            names = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base for alias in node.names]
        else:
            continue
        found |= {n for n in names if n in MODULES}
    return found


def graph(key=lambda module: module):
    edges = {}
    for name, path in MODULES.items():
        for target in imported_modules(path):
            a, b = key(name), key(target)
            if a != b and not b == "ts_drake":  # the package root only names folders
                edges.setdefault(a, set()).add(b)
    return edges


def cycles(edges):
    """The strongly connected components with more than one node (Tarjan)."""
    index, low, stack, on_stack, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": {"c"}}) == []


def test_relative_and_package_imports_are_resolved():
    assert "ts_drake.noise" in imported_modules(PACKAGE / "sensors" / "frame_grabber.py")
    assert {"ts_drake.methods", "ts_drake.servo.law"} <= imported_modules(PACKAGE / "diagram.py")


def test_no_module_imports_itself_back():
    assert cycles(graph()) == []


def test_subpackages_import_each_other_one_way():
    # Each folder (slam, features, servo, bench, ...) and each top-level module is one node.
    def subpackage(module):
        return ".".join(module.split(".")[:2])

    assert cycles(graph(subpackage)) == []


def leaf_systems():
    """(module, class name, docstring) of every class that derives from a LeafSystem in the package."""
    classes = {}
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ClassDef):
                bases = [b.id if isinstance(b, ast.Name) else getattr(b, "attr", "") for b in node.bases]
                classes[node.name] = (name, bases, ast.get_docstring(node) or "")
    systems, frontier = set(), {"LeafSystem"}
    while frontier:
        frontier = {c for c, (_, bases, _) in classes.items() if set(bases) & (frontier | systems)} - systems
        systems |= frontier
    return [(classes[c][0], c, classes[c][2]) for c in sorted(systems)]


def test_every_leaf_system_documents_its_ports_as_drake_does():
    systems = leaf_systems()
    assert len(systems) >= 12
    for module, name, doc in systems:
        assert ".. pydrake_system::" in doc and f"name: {name}" in doc, f"{module}.{name}"
        assert "output_ports:" in doc, f"{module}.{name}"


def test_ruff_is_clean():
    # ruff is a pinned test dependency (pyproject.toml), configured there.
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--output-format", "concise", str(ROOT)],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-1000:]


def test_nothing_refers_to_files_outside_the_repository():
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    if not tracked:
        pytest.skip("not a git checkout")
    outside = "../" + "shared"  # spelled in two parts so that this file does not match itself
    for name in tracked:
        path = ROOT / name
        if path.suffix in (".py", ".md", ".yaml", ".toml", ".sh", ".sdf", ".txt", "") and path.is_file():
            assert outside not in path.read_text(errors="ignore"), name


def github_anchor(heading):
    """The anchor GitHub gives a Markdown heading: lower case, punctuation but '-' and '_' dropped, spaces to '-'."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


@functools.cache  # a page is linked to many times
def markdown_anchors(path):
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)  # a '#' comment in a code block is no heading
    return {github_anchor(m.group(1)) for m in re.finditer(r"^#+\s+(.*)$", text, re.M)}


def test_github_anchor_follows_githubs_rule():
    assert github_anchor("The paper's protocol: Tables I and II") == "the-papers-protocol-tables-i-and-ii"
    assert github_anchor("What the suite gives (216 trials, seeds 0-2, complete)") == \
        "what-the-suite-gives-216-trials-seeds-0-2-complete"


def test_every_relative_link_of_the_docs_resolves_to_a_file_and_heading():
    tracked = subprocess.run(["git", "ls-files", "*.md"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    if not tracked:
        pytest.skip("not a git checkout")
    broken = []
    for name in tracked:
        page = ROOT / name
        for link in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            target, _, anchor = link.partition("#")
            if "://" in link or link.startswith("mailto:"):
                continue
            path = (page.parent / target).resolve() if target else page
            if not path.exists() or (anchor and path.suffix == ".md" and anchor not in markdown_anchors(path)):
                broken.append(f"{name}: {link}")
    assert not broken, broken


TOOLS = sorted([*(ROOT / "analysis").glob("*.py"), *(ROOT / "scripts").glob("*.py")])


@pytest.mark.parametrize("tool", TOOLS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_analysis_and_script_starts_from_the_installed_package(tool):
    """`--help` exits 0: its imports resolve against the installed package, with no path set up for it."""
    text = tool.read_text()
    assert "sys.path.insert(0, str(ROOT))" not in text and "sys.path[:0]" not in text
    done = subprocess.run([sys.executable, str(tool), "--help"], capture_output=True, text=True, cwd="/",
                          timeout=120)
    assert done.returncode == 0 and "usage:" in done.stdout, done.stderr[-2000:]
