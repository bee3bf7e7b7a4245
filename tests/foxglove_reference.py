"""What Foxglove Studio 1.48.0's own published code (@foxglove/studio-base, and the react-mosaic-component
it lays panels out with) says a layout may hold, read from the files kept in tests/data/foxglove_studio_base/
(README there): the panel types it registers, the fields of each config type, the values of literal unions,
and the schemas each panel reads. A small reader of TypeScript declarations, enough for those files."""

import re
from functools import cache
from pathlib import Path

DATA = Path(__file__).parent / "data" / "foxglove_studio_base"
STUDIO = DATA / "studio-base-1.48.0" / "src"
MOSAIC = DATA / "react-mosaic-component-5.3.0" / "lib"


@cache
def _sources():
    """All the kept declarations and scripts, comments removed, as one text."""
    texts = [p.read_text() for p in sorted([*STUDIO.rglob("*.ts"), *STUDIO.rglob("*.js"), *MOSAIC.rglob("*.ts")])]
    text = "\n".join(texts)
    return re.sub(r"/\*.*?\*/|//[^\n]*", "", text, flags=re.S)


def _constant(name):
    match = re.search(rf"\b{name}\s*=\s*\"([^\"]*)\"", _sources())
    if not match:
        raise KeyError(f"no string constant {name}")
    return match.group(1)


def _declaration(name):
    """The right-hand side of `type name = ...;` or the body of `interface name {...}`."""
    text = _sources()
    match = re.search(rf"\b(type|interface)\s+{name}\b(<[^=>{{]*>)?\s*(=)?", text)
    if not match:
        raise KeyError(f"no TypeScript type {name}")
    start, depth = match.end(), 0
    for i in range(start, len(text)):
        c = text[i]
        if c in "{([":
            depth += 1
        elif c in "})]":
            depth -= 1
            if depth == 0 and match.group(1) == "interface":
                return text[start:i + 1]
        elif c == ";" and depth == 0 and match.group(1) == "type":
            return text[start:i]
    raise ValueError(f"unterminated declaration of {name}")


def _members(body):
    """{field: its type's text} of the object type `{...}` `body`, its own level only."""
    inner, fields, depth, piece = body.strip()[1:-1], {}, 0, []
    for c in inner + ";":
        if c in "{([":
            depth += 1
        elif c in "})]":
            depth -= 1
        if depth == 0 and c in ";\n":
            member = "".join(piece).strip()
            piece = []
            match = re.match(r"(?:readonly\s+)?(\[\s*\w+\s*\]|[A-Za-z_$][\w$]*)\??\s*:\s*(.*)", member, re.S)
            if match:
                key = match.group(1)
                if key.startswith("["):
                    key = _constant(key.strip("[] "))
                fields[key] = match.group(2).strip().rstrip(",")
            continue
        piece.append(c)
    return fields


def fields(name):
    """{field: type text} of the TypeScript type `name`, with those of the types it intersects (A & B & {...})."""
    expression = _declaration(name).strip()
    out, depth, part = {}, 0, []
    for c in expression + "&":
        if c in "{([<":
            depth += 1
        elif c in "})]>":
            depth -= 1
        if c == "&" and depth == 0:
            term = "".join(part).strip()
            part = []
            if term.startswith("{"):
                out.update(_members(term))
            elif re.fullmatch(r"[A-Za-z_$][\w$]*(<.*>)?", term, re.S):
                out.update(fields(re.match(r"[\w$]+", term).group(0)))
            continue
        part.append(c)
    return out


def literals(type_text):
    """The string values of a literal union (`"a" | "b"`), following a type name to its declaration."""
    type_text = type_text.strip()
    if re.fullmatch(r"[A-Za-z_$][\w$]*", type_text):
        type_text = _declaration(type_text)
    return set(re.findall(r"[\"']([^\"']*)[\"']", type_text))


@cache
def panel_types():
    """The panel types Foxglove Studio 1.48.0 registers (src/panels/index.js), the Tab panel's included."""
    text = (STUDIO / "panels" / "index.js").read_text()
    return set(re.findall(r"\btype: \"([^\"]+)\"", text)) | {_constant("TAB_PANEL_TYPE")}


def string_array(name):
    """The strings of the exported array constant `name` (e.g. the schemas a panel reads)."""
    match = re.search(rf"\b{name}\s*=\s*\[(.*?)\]", _sources(), re.S)
    if not match:
        raise KeyError(f"no array {name}")
    return set(re.findall(r"\"([^\"]*)\"", match.group(1)))


def foxglove_schemas_3d():
    """{datatypes constant: its foxglove schema} that the 3D panel's renderers read (src/panels/ThreeDeeRender/
    foxglove.js)."""
    return dict(re.findall(r"addFoxgloveSchema\((\w+), \"([^\"]+)\"\)", _sources()))


def panel_title_key():
    return _constant("PANEL_TITLE_CONFIG_KEY")
