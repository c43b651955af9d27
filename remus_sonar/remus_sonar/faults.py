"""Sonar faults (issue 13): which pings are lost, as a pure function of the scenario's seed and
the step, so the in-process runner and remus-sonar lose the same pings.

A lost ping is one that was due (``ping_due``) and produced nothing: no contacts reach the
autopilot, and the sonar's quiet zone is left as it was (the ping was not computed). The next
ping is due a ping period later, as for a ping that was made. The spec strings that build a
:class:`SonarFaults` are parsed by ``remus_mission.faults``.
"""
from __future__ import annotations

from dataclasses import dataclass

from remus_msgs_py.draws import Purpose, uniform_scalar

__all__ = ['SonarFaults', 'ping_lost']


@dataclass(frozen=True)
class SonarFaults:
    """``blackout``: flat pairs ``t0, t1, ...`` [s, simulated]: every ping with t0 <= t < t1 is
    lost; ``dropout``: each other ping is lost with this probability (0: never), drawn with
    :func:`remus_msgs_py.draws.uniform_scalar` keyed on (seed, step, ``Purpose.PING_DROPOUT``)."""

    blackout: tuple[float, ...] = ()
    dropout: float = 0.0

    def __post_init__(self) -> None:
        if len(self.blackout) % 2:
            raise ValueError(f'blackout: expected pairs t0, t1, got {len(self.blackout)} values')
        for t0, t1 in zip(self.blackout[::2], self.blackout[1::2]):
            if not 0.0 <= t0 < t1:
                raise ValueError(f'blackout: expected 0 <= t0 < t1 [s], got {t0}, {t1}')
        if not 0.0 <= self.dropout <= 1.0:
            raise ValueError(f'dropout: expected a probability 0..1, got {self.dropout}')

    @property
    def enabled(self) -> bool:
        """Whether any ping can be lost."""
        return bool(self.blackout) or self.dropout > 0.0


def ping_lost(f: SonarFaults, seed: int, step: int, t: float) -> bool:
    """Whether the ping due at step ``step`` (time ``t = step dt`` [s]) is lost."""
    b = f.blackout
    for k in range(0, len(b), 2):
        if b[k] <= t < b[k + 1]:
            return True
    return f.dropout > 0.0 and uniform_scalar(seed, step, Purpose.PING_DROPOUT) < f.dropout
