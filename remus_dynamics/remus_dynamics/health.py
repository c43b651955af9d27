"""How well a realtime run kept up: pacing lateness and the age of the commands it applied.

A realtime run is where an onboard autopilot is put in the loop, so the dynamics, which owns
time, measures every step it integrates (issue 13):

- **lateness**: the wall time at which the step ran against its due time (the pace is
  ``dt / rate`` per step). A step more than one period late is a *late step*.
- **command age**: which state the applied rudder command answered against the state being
  integrated, in steps (0: the answer to this very state) and in wall milliseconds since that
  state was published (the sonar -> autopilot -> rudder latency plus any wait for a tick). A
  step integrated on a command that answered an older state is a *held step* (zero-order hold).
- **answer latency**: from a state's publication to the arrival of the command answering it
  (the state -> sonar -> autopilot -> rudder path, without the wait for the next tick).
- **late commands**: a command that arrived after a command answering a newer state (it is not
  applied); **dropped commands**: one stamped after the newest state (refused).

Pure: the node feeds it wall times (``time.monotonic()``) and step numbers, and reads
:meth:`RealtimeHealth.summary` for the run's summary, the progress line and ``/diagnostics``.
Every sample is kept, so the percentiles are exact, as packed doubles (8 bytes a step per
series, a quarter of a list of floats: 1.4 MB for a 1-hour run at dt 0.0625, ``bench/bench_soak.py``).
"""
from __future__ import annotations

from array import array
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

__all__ = ['RealtimeHealth', 'flat', 'percentiles', 'unflat']

_KEEP = 4096
"""States whose publication time is kept (a command answering an older one has no age in ms)."""


def percentiles(values: Sequence[float]) -> dict[str, float | None]:
    """``{p50, p99, max}`` of ``values`` (None each when there are none)."""
    if not len(values):
        return {'p50': None, 'p99': None, 'max': None}
    a = np.asarray(values, dtype=np.float64)
    p50, p99 = np.percentile(a, [50.0, 99.0])
    return {'p50': float(p50), 'p99': float(p99), 'max': float(a.max())}


@dataclass
class RealtimeHealth:
    """Per-step timing of one realtime run; ``period`` [s] is the wall time per step (dt/rate)."""

    period: float
    lateness: array[float] = field(default_factory=lambda: array('d'))           # [s] per integrated step
    command_age_steps: array[float] = field(default_factory=lambda: array('d'))  # per step with a command
    command_age: array[float] = field(default_factory=lambda: array('d'))        # [s] answered state known
    answer_latency: array[float] = field(default_factory=lambda: array('d'))     # [s] published -> answer
    held_steps: int = 0
    late_steps: int = 0
    no_command_steps: int = 0
    late_commands: int = 0
    dropped_commands: int = 0
    _published: dict[int, float] = field(default_factory=dict)
    _answered: set[int] = field(default_factory=set)

    def published(self, step: int, wall: float) -> None:
        """State ``step`` went out at ``wall`` [s]."""
        self._published[step] = wall
        while len(self._published) > _KEEP:  # steps only grow: the first key is the oldest
            old = next(iter(self._published))
            del self._published[old]
            self._answered.discard(old)

    def integrated(self, step: int, wall: float, due: float, answered: int | None) -> None:
        """State ``step`` was integrated at ``wall`` [s], due at ``due`` [s], on the command that
        answered state ``answered`` (None: no command yet, the initial zero rudder)."""
        late = wall - due
        self.lateness.append(late)
        if late > self.period:
            self.late_steps += 1
        if answered is None:
            self.no_command_steps += 1
            self.held_steps += 1
            return
        age = step - answered
        self.command_age_steps.append(age)
        if age > 0:
            self.held_steps += 1
        sent = self._published.get(answered)
        if sent is not None:
            self.command_age.append(wall - sent)

    def answered(self, step: int, wall: float) -> None:
        """A command answering state ``step`` arrived at ``wall`` [s]; only the first answer to
        a state counts (a later one, from a second autopilot or a resend, is not its latency)."""
        if step in self._answered or step not in self._published:
            return
        self._answered.add(step)
        self.answer_latency.append(wall - self._published[step])

    def late_command(self) -> None:
        """A command answering an older state than the held one arrived (not applied)."""
        self.late_commands += 1

    def dropped_command(self) -> None:
        """A command stamped after the newest state was refused."""
        self.dropped_commands += 1

    @property
    def steps(self) -> int:
        """Steps integrated so far."""
        return len(self.lateness)

    def summary(self) -> dict[str, Any]:
        """The run's ``realtime`` object: ``lateness_ms`` and ``command_age_ms`` as
        ``{p50, p99, max}``, ``command_age_steps`` likewise, and the counts."""
        def ms(values: Sequence[float]) -> dict[str, float | None]:
            return {k: (None if v is None else v * 1e3) for k, v in percentiles(values).items()}
        return {
            'steps': self.steps, 'period_ms': self.period * 1e3,
            'lateness_ms': ms(self.lateness), 'command_age_ms': ms(self.command_age),
            'answer_latency_ms': ms(self.answer_latency),
            'command_age_steps': percentiles(self.command_age_steps),
            'held_steps': self.held_steps, 'late_steps': self.late_steps,
            'no_command_steps': self.no_command_steps, 'late_commands': self.late_commands,
            'dropped_commands': self.dropped_commands,
        }

    def level(self) -> int:
        """0 OK, 1 WARN (more than 1 % late steps or 10 % held steps), as a DiagnosticStatus."""
        n = max(self.steps, 1)
        return 1 if self.late_steps > 0.01 * n or self.held_steps > 0.1 * n else 0


def flat(summary: dict[str, Any]) -> list[tuple[str, str]]:
    """The summary as DiagnosticStatus key/value strings (``lateness_ms.p99`` = ``0.412...``),
    every number written exactly (``repr``), so :func:`unflat` gives the summary back."""
    out: list[tuple[str, str]] = []
    for key, value in summary.items():
        if isinstance(value, dict):
            out += [(f'{key}.{k}', '' if v is None else repr(v)) for k, v in value.items()]
        else:
            out.append((key, repr(value)))
    return out


def unflat(values: Sequence[tuple[str, str]]) -> dict[str, Any]:
    """:func:`flat`'s key/value strings back as the summary (numbers, None for empty)."""
    out: dict[str, Any] = {}
    for key, text in values:
        value: Any = None if text == '' else (int(text) if text.lstrip('-').isdigit() else float(text))
        head, _, tail = key.partition('.')
        if tail:
            out.setdefault(head, {})[tail] = value
        else:
            out[key] = value
    return out
