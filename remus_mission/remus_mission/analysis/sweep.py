"""Parameter sweeps for batches: ``KEY=VALUES`` specifications and their combinations.

``KEY`` is a dotted scenario field, as ``--set`` takes it (``autopilot.guidance.look_ahead``);
``VALUES`` is a YAML flow list (``[6, 9, 12]``, ``[[11, 20], [15, 40]]``) or an inclusive
numeric range ``START:STOP:STEP`` (``0.10:0.20:0.05``). Several sweeps combine as a Cartesian
product, the first sweep varying slowest. Every combination is resolved against the scenario
before any run starts, so a wrong key or value fails at once with the field named.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import yaml

__all__ = ['Sweep', 'SweepError', 'combinations', 'nested', 'parse_sweep']


class SweepError(ValueError):
    """A sweep specification that cannot be used; the message names it and says what is wrong."""


@dataclass(frozen=True)
class Sweep:
    """One swept field: dotted ``key`` and the ``values`` it takes (YAML data)."""

    key: str
    values: tuple[Any, ...]


def parse_sweep(text: str) -> Sweep:
    """Read one ``KEY=VALUES`` specification (module docstring); raises :class:`SweepError`."""
    key, sep, raw = text.partition('=')
    key = key.strip()
    if not sep or not key or not raw.strip():
        raise SweepError(f'--sweep {text!r}: expected KEY=VALUES, e.g. '
                         'autopilot.guidance.look_ahead=[6,9,12] or ...=6:12:3')
    if any(not part.isidentifier() for part in key.split('.')):
        raise SweepError(f'--sweep {text!r}: {key!r} is not a dotted field name')
    raw = raw.strip()
    if raw.startswith('['):
        try:
            values = yaml.safe_load(raw)
        except yaml.YAMLError:
            raise SweepError(f'--sweep {key}: {raw!r} is not a valid YAML list') from None
        if not isinstance(values, list):
            raise SweepError(f'--sweep {key}: expected a list, got {raw!r}')
    elif raw.count(':') == 2:
        values = _range(key, raw)
    else:
        raise SweepError(f'--sweep {key}: expected a YAML list [a, b, ...] or START:STOP:STEP, '
                         f'got {raw!r}')
    if not values:
        raise SweepError(f'--sweep {key}: the list of values is empty')
    return Sweep(key, tuple(values))


def _range(key: str, raw: str) -> list[float]:
    try:
        start, stop, step = (float(v) for v in raw.split(':'))
    except ValueError:
        raise SweepError(f'--sweep {key}: START:STOP:STEP must be numbers, got {raw!r}') from None
    if not all(math.isfinite(v) for v in (start, stop, step)) or step <= 0 or stop < start:
        raise SweepError(f'--sweep {key}: expected START <= STOP and STEP > 0, got {raw!r}')
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    if count > 10_000:
        raise SweepError(f'--sweep {key}: {raw!r} gives {count} values (at most 10000)')
    return [round(start + k * step, 12) for k in range(count)]


def nested(key: str, value: Any) -> dict[str, Any]:
    """``'a.b.c', v`` -> ``{'a': {'b': {'c': v}}}`` (a scenario override mapping)."""
    out: dict[str, Any] = {}
    node = out
    parts = key.split('.')
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value
    return out


def combinations(sweeps: Sequence[Sweep]) -> list[dict[str, Any]]:
    """Every combination as ``{key: value}`` (one empty combination without sweeps)."""
    keys = [s.key for s in sweeps]
    if len(set(keys)) != len(keys):
        dup = sorted({k for k in keys if keys.count(k) > 1})
        raise SweepError(f'--sweep {dup[0]}: swept twice')
    return [dict(zip(keys, combo)) for combo in itertools.product(*(s.values for s in sweeps))]


def overrides_for(combo: Mapping[str, Any]) -> dict[str, Any]:
    """The scenario override mapping of one combination."""
    from remus_msgs_py.params import merge
    out: dict[str, Any] = {}
    for key, value in combo.items():
        out = merge(out, nested(key, value))
    return out


__all__ += ['overrides_for']
