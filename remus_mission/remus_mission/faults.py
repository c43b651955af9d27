"""Fault specs (issue 13): the scenario's ``faults:`` list and ``--fault SPEC``, parsed once.

A spec is ``TARGET:KIND=ARGS``:

* ``sonar:blackout=T0:T1`` no contacts from any ping with T0 <= t < T1 [s, simulated];
* ``sonar:dropout=P`` each ping lost with probability P (seeded: :mod:`remus_sonar.faults`);
* ``rudder:stuck=T`` from t >= T [s] the fin holds the angle it had then;
* ``rudder:offset=DEG`` a bias [deg] added to the applied rudder;
* ``rudder:delay=S`` the applied rudder is the command answered S [s] earlier (whole steps);
* ``rudder:jitter=S`` each step's command is delayed by a further 0..S [s] (whole steps, seeded);
* ``state:drop=P`` each published state lost with probability P (seeded);
* ``NODE:kill=T`` SIGKILL to NODE's process at simulated time T; ``NODE:stop=T0:T1`` SIGSTOP at
  T0, SIGCONT T1 - T0 simulated seconds later (:class:`ProcessFault`; ``remus-sim run`` only).

Several blackouts and process faults add up; any other kind given twice is an error. The laws
live where they act: :mod:`remus_sonar.faults` (which pings are lost) and
:mod:`remus_dynamics.faults` (command to fin angle, lost states); this module turns strings into
their parameter blocks and holds the process faults' schedule (:func:`process_actions`), which
the launcher follows. Every fault is off by default; a scenario without ``faults`` resolves and
runs exactly as before. A ``vertical: true`` scenario takes the sonar faults only, and only it
takes ``autopilot.on_sonar_loss: slow`` (:func:`check_vertical`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal, NamedTuple, Sequence

from remus_autopilot.degraded import SonarLossPolicy, check_sonar_loss
from remus_dynamics.faults import RudderFaults
from remus_msgs_py.params import ConfigError
from remus_sonar.faults import SonarFaults

__all__ = ['GRAMMAR', 'PROCESS_TARGETS', 'Faults', 'ProcessAction', 'ProcessFault', 'ProcessState',
           'check_vertical', 'parse_fault', 'parse_fault_args', 'parse_faults', 'process_actions',
           'stop_wall']

GRAMMAR = ('TARGET:KIND=ARGS, one of sonar:blackout=T0:T1, sonar:dropout=P, rudder:stuck=T, '
           'rudder:offset=DEG, rudder:delay=S, rudder:jitter=S, state:drop=P, NODE:kill=T, '
           'NODE:stop=T0:T1 (NODE: dynamics, sonar, autopilot, mission or recorder)')
PROCESS_TARGETS = ('dynamics', 'sonar', 'autopilot', 'mission', 'recorder')
"""The processes of a ``remus-sim run`` a ``NODE:kill`` / ``NODE:stop`` fault may name."""
_ARITY = {('sonar', 'blackout'): 2, ('sonar', 'dropout'): 1, ('rudder', 'stuck'): 1,
          ('rudder', 'offset'): 1, ('rudder', 'delay'): 1, ('rudder', 'jitter'): 1,
          ('state', 'drop'): 1,
          **{(n, 'kill'): 1 for n in PROCESS_TARGETS}, **{(n, 'stop'): 2 for n in PROCESS_TARGETS}}
_ADD_UP = ('blackout', 'kill', 'stop')


@dataclass(frozen=True)
class ProcessFault:
    """A signal to one process of a run: ``kill`` (SIGKILL at simulated time ``t0`` [s]) or
    ``stop`` (SIGSTOP at ``t0``, SIGCONT ``t1 - t0`` simulated seconds later, :func:`stop_wall`);
    a kill's ``t1`` is its ``t0``."""

    node: str
    kind: Literal['kill', 'stop']
    t0: float
    t1: float


@dataclass(frozen=True)
class Faults:
    """A run's faults: the ``specs`` as written and the parameter blocks they give."""

    specs: tuple[str, ...] = ()
    sonar: SonarFaults = field(default_factory=SonarFaults)
    rudder: RudderFaults = field(default_factory=RudderFaults)
    process: tuple[ProcessFault, ...] = ()

    @property
    def enabled(self) -> bool:
        return bool(self.specs)

    def with_seed(self, seed: int) -> Faults:
        """These faults with their draws (jitter, state drop) keyed on ``seed``, the scenario's;
        a block without draws stays as it is."""
        r = self.rudder
        if not (r.jitter > 0.0 or r.state_drop > 0.0):
            return self
        return replace(self, rudder=replace(r, seed=seed))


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
    if key[1] in ('stuck', 'delay', 'jitter', 'kill') and args[0] < 0.0:
        raise ValueError(f'{key[1]} needs a time >= 0 s, got {args[0]:g}')
    if key[1] == 'stop' and not 0.0 <= args[0] < args[1]:
        raise ValueError(f'stop needs 0 <= T0 < T1 [s], got {args[0]:g}:{args[1]:g}')
    if key == ('state', 'drop') and not 0.0 <= args[0] < 1.0:
        raise ValueError(f'drop needs a probability 0 <= P < 1, got {args[0]:g}')


