"""One loader for every goslam config: TOML tables onto trees of frozen dataclasses.

A config is a frozen dataclass whose fields have defaults; a field typed as another such dataclass is a sub-table.
`merge_table(config, table, source=...)` returns a copy of `config` with the table's keys applied, checking each value
against the field's annotation (bool, int, float, str, `X | None`, `tuple[T, ...]`, `Literal[...]`, nested
dataclasses). A dataclass may check its own invariants in `__post_init__` by raising ValueError; the loader turns that,
like an unknown key or a value of the wrong type, into a `ConfigError` that names the file, the table and the key.
"""
from __future__ import annotations

import dataclasses
import tomllib
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

from ._errors import GoslamError, UserInputError

T = TypeVar("T")


class ConfigError(GoslamError, UserInputError):
    """A config file, table, key or value that cannot be used; the message names where it is."""

    def __init__(self, where: str, problem: str) -> None:
        self.where = where
        self.problem = problem
        super().__init__(f"config {where}: {problem}")


def read_toml(path: str | Path) -> dict:
    """The TOML file as a dict; a missing or malformed file is a ConfigError naming it."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(str(path), "file not found") from None
    except IsADirectoryError:
        raise ConfigError(str(path), "is a directory, not a TOML file") from None
    except OSError as exc:
        raise ConfigError(str(path), f"cannot read ({exc.strerror or exc})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(str(path), f"not valid TOML ({exc})") from None


def _where(source: str, table: str, key: str | None = None) -> str:
    inner = f"[{table}]" if table else ""
    if key is not None:
        inner = f"{inner} {key}" if inner else key
    return f"{source}: {inner}" if inner else source


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", None) or str(tp).replace("typing.", "")


def _coerce(value: Any, tp: Any, where: str) -> Any:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        problems = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where)
            except ConfigError as exc:
                problems.append(exc.problem)
        raise ConfigError(where, problems[0] if len(problems) == 1 else f"expected one of "
                          f"{', '.join(_type_name(a) for a in args if a is not type(None))}, got {value!r}")
    if origin is typing.Literal:
        choices = typing.get_args(tp)
        if value not in choices or isinstance(value, bool) != isinstance(choices[0], bool):
            raise ConfigError(where, f"expected one of {', '.join(map(repr, choices))}, got {value!r}")
        return value
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(where, f"expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(where, f"expected a list of {len(args)} values, got {len(value)}")
        return tuple(_coerce(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(args, value)))
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(where, f"expected true/false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(where, f"expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(where, f"expected a number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(where, f"expected a string, got {value!r}")
        return value
    if tp is Any:
        return value
    raise TypeError(f"{where}: config fields of type {_type_name(tp)} are not supported by the loader")


def merge_table(config: T, table: Mapping[str, Any], *, source: str, table_name: str = "") -> T:
    """A copy of the frozen dataclass `config` with `table` (one TOML table, sub-tables nested) applied over it."""
    if not isinstance(table, Mapping):
        raise ConfigError(_where(source, table_name), "must be a table")
    hints = typing.get_type_hints(type(config))
    known = {f.name: f for f in dataclasses.fields(config) if f.init}
    updates: dict[str, Any] = {}
    for key, value in table.items():
        if key not in known:
            raise ConfigError(_where(source, table_name, key), f"unknown key (known: {', '.join(known)})")
        tp = hints[key]
        current = getattr(config, key)
        if dataclasses.is_dataclass(current) and not isinstance(current, type):
            sub = f"{table_name}.{key}" if table_name else key
            updates[key] = merge_table(current, value, source=source, table_name=sub)
        else:
            updates[key] = _coerce(value, tp, _where(source, table_name, key))
    if not updates:
        return config
    try:
        return dataclasses.replace(config, **updates)
    except (ValueError, UserInputError) as exc:   # the dataclass's own __post_init__ check
        raise ConfigError(_where(source, table_name), str(exc)) from None


def to_table(config: Any) -> dict:
    """The config as plain TOML/JSON-able data (tuples become lists), the inverse of `merge_table` on defaults."""
    def plain(v: Any) -> Any:
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, (tuple, list)):
            return [plain(x) for x in v]
        if isinstance(v, Path):
            return str(v)
        return v

    return plain(config)


def check_non_negative(config: Any, *, signed: tuple[str, ...] = ()) -> None:
    """`__post_init__` helper: every int / float field except `signed` ones must be >= 0 (ValueError names it)."""
    for f in dataclasses.fields(config):
        v = getattr(config, f.name)
        if f.name in signed or isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if v < 0:
            raise ValueError(f"{f.name} must be >= 0, got {v}")


def check_at_least(config: Any, minimum: float, *names: str) -> None:
    """`__post_init__` helper: the named fields must be >= minimum."""
    for name in names:
        v = getattr(config, name)
        if v < minimum:
            raise ValueError(f"{name} must be >= {minimum:g}, got {v}")
