"""Reading a typed scenario file (``yaml_load_typed``) so that every mistake in it is one
line naming the file and the field, found before anything is built.

``yaml_load_typed`` reads what it can into the schema's types and is lenient where a
user needs it not to be: a string given for a list becomes the list of its letters
(``actions: take_down``), ``null`` for a list fails deep inside with a TypeError, and
its messages do not name the file. ``load_typed`` first reads the file as plain YAML and
checks every given field against the schema's annotation (a mapping of known fields; a
list, a mapping, a string, an integer, a number, a boolean where the schema has one,
nested dataclasses alike; never null), then reads it typed. Ranges and names (an action
that exists, a start time within the timeout) are the caller's: ``ScenarioError(path,
field, problem)`` says them the same way.
"""
from __future__ import annotations

import dataclasses
import math
import os
import typing

import yaml


class ScenarioError(ValueError):
    """A scenario file that cannot be used: ``FILE: FIELD: problem`` (one line)."""

    def __init__(self, path: str, field: str | None, problem: str):
        self.path, self.field, self.problem = path, field, problem
        super().__init__(f"{path}: {field}: {problem}" if field else f"{path}: {problem}")


class _Loader(yaml.SafeLoader):
    """Safe YAML that reads Drake's type tags (``!FovDegrees`` ...) as their plain data."""


def _untagged(loader, suffix, node):
    if isinstance(node, yaml.MappingNode):
        return loader.construct_mapping(node, deep=True)
    if isinstance(node, yaml.SequenceNode):
        return loader.construct_sequence(node, deep=True)
    return loader.construct_scalar(node)


_Loader.add_multi_constructor("!", _untagged)


def _unique_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            mark = key_node.start_mark
            raise ScenarioError(loader.name, str(key), f"given twice (line {mark.line + 1})")
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_Loader.construct_mapping = _unique_mapping


def _show(value) -> str:
    text = "null" if value is None else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _check(path: str, where: str, value, hint) -> None:
    """``value`` (plain YAML data) against the annotation ``hint``."""
    if value is None:
        raise ScenarioError(path, where, f"expected {_kind(hint)}, got null")
    origin = typing.get_origin(hint)
    if origin is list:
        if not isinstance(value, list):
            raise ScenarioError(path, where, f"expected a list, got {_show(value)}")
        (item,) = typing.get_args(hint) or (typing.Any,)
        for k, v in enumerate(value):
            _check(path, f"{where}[{k}]", v, item)
    elif origin is dict:
        if not isinstance(value, dict):
            raise ScenarioError(path, where, f"expected a mapping, got {_show(value)}")
        _, item = typing.get_args(hint) or (str, typing.Any)
        for k, v in value.items():
            _check(path, f"{where}.{k}", v, item)
    elif dataclasses.is_dataclass(hint):
        check_fields(path, value, hint, where)
    elif hint is bool:
        if not isinstance(value, bool):
            raise ScenarioError(path, where, f"expected true or false, got {_show(value)}")
    elif hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(path, where, f"expected an integer, got {_show(value)}")
    elif hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(path, where, f"expected a number, got {_show(value)}")
        if not math.isfinite(value):
            raise ScenarioError(path, where, f"expected a finite number, got {_show(value)}")
    elif hint is str:
        if not isinstance(value, str):
            raise ScenarioError(path, where, f"expected a string, got {_show(value)}")
    # other types (Drake's configs) are left to yaml_load_typed, whose message is kept


def _kind(hint) -> str:
    origin = typing.get_origin(hint)
    return {list: "a list", dict: "a mapping"}.get(origin) or {
        bool: "true or false", int: "an integer", float: "a number", str: "a string"}.get(
        hint, "a mapping" if dataclasses.is_dataclass(hint) else "a value")


def check_fields(path: str, data, schema, where: str = "") -> None:
    """Plain YAML ``data`` against the dataclass ``schema``: a mapping of its fields only,
    each of its annotated kind."""
    if not isinstance(data, dict):
        raise ScenarioError(path, where or None,
                            f"expected a mapping of fields, got {_show(data)}")
    hints = typing.get_type_hints(schema)
    names = [f.name for f in dataclasses.fields(schema)]
    for key, value in data.items():
        name = f"{where}.{key}" if where else str(key)
        if key not in names:
            raise ScenarioError(path, name, f"unknown field; valid: {', '.join(names)}")
        _check(path, name, value, hints[key])


def load_typed(schema, path: str, defaults=None):
    """The scenario in ``path`` as ``schema`` (a dataclass), over ``defaults``; raises
    ScenarioError (one line naming file and field) on anything but a readable file of
    known fields of the right kinds."""
    from pydrake.common.yaml import yaml_load_typed
    if not os.path.exists(path):
        raise ScenarioError(path, None, "no such file")
    if os.path.isdir(path):
        raise ScenarioError(path, None, "is a directory, not a scenario file")
    if not os.path.isfile(path):
        raise ScenarioError(path, None, "is not a regular file")
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.load(f, Loader=_Loader)  # noqa: S506 (a safe loader)
    except OSError as e:
        raise ScenarioError(path, None, f"cannot be read: {e.strerror or e}") from None
    except RecursionError:
        raise ScenarioError(path, None, "nested too deeply") from None
    except UnicodeDecodeError:
        raise ScenarioError(path, None, "not a text file (UTF-8)") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ScenarioError(path, None, f"not valid YAML: {problem}{where}") from None
    if data is None:
        raise ScenarioError(path, None, "empty: expected a mapping of fields")
    check_fields(path, data, schema)
    try:
        return yaml_load_typed(schema=schema, filename=path,
                               defaults=schema() if defaults is None else defaults)
    except Exception as e:  # what the plain check does not know (Drake's own configs)
        raise ScenarioError(path, None, " ".join(str(e).split())) from None
