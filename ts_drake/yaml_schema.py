"""Strict reading of YAML layers for a dataclass tree, before Drake's `yaml_load_typed` types them.

What yaml_load_typed reports with a C++ message (or not at all), this says in one line with the field's
whole path: text that is not UTF-8, malformed YAML (with its line and column), duplicate keys, keys that
are not fields, values of the wrong type, and what no scenario needs and a hostile file uses (aliases,
which can expand a few hundred bytes into gigabytes; nesting deeper than any field; keys that are not
names). It also lists the fields a layer sets, so that a later error about a value can say which layer
set it.
"""

import dataclasses
import datetime
import reprlib
import typing

import yaml


class SchemaError(ValueError):
    """A layer that does not fit the schema; the message is one line."""


MAX_DEPTH = 32  # nesting levels of a YAML document: the scenario tree and its lists of lists need under ten

_SHORT_REPR = reprlib.Repr()
_SHORT_REPR.maxlevel, _SHORT_REPR.maxstring, _SHORT_REPR.maxother = 3, 80, 80


def show(value, limit=60):
    """A value as an error message quotes it: repr, cut to `limit` characters (a deep or long value is cut
    while it is written, not after)."""
    text = _SHORT_REPR.repr(value)
    if len(text) <= limit:
        return text
    quote = text[0] if text[0] in "'\"" else ""
    return text[: limit - 3 - len(quote)] + "..." + quote


def _at(mark):
    return f"at line {mark.line + 1}, column {mark.column + 1}"


class _StrictLoader(yaml.SafeLoader):
    """A SafeLoader that refuses aliases, nesting deeper than MAX_DEPTH, keys that are not names and a key
    given twice in one mapping."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            raise SchemaError(f"a YAML alias (*{self.peek_event().anchor}) {_at(self.peek_event().start_mark)}: "
                              "a scenario does not take aliases; write the value out")
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise SchemaError(f"YAML nested deeper than {MAX_DEPTH} levels {_at(self.peek_event().start_mark)}")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise SchemaError(f"a key must be a name, got a {key_node.id} {_at(key_node.start_mark)}")
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                mark = key_node.start_mark
                raise SchemaError(f"duplicate key {show(key)} {_at(mark)}")
            seen.add(key)
        return super().construct_mapping(node, deep)


def decode(data: bytes):
    """Text of a file's bytes, which must be UTF-8."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SchemaError(f"not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start})") from None


def parse(text):
    """The YAML document of `text` (None when it holds nothing)."""
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" {_at(mark)}" if mark else ""
        raise SchemaError(f"malformed YAML{at}") from None


def is_number(value):
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    if isinstance(value, str):  # YAML 1.1 reads 1e-4 as text; Drake's parser takes it as a number
        try:
            float(value)
            return True
        except ValueError:
            return False
    return False


def _check_value(value, kind, name):
    """Raises SchemaError unless `value` can be read as a `kind` (a field's annotation)."""
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if origin is typing.Union:  # typing.Optional[X]
        if value is None:
            return
        return _check_value(value, next(a for a in args if a is not type(None)), name)
    if kind is float:
        ok, expected = is_number(value), "a number"
    elif kind is int:
        ok, expected = isinstance(value, int) and not isinstance(value, bool), "an integer"
    elif kind is bool:
        ok, expected = isinstance(value, bool), "true or false"
    elif kind is str:
        if isinstance(value, datetime.date):  # YAML reads an unquoted date as a timestamp, which Drake refuses
            raise SchemaError(f"{name}: a date or time must be quoted, e.g. '2026-12-25T09:00:00Z', got {show(value)}")
        ok, expected = isinstance(value, (str, int, float)) and not isinstance(value, bool), "a name"
    elif origin is list:
        if not isinstance(value, list):
            raise SchemaError(f"{name}: expected a list, got {show(value)}")
        for i, item in enumerate(value):
            _check_value(item, args[0], f"{name}[{i}]")
        return
    else:
        return
    if not ok:
        raise SchemaError(f"{name}: expected {expected}, got {show(value)}")


def check(data, schema, where=""):
    """Rejects a YAML mapping whose keys are not fields of the dataclass `schema`, or whose values have the
    wrong type; returns the dotted paths of the fields it sets (leaves and whole sections)."""
    if data is None:
        return set()
    if not isinstance(data, dict):
        raise SchemaError(f"{where or 'scenario'}: expected a mapping of fields, got {show(data)}")
    fields = {f.name: f for f in dataclasses.fields(schema)}
    hints = typing.get_type_hints(schema)
    paths = set()
    for key, value in data.items():
        name = f"{where}.{key}" if where else str(key)
        if key not in fields:
            raise SchemaError(f"unknown scenario field {show(name)} (accepted: {', '.join(fields)})")
        paths.add(name)
        kind = hints[key]
        if dataclasses.is_dataclass(kind):
            paths |= check(value, kind, name)
        else:
            _check_value(value, kind, name)
    return paths
