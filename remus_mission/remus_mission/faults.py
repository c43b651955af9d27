"""Fault specs (issue 13): the scenario's ``faults:`` list and ``--fault SPEC``, parsed once.

A spec is ``TARGET:KIND=ARGS``:

* ``sonar:blackout=T0:T1`` no contacts from any ping with T0 <= t < T1 [s, simulated];
* ``sonar:dropout=P`` each ping lost with probability P (seeded: :mod:`remus_sonar.faults`);
* ``rudder:stuck=T`` from t >= T [s] the fin holds the angle it had then;
* ``rudder:offset=DEG`` a bias [deg] added to the applied rudder;
* ``rudder:delay=S`` the applied rudder is the command answered S [s] earlier (whole steps).

Several blackouts add up; any other kind given twice is an error. The laws live where they
act: :mod:`remus_sonar.faults` (which pings are lost) and :mod:`remus_dynamics.faults` (command
to fin angle); this module only turns strings into their parameter blocks. Every fault is off
by default; a scenario without ``faults`` resolves and runs exactly as before.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

from remus_dynamics.faults import RudderFaults
from remus_msgs_py.params import ConfigError
from remus_sonar.faults import SonarFaults

__all__ = ['GRAMMAR', 'Faults', 'parse_fault', 'parse_fault_args', 'parse_faults']

GRAMMAR = ('TARGET:KIND=ARGS, one of sonar:blackout=T0:T1, sonar:dropout=P, rudder:stuck=T, '
           'rudder:offset=DEG, rudder:delay=S')
_ARITY = {('sonar', 'blackout'): 2, ('sonar', 'dropout'): 1, ('rudder', 'stuck'): 1,
          ('rudder', 'offset'): 1, ('rudder', 'delay'): 1}


@dataclass(frozen=True)
class Faults:
    """A run's faults: the ``specs`` as written and the parameter blocks they give."""

    specs: tuple[str, ...] = ()
    sonar: SonarFaults = field(default_factory=SonarFaults)
    rudder: RudderFaults = field(default_factory=RudderFaults)

    @property
    def enabled(self) -> bool:
        return bool(self.specs)


def parse_fault(spec: str) -> tuple[str, str, tuple[float, ...]]:
    """``(target, kind, args)`` of one spec; ValueError saying what is wrong."""
    if not isinstance(spec, str):
        raise ValueError(f'expected a string, got {type(spec).__name__} {spec!r}')
    head, eq, raw = spec.strip().partition('=')
    target, colon, kind = head.partition(':')
    key = (target.strip(), kind.strip())
    if not eq or not colon or key not in _ARITY:
        raise ValueError(f'unknown fault {spec!r}')
    parts = raw.split(':')
    if len(parts) != _ARITY[key]:
        raise ValueError(f'{key[0]}:{key[1]} takes {_ARITY[key]} number(s), got {raw!r}')
    try:
        args = tuple(float(p) for p in parts)
    except ValueError:
        raise ValueError(f'expected numbers after =, got {raw!r}') from None
    if not all(math.isfinite(a) for a in args):
        raise ValueError(f'expected finite numbers, got {raw!r}')
    _check(key, args)
    return key[0], key[1], args


def _check(key: tuple[str, str], args: tuple[float, ...]) -> None:
    if key == ('sonar', 'blackout') and not 0.0 <= args[0] < args[1]:
        raise ValueError(f'blackout needs 0 <= T0 < T1 [s], got {args[0]:g}:{args[1]:g}')
    if key == ('sonar', 'dropout') and not 0.0 <= args[0] <= 1.0:
        raise ValueError(f'dropout needs a probability 0..1, got {args[0]:g}')
    if key in (('rudder', 'stuck'), ('rudder', 'delay')) and args[0] < 0.0:
        raise ValueError(f'{key[1]} needs a time >= 0 s, got {args[0]:g}')


def parse_faults(specs: Sequence[str], source: str, where: str = 'faults') -> Faults:
    """The :class:`Faults` of ``specs``; one :class:`ConfigError` naming ``source`` and
    ``where[i]`` (the first bad spec) with the expected grammar."""
    blackout: list[float] = []
    one: dict[tuple[str, str], float] = {}
    if not isinstance(specs, (list, tuple)):
        raise ConfigError(source, where, f'expected a list of fault specs ({GRAMMAR}), got '
                          f'{type(specs).__name__}')
    for i, spec in enumerate(specs):
        try:
            target, kind, args = parse_fault(spec)
            if (target, kind) in one:
                raise ValueError(f'{target}:{kind} given twice')
        except ValueError as exc:
            raise ConfigError(source, f'{where}[{i}]', f'{exc}; expected {GRAMMAR}') from None
        if kind == 'blackout':
            blackout += args
        else:
            one[(target, kind)] = args[0]
    sonar = SonarFaults(tuple(blackout), one.get(('sonar', 'dropout'), 0.0))
    rudder = RudderFaults(one.get(('rudder', 'stuck'), -1.0), one.get(('rudder', 'offset'), 0.0),
                          one.get(('rudder', 'delay'), 0.0))
    return Faults(tuple(str(s) for s in specs), sonar, rudder)


def parse_fault_args(specs: Sequence[str]) -> list[str]:
    """``--fault SPEC`` values checked (ConfigError naming ``--fault`` and the bad one) and
    returned as given, for merging after the scenario's own ``faults``."""
    for spec in specs:
        try:
            parse_fault(spec)
        except ValueError as exc:
            raise ConfigError(f'--fault {spec}', '', f'{exc}; expected {GRAMMAR}') from None
    return list(specs)
