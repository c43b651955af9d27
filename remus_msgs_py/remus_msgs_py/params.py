"""Build frozen parameter dataclasses from YAML mappings, with errors a user can act on.

Every package describes its parameters as a frozen dataclass whose fields carry SI units in
their docstrings. YAML files, scenario overrides and ROS parameters all arrive as plain
mappings; :func:`build` checks them against the dataclass and names the file and the dotted
field path in every error, so ``scenario.yaml: autopilot.look_ahead: expected a finite number,
got 'nine'`` is what a user sees instead of a traceback.

Only the types used by remus-sim are supported: ``float``, ``int``, ``bool``, ``str``,
``Literal[...]``, ``X | None``, fixed and variable tuples and nested dataclasses.
"""
from __future__ import annotations

import dataclasses
import math
import types
import typing
from pathlib import Path
from typing import Any, Iterable, Mapping, TypeVar

import yaml

__all__ = ['ConfigError', 'build', 'dump_yaml', 'load_yaml', 'merge', 'parse_yaml', 'to_mapping']

T = TypeVar('T')


class ConfigError(ValueError):
    """A parameter file or mapping does not match what a dataclass expects.

    The message always starts with ``<source>: <field>:`` so it can be printed as one line.
    """

    def __init__(self, source: str, field: str, problem: str) -> None:
        self.source = source
        self.field = field
        self.problem = problem
        where = f'{source}: {field}: ' if field else f'{source}: '
        super().__init__(where + problem)


_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
"""libyaml's parser under pyyaml's safe constructor where pyyaml has it (its wheels do): the
same objects as ``yaml.safe_load`` at 5-10x the speed. Reading a run's scenario and vehicle
files took 0.04-0.05 s of every ``remus-sim run``'s start in pure Python, and parsing every
topic's offered QoS most of the recorder's 0.08-0.09 s bag close at its end."""


def parse_yaml(text: str) -> Any:
    """``yaml.safe_load(text)``, with libyaml's parser where there is one."""
    return yaml.load(text, Loader=_LOADER)  # noqa: S506 - a safe loader


_DUMPER = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)


def dump_yaml(data: Any, *, sort_keys: bool = True, **options: Any) -> str:
    """``yaml.safe_dump(data, ...)``, emitted by libyaml where there is one: pyyaml's own
    representer makes every scalar's text, so the files read back the same, and the layout is
    the same too for every file the suite writes (checked on the run folders' files)."""
    return str(yaml.dump(data, Dumper=_DUMPER, sort_keys=sort_keys, **options))


def load_yaml(path: Path | str) -> dict[str, Any]:
    """Read a YAML mapping from ``path``; raise :class:`ConfigError` naming the file otherwise."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise ConfigError(str(path), '', f'cannot read file ({exc.strerror})') from None
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        at = f' at line {mark.line + 1}' if mark is not None else ''
        raise ConfigError(str(path), '', f'not valid YAML{at}') from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(str(path), '', f'expected a mapping at top level, got {type(data).__name__}')
    return data


def merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """Return ``base`` updated by ``override``, recursing into nested mappings."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = value
    return out


def build(cls: type[T], data: Mapping[str, Any], source: str, prefix: str = '', *,
          also: Iterable[str] = ()) -> T:
    """Construct dataclass ``cls`` from ``data``, checking every field.

    Unknown keys, missing fields without a default, wrong types and non-finite numbers raise
    :class:`ConfigError` naming ``source`` and the dotted field path under ``prefix``. ``also``
    names keys of the same mapping that the caller handles itself: an unknown key's message
    lists them too.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(source, prefix, f'expected a mapping, got {_describe(data)}')
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]
    for key in data:
        if key not in fields:
            known = ', '.join(sorted({*fields, *also}))
            raise ConfigError(source, _join(prefix, str(key)), f'unknown key (expected one of: {known})')
    values: dict[str, Any] = {}
    for name, field in fields.items():
        path = _join(prefix, name)
        if name in data:
            values[name] = _convert(hints[name], data[name], source, path)
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(source, path, f'missing (expected {_type_name(hints[name])})')
    try:
        return cls(**values)
    except ValueError as exc:  # __post_init__ range checks
        raise ConfigError(source, prefix or cls.__name__, str(exc)) from None


def to_mapping(obj: Any) -> Any:
    """Turn a parameter dataclass back into plain YAML-ready data (tuples become lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_mapping(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [to_mapping(v) for v in obj]
    return obj


def _convert(hint: Any, value: Any, source: str, path: str) -> Any:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType) and type(None) in typing.get_args(hint):
        if value is None:
            return None
        (inner,) = [a for a in typing.get_args(hint) if a is not type(None)]
        return _convert(inner, value, source, path)
    if dataclasses.is_dataclass(hint):
        return build(typing.cast(type, hint), value, source, path)
    if origin is tuple:
        return _convert_tuple(hint, value, source, path)
    if origin is typing.Literal:
        allowed = typing.get_args(hint)
        if isinstance(value, bool) and ('off', 'on')[value] in allowed:
            return ('off', 'on')[value]  # YAML 1.1 (PyYAML, ROS parameters) reads off/on as bools
        if value not in allowed:
            choices = ', '.join(repr(a) for a in allowed)
            raise ConfigError(source, path, f'expected one of {choices}, got {_describe(value)}')
        return value
    if hint is float:
        return _finite(value, source, path)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(source, path, f'expected an integer, got {_describe(value)}')
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(source, path, f'expected true or false, got {_describe(value)}')
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(source, path, f'expected a string, got {_describe(value)}')
        return value
    raise TypeError(f'params.build does not support field type {hint!r} ({path})')


def _convert_tuple(hint: Any, value: Any, source: str, path: str) -> tuple[Any, ...]:
    args = typing.get_args(hint)
    if not isinstance(value, (list, tuple)):
        raise ConfigError(source, path, f'expected a list, got {_describe(value)}')
    if len(args) == 2 and args[1] is Ellipsis:
        return tuple(_convert(args[0], v, source, f'{path}[{i}]') for i, v in enumerate(value))
    if len(value) != len(args):
        raise ConfigError(source, path, f'expected a list of {len(args)} values, got {len(value)}')
    return tuple(_convert(a, v, source, f'{path}[{i}]') for i, (a, v) in enumerate(zip(args, value)))


def _finite(value: Any, source: str, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(source, path, f'expected a finite number, got {_describe(value)}')
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(source, path, f'expected a finite number, got {value}')
    return number


def _describe(value: Any) -> str:
    if value is None:
        return 'nothing (null)'
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + '...'
    return f'{type(value).__name__} {text}'


def _type_name(hint: Any) -> str:
    if dataclasses.is_dataclass(hint):
        return 'a mapping'
    if typing.get_origin(hint) is tuple:
        return 'a list'
    return {float: 'a number', int: 'an integer', bool: 'true or false', str: 'a string'}.get(hint, str(hint))


def _join(prefix: str, name: str) -> str:
    return f'{prefix}.{name}' if prefix else name