def parse_faults(specs: Sequence[str], source: str, where: str = 'faults', *, seed: int = 0) -> Faults:
    """The :class:`Faults` of ``specs``; one :class:`ConfigError` naming ``source`` and
    ``where[i]`` (the first bad spec) with the expected grammar. ``seed`` (the scenario's) keys
    the jitter and state-drop draws."""
    blackout: list[float] = []
    process: list[ProcessFault] = []
    one: dict[tuple[str, str], float] = {}
    if not isinstance(specs, (list, tuple)):
        raise ConfigError(source, where, f'expected a list of fault specs ({GRAMMAR}), got '
                          f'{type(specs).__name__}')
    for i, spec in enumerate(specs):
        try:
            target, kind, args = parse_fault(spec)
            if (target, kind) in one and kind not in _ADD_UP:
                raise ValueError(f'{target}:{kind} given twice')
        except ValueError as exc:
            raise ConfigError(source, f'{where}[{i}]', f'{exc}; expected {GRAMMAR}') from None
        if kind == 'blackout':
            blackout += args
        elif kind in ('kill', 'stop'):
            process.append(ProcessFault(target, 'kill' if kind == 'kill' else 'stop', args[0], args[-1]))
        else:
            one[(target, kind)] = args[0]
    sonar = SonarFaults(tuple(blackout), one.get(('sonar', 'dropout'), 0.0))
    rudder = RudderFaults(one.get(('rudder', 'stuck'), -1.0), one.get(('rudder', 'offset'), 0.0),
                          one.get(('rudder', 'delay'), 0.0), one.get(('rudder', 'jitter'), 0.0),
                          one.get(('state', 'drop'), 0.0), seed if rudder_seeded(one) else 0)
    return Faults(tuple(str(s) for s in specs), sonar, rudder, tuple(process))


def check_vertical(specs: Sequence[str], on_sonar_loss: SonarLossPolicy, source: str,
                   where: str = 'faults', *, vertical: bool) -> None:
    """Refuse what a run of this dimension cannot do (one :class:`ConfigError`): in 3-D
    (``vertical``) a fault other than ``sonar:blackout`` / ``sonar:dropout`` (rudder, state and
    process faults are planar so far: the 3-D dynamics node and runner have no such law); in
    a planar run ``on_sonar_loss: slow`` (no speed control), named ``autopilot.on_sonar_loss``."""
    if vertical:
        for i, spec in enumerate(specs):
            if parse_fault(spec)[0] != 'sonar':
                raise ConfigError(source, where, f"faults are planar so far but the sonar's "
                                  f'(sonar:blackout, sonar:dropout): {where}[{i}] {spec!r} needs a '
                                  'planar scenario (a vertical: true one takes no rudder, state or '
                                  'process fault; docs/faults.md)')
    why = check_sonar_loss(on_sonar_loss, vertical=vertical)
    if why:
        raise ConfigError(source, 'autopilot.on_sonar_loss', why)


def rudder_seeded(one: dict[tuple[str, str], float]) -> bool:
    """Whether the dynamics' block draws (jitter, state drop): only then does it carry the
    seed, so a block without draws equals the one it always was."""
    return ('rudder', 'jitter') in one or ('state', 'drop') in one


def parse_fault_args(specs: Sequence[str]) -> list[str]:
    """``--fault SPEC`` values checked (ConfigError naming ``--fault`` and the bad one) and
    returned as given, for merging after the scenario's own ``faults``."""
    for spec in specs:
        try:
            parse_fault(spec)
        except ValueError as exc:
            raise ConfigError(f'--fault {spec}', '', f'{exc}; expected {GRAMMAR}') from None
    return list(specs)


class ProcessAction(NamedTuple):
    """A signal the launcher sends now: ``action`` ``kill``, ``stop`` or ``cont`` to ``node``,
    for the fault at index ``fault`` of :attr:`Faults.process`."""

    fault: int
    node: str
    action: Literal['kill', 'stop', 'cont']


class ProcessState(NamedTuple):
    """How far the process faults are: per fault, the wall time [s] of its first signal
    (None: not yet) and whether it is over (killed, or continued)."""

    fired: tuple[float | None, ...]
    over: tuple[bool, ...]

    @classmethod
    def start(cls, n: int) -> ProcessState:
        return cls((None,) * n, (False,) * n)


def stop_wall(f: ProcessFault, rate: float) -> float:
    """Wall seconds a ``stop`` lasts: ``t1 - t0`` simulated seconds at ``rate`` (realtime), or as
    many wall seconds in lockstep (``rate`` 1): a stopped node of the lockstep ring stops the
    simulated clock, so it cannot be waited for."""
    return (f.t1 - f.t0) / rate


def process_actions(faults: Sequence[ProcessFault], state: ProcessState, t: float, wall: float,
                    rate: float) -> tuple[list[ProcessAction], ProcessState]:
    """The signals due at simulated time ``t`` [s] (the run's progress) and wall time ``wall``
    [s], and the next state: a fault fires at the first ``t >= t0``; a stop continues
    :func:`stop_wall` wall seconds after it fired."""
    actions: list[ProcessAction] = []
    fired, over = list(state.fired), list(state.over)
    for i, f in enumerate(faults):
        if over[i]:
            continue
        at = fired[i]
        if at is None and t >= f.t0:
            fired[i] = wall
            actions.append(ProcessAction(i, f.node, f.kind))
            over[i] = f.kind == 'kill'
        elif at is not None and wall - at >= stop_wall(f, rate):
            actions.append(ProcessAction(i, f.node, 'cont'))
            over[i] = True
    return actions, ProcessState(tuple(fired), tuple(over))
