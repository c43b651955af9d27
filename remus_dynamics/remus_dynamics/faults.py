"""Dynamics faults (issue 13): between the rudder command and the fin angle the model is
integrated under, and on the state the dynamics publishes; applied by the in-process runner and
remus-dynamics alike. Beside them, the command watchdog's stages (:func:`watchdog_stage`).

Per step i (t_i = i dt), in this order: ``delay`` and ``jitter`` (the command answered
``delay_steps + j_i`` steps earlier, j_i drawn uniformly from 0..``jitter_steps``; 0 rad before
the first), then ``offset`` (a bias added), then ``stuck`` (from the first step with t >=
``stuck_at`` the fin holds the angle it had at that step). ``state_drop``: state i is lost with
that probability (:func:`state_dropped`). The draws are pure functions of (``seed``, step,
purpose) (:func:`remus_msgs_py.draws.uniform_scalar`), never of the order they are made in. The state is a value
(:class:`RudderFaultState`), so reruns are bit-identical. The spec strings that build a
:class:`RudderFaults` are parsed by ``remus_mission.faults``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

from remus_msgs_py.draws import Purpose, uniform_scalar

__all__ = ['RudderFaultState', 'RudderFaults', 'WatchdogStage', 'apply_rudder_faults',
           'delay_steps', 'initial_rudder_faults', 'jitter_steps', 'state_dropped',
           'watchdog_stage']

@dataclass(frozen=True)
class RudderFaults:
    """The dynamics' faults: ``stuck_at`` [s] (negative: never), ``offset_deg`` [deg] added to
    the applied rudder, ``delay`` [s] between a command and its application and ``jitter`` [s],
    the most a step's extra delay may be (both rounded to whole steps), ``state_drop`` the
    probability a published state is lost; ``seed`` keys the draws (the scenario's seed)."""

    stuck_at: float = -1.0
    offset_deg: float = 0.0
    delay: float = 0.0
    jitter: float = 0.0
    state_drop: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.delay >= 0.0:
            raise ValueError(f'delay: expected >= 0 s, got {self.delay}')
        if not self.jitter >= 0.0:
            raise ValueError(f'jitter: expected >= 0 s, got {self.jitter}')
        if not 0.0 <= self.state_drop <= 1.0:
            raise ValueError(f'state_drop: expected a probability 0..1, got {self.state_drop}')

    @property
    def enabled(self) -> bool:
        """Whether the applied rudder or the published states can differ from a run without."""
        return (self.stuck_at >= 0.0 or self.offset_deg != 0.0 or self.delay > 0.0
                or self.jitter > 0.0 or self.state_drop > 0.0)


class RudderFaultState(NamedTuple):
    """The last ``delay_steps + jitter_steps`` commands, oldest first, and the stuck angle [rad]
    (None: free)."""

    history: tuple[float, ...]
    stuck: float | None


def delay_steps(f: RudderFaults, dt: float) -> int:
    """``delay`` in whole steps of ``dt`` [s] (rounded to the nearest)."""
    return int(round(f.delay / dt))


def jitter_steps(f: RudderFaults, dt: float) -> int:
    """``jitter`` in whole steps of ``dt`` [s] (rounded to the nearest): a step's extra delay is
    drawn uniformly from 0..this."""
    return int(round(f.jitter / dt))


def initial_rudder_faults(f: RudderFaults, dt: float) -> RudderFaultState:
    """The fin at rest: 0 rad commanded for every step before the first."""
    return RudderFaultState((0.0,) * (delay_steps(f, dt) + jitter_steps(f, dt)), None)


def apply_rudder_faults(f: RudderFaults, state: RudderFaultState, step: int, dt: float,
                        command: float) -> tuple[float, RudderFaultState]:
    """The fin angle [rad] applied over step ``step`` for the rudder ``command`` [rad]
    answering it, and the next state."""
    if state.stuck is not None:
        return state.stuck, state
    history = state.history
    if history:
        seq = history + (command,)
        n_jitter = jitter_steps(f, dt)
        extra = min(n_jitter, int(uniform_scalar(f.seed, step, Purpose.RUDDER_JITTER) * (n_jitter + 1))
                    ) if n_jitter else 0
        applied = seq[n_jitter - extra]  # seq[-1 - lag], lag = delay_steps + extra
        history = seq[1:]
    else:
        applied = command
    applied = applied + math.radians(f.offset_deg) if f.offset_deg else applied
    stuck = applied if 0.0 <= f.stuck_at <= step * dt + 1e-9 else None
    return applied, RudderFaultState(history, stuck)


def state_dropped(f: RudderFaults, step: int) -> bool:
    """Whether state ``step`` is lost (``state:drop=P``): a draw keyed on (seed, step)."""
    return f.state_drop > 0.0 and uniform_scalar(f.seed, step, Purpose.STATE_DROP) < f.state_drop


WatchdogStage = Literal['hold', 'centre', 'abort']


def watchdog_stage(silence: float, centre_after: float, abort_after: float) -> WatchdogStage:
    """What the realtime dynamics does after ``silence`` [s, wall] without a rudder command:
    ``hold`` the last command (zero-order hold), ``centre`` the rudder (0 rad) once beyond
    ``centre_after`` [s] (negative: never), ``abort`` the mission beyond ``abort_after`` [s]."""
    if silence > abort_after:
        return 'abort'
    if 0.0 <= centre_after < silence:
        return 'centre'
    return 'hold'
