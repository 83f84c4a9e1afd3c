"""Strict loading of frozen dataclasses from YAML.

Every config in tlsim is a frozen dataclass. :func:`from_dict` builds one from
plain YAML data and refuses anything it does not understand: an unknown key, a
missing required key or a value of the wrong type is a :class:`ConfigError`
that names the key path and the file.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import os
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml

from tlsim.errors import ConfigError

T = TypeVar("T")


def load_yaml(path: str | os.PathLike) -> Any:
    """Read a YAML file with ``yaml.safe_load``; syntax errors name the file and line."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found", "check the path") from None
    except OSError as err:
        raise ConfigError(f"{path}: cannot read ({err.strerror})", "check the file's permissions") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1} column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{path}:{where}: malformed YAML ({problem})", "fix the YAML syntax there") from None


def from_dict(cls: type[T], data: Any, source: str = "<config>", path: str = "") -> T:
    """Build dataclass ``cls`` from ``data`` strictly.

    Args:
        cls: a dataclass type; nested dataclasses, lists, tuples, Optionals,
            Literals and enums in its fields are converted recursively.
        data: the mapping read from YAML (``None`` is taken as an empty mapping).
        source: the file name used in error messages.
        path: the key path of ``data`` inside the file (for nested calls).
    """
    return _convert(cls, data, source, path)


def _where(source: str, path: str) -> str:
    return f"{source}: {path}" if path else source


def _convert(tp: Any, value: Any, source: str, path: str) -> Any:
    origin = typing.get_origin(tp)
    if tp is Any:
        return value
    if dataclasses.is_dataclass(tp):
        return _convert_dataclass(tp, value, source, path)
    if origin in (typing.Union, types.UnionType):
        return _convert_union(tp, value, source, path)
    if origin is typing.Literal:
        args = typing.get_args(tp)
        if value not in args:
            raise ConfigError(
                f"{_where(source, path)}: {value!r} is not one of {', '.join(map(repr, args))}",
                "use one of the listed values",
            )
        return value
    if origin in (list, tuple):
        return _convert_sequence(tp, value, source, path)
    if origin is dict:
        return _convert_mapping(tp, value, source, path)
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return _convert_enum(tp, value, source, path)
    if tp in (bool, float, int, str):
        return _convert_scalar(tp, value, source, path)
    raise TypeError(f"unsupported config type {tp!r} at {path}")  # programming error, not user input


def _convert_union(tp: Any, value: Any, source: str, path: str) -> Any:
    """The first member type ``value`` converts to; ``None`` only where the union allows it."""
    args = typing.get_args(tp)
    if value is None and type(None) in args:
        return None
    errors = []
    for arg in args:
        if arg is type(None):
            continue
        try:
            return _convert(arg, value, source, path)
        except ConfigError as err:
            errors.append(err)
    # one candidate type: its own, more specific message; several: a summary naming the union
    raise (
        errors[0]
        if len(errors) == 1
        else ConfigError(
            f"{_where(source, path)}: value {value!r} matches none of {_type_name(tp)}",
            "use a value of one of those types",
        )
    )


def _convert_sequence(tp: Any, value: Any, source: str, path: str) -> Any:
    """A ``list[X]``, ``tuple[X, ...]`` or fixed-length ``tuple[X, Y]`` from a YAML list."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"{_where(source, path)}: expected a list, got {type(value).__name__}", "write a YAML list")
    if origin is tuple and args and args[-1] is not Ellipsis:
        if len(value) != len(args):
            raise ConfigError(
                f"{_where(source, path)}: expected {len(args)} values, got {len(value)}",
                f"write a list of {len(args)} values",
            )
        return tuple(_convert(a, v, source, f"{path}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    item = args[0] if args else Any
    items = [_convert(item, v, source, f"{path}[{i}]") for i, v in enumerate(value)]
    return tuple(items) if origin is tuple else items


def _convert_mapping(tp: Any, value: Any, source: str, path: str) -> dict:
    if not isinstance(value, dict):
        raise ConfigError(
            f"{_where(source, path)}: expected a mapping, got {type(value).__name__}", "write a YAML mapping"
        )
    args = typing.get_args(tp)
    kt, vt = args if args else (Any, Any)
    return {_convert(kt, k, source, path): _convert(vt, v, source, f"{path}.{k}") for k, v in value.items()}


def _convert_enum(tp: type[enum.Enum], value: Any, source: str, path: str) -> enum.Enum:
    """An enum member by its name in any case (YAML writes ``red``), or else by its value."""
    try:
        return tp[value.upper()] if isinstance(value, str) else tp(value)
    except (KeyError, ValueError):
        names = ", ".join(m.name.lower() for m in tp)
        raise ConfigError(
            f"{_where(source, path)}: {value!r} is not one of {names}", "use one of the listed values"
        ) from None


def _convert_scalar(tp: type, value: Any, source: str, path: str) -> Any:
    """A bool, float, int or str, without YAML's silent coercions (``true`` is no number, ``1`` no bool)."""
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{_where(source, path)}: expected true/false, got {value!r}", "write true or false")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{_where(source, path)}: expected a number, got {value!r}", "write a number")
        value = float(value)
        if value != value:
            raise ConfigError(f"{_where(source, path)}: NaN is not allowed", "write a finite number")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{_where(source, path)}: expected an integer, got {value!r}", "write an integer")
        return value
    if not isinstance(value, str):
        raise ConfigError(f"{_where(source, path)}: expected a string, got {value!r}", "write a string")
    return value


def _convert_dataclass(cls: Any, value: Any, source: str, path: str) -> Any:
    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise ConfigError(
            f"{_where(source, path)}: expected a mapping, got {type(value).__name__}",
            "write the section as a YAML mapping",
        )
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = [k for k in value if k not in fields]
    if unknown:
        key = unknown[0]
        full = f"{path}.{key}" if path else str(key)
        close = _closest(str(key), list(fields))
        hint = f"did you mean '{close}'? " if close else ""
        raise ConfigError(
            f"{source}: unknown key '{full}'",
            f"{hint}valid keys here are: {', '.join(fields)}",
        )
    kwargs = {}
    for name, field in fields.items():
        sub = f"{path}.{name}" if path else name
        if name in value:
            kwargs[name] = _convert(hints[name], value[name], source, sub)
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(f"{source}: missing required key '{sub}'", f"add '{name}:' to the file")
    try:
        return cls(**kwargs)
    except (ValueError, ConfigError) as err:
        if isinstance(err, ConfigError):
            raise
        raise ConfigError(f"{_where(source, path)}: {err}", "correct that value") from None


def _closest(key: str, options: list[str]) -> str | None:
    match = difflib.get_close_matches(key, options, n=1, cutoff=0.6)
    return match[0] if match else None


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def to_dict(obj: Any) -> Any:
    """Convert a (nested) dataclass back to plain data, the inverse of :func:`from_dict`."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    if isinstance(obj, enum.Enum):
        return obj.name.lower()
    return obj
