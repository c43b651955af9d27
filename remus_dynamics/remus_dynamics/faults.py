"""Rudder faults (issue 13): between the rudder command and the fin angle the model is
integrated under, applied by the in-process runner and remus-dynamics alike.

Per step i (t_i = i dt), in this order: ``delay`` (the command answered ``delay_steps`` steps
earlier; 0 rad before the first), then ``offset`` (a bias added), then ``stuck`` (from the
first step with t >= ``stuck_at`` the fin holds the angle it had at that step). The state is a
value (:class:`RudderFaultState`), so reruns are bit-identical. The spec strings that build a
:class:`RudderFaults` are parsed by ``remus_mission.faults``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

__all__ = ['RudderFaultState', 'RudderFaults', 'apply_rudder_faults', 'delay_steps',
           'initial_rudder_faults']


@dataclass(frozen=True)
class RudderFaults:
    """``stuck_at`` [s] (negative: never), ``offset_deg`` [deg] added to the applied rudder,
    ``delay`` [s] between a command and its application (rounded to whole steps)."""

    stuck_at: float = -1.0
    offset_deg: float = 0.0
    delay: float = 0.0

    def __post_init__(self) -> None:
        if not self.delay >= 0.0:
            raise ValueError(f'delay: expected >= 0 s, got {self.delay}')

    @property
    def enabled(self) -> bool:
        """Whether the applied rudder can differ from the command."""
        return self.stuck_at >= 0.0 or self.offset_deg != 0.0 or self.delay > 0.0


class RudderFaultState(NamedTuple):
    """The last ``delay_steps`` commands, oldest first, and the stuck angle [rad] (None: free)."""

    history: tuple[float, ...]
    stuck: float | None


def delay_steps(f: RudderFaults, dt: float) -> int:
    """``delay`` in whole steps of ``dt`` [s] (rounded to the nearest)."""
    return int(round(f.delay / dt))


def initial_rudder_faults(f: RudderFaults, dt: float) -> RudderFaultState:
    """The fin at rest: 0 rad commanded for every step before the first."""
    return RudderFaultState((0.0,) * delay_steps(f, dt), None)


def apply_rudder_faults(f: RudderFaults, state: RudderFaultState, step: int, dt: float,
                        command: float) -> tuple[float, RudderFaultState]:
    """The fin angle [rad] applied over step ``step`` for the rudder ``command`` [rad]
    answering it, and the next state."""
    if state.stuck is not None:
        return state.stuck, state
    history = state.history
    if history:
        applied, history = history[0], history[1:] + (command,)
    else:
        applied = command
    applied = applied + math.radians(f.offset_deg) if f.offset_deg else applied
    stuck = applied if 0.0 <= f.stuck_at <= step * dt + 1e-9 else None
    return applied, RudderFaultState(history, stuck)
