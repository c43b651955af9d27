"""Sonar latency (issue 12, item 5): the contacts of a ping reach the autopilot ``latency``
after the ping, as a real forward-looking sonar's processing and link delay them, while the
ping geometry stays that of the state pinged.

A :class:`DelayLine` holds the contacts sent but not yet delivered, keyed on stamps (integer ns
of simulation time, :func:`remus_msgs_py.contract.stamp_ns`), so the in-process runner, the
lockstep autopilot node and the realtime one share one rule: contacts of the ping stamped
``ns`` are delivered to the first state stamped at or after ``ns + latency_ns``; until then the
autopilot holds what it had. The latency is taken in whole control steps
(:func:`latency_steps`: rounded to the nearest, so 0.1 s at dt = 0.0625 s is 2 steps, 0.125 s),
because the autopilot acts only at states. Zero latency is the thesis's sonar: no line at all.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import remus_msgs_py.contract as c

__all__ = ['DelayLine', 'delivered', 'latency_ns', 'latency_steps', 'sent', 'take_runs']


def latency_steps(latency: float, dt: float) -> int:
    """``latency`` [s] in whole steps of ``dt`` [s], rounded to the nearest."""
    return int(round(latency / dt))


def latency_ns(latency: float, dt: float) -> int:
    """The latency as the stamps count it: :func:`latency_steps` steps, in ns."""
    return c.stamp_ns(latency_steps(latency, dt) * dt)


@dataclass(frozen=True)
class DelayLine:
    """Contacts sent but not delivered yet, oldest first: ``(due stamp ns, contacts)``."""

    delay_ns: int
    queue: tuple[tuple[int, Any], ...] = ()


def sent(line: DelayLine, ns: int, contacts: Any) -> DelayLine:
    """The ping stamped ``ns`` produced ``contacts``: they are due ``delay_ns`` later."""
    return DelayLine(line.delay_ns, line.queue + ((ns + line.delay_ns, contacts),))


def delivered(line: DelayLine, ns: int, held: Any) -> tuple[DelayLine, Any]:
    """At the state stamped ``ns``: the newest contacts due by then (those older are superseded),
    or ``held`` when none is due; and the line without them."""
    k = 0
    while k < len(line.queue) and line.queue[k][0] <= ns:
        k += 1
    if k == 0:
        return line, held
    return DelayLine(line.delay_ns, line.queue[k:]), line.queue[k - 1][1]


def take_runs(line: DelayLine, keep: Any) -> DelayLine:
    """The batch twin's line (``remus_mission.analysis.batch_core``: keyed on step numbers, each
    value a tuple of per-run arrays) with only the runs at positions ``keep`` left, as the batch
    core drops its finished runs."""
    return DelayLine(line.delay_ns, tuple((due, tuple(a[keep] for a in value))
                                          for due, value in line.queue))
