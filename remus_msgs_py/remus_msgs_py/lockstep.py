"""The lockstep protocol as pure bookkeeping, shared by the dynamics and its participants.

The protocol is docs/contract.md, "Time and the lockstep handshake": the dynamics publishes x_i
and integrates to x_{i+1} once it has the rudder stamped t_i and an ack stamped t_i from every
``lockstep.participants`` entry (:class:`Await`). A *lagging* participant (:class:`Lagging`, a
recorder) need only have acknowledged x_{i-lag}, its acks cumulative; ``lag`` is bounded by the
contract's queue depth (:data:`~remus_msgs_py.contract.MAX_LAG`), so it still loses nothing. A
participant keeps its side in an :class:`Answered` value: a repeated stamp (the dynamics'
re-send) gets the cached answer again, an older one is dropped (:data:`StampKind`).
:func:`ping_due` and :func:`clock_due` say which states a ping and a /clock belong to.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, Literal, NamedTuple, TypeVar

__all__ = ['Answered', 'Await', 'Lagging', 'StampKind', 'clock_due', 'clock_interval', 'ping_due',
           'ANSWERS3D', 'RUDDER_ANSWER', 'SPEED_ANSWER', 'STERN_ANSWER']

A = TypeVar('A')

StampKind = Literal['new', 'repeat', 'older']
"""How a state's stamp relates to the newest one answered: ``new`` is to be answered,
``repeat`` (the dynamics' re-send of a state it still waits on) gets the cached answer again,
``older`` is dropped with a warning (time only runs forward: a second state publisher, or a
bag played again from its start; :func:`remus_msgs_py.ros.nodes.older_state` says so)."""

RUDDER_ANSWER = 'rudder'
"""The name of the autopilot's answer in :attr:`Await.pending`."""
STERN_ANSWER = 'stern_plane'
SPEED_ANSWER = 'speed_command'
ANSWERS3D = (RUDDER_ANSWER, STERN_ANSWER, SPEED_ANSWER)
"""The autopilot's answers a 3-D (``vertical``) run's dynamics waits for: rudder, stern plane
(:data:`~remus_msgs_py.contract.STERN_PLANE`) and speed (:data:`~remus_msgs_py.contract.SPEED_COMMAND`)."""


class Await(NamedTuple):
    """What the dynamics still waits for at the state stamped ``ns``; ``delta`` the rudder and
    ``values`` every command answer in so far, by name."""

    ns: int
    pending: frozenset[str]
    delta: float | None = None
    values: tuple[tuple[str, float], ...] = ()

    @staticmethod
    def start(ns: int, participants: frozenset[str],
              answers: tuple[str, ...] = (RUDDER_ANSWER,)) -> 'Await':
        """Waiting for the command ``answers`` (the rudder; in 3-D :data:`ANSWERS3D`) and an ack
        from every participant."""
        return Await(ns, participants | frozenset(answers), None)

    def with_rudder(self, ns: int, delta: float) -> 'Await':
        """The rudder answering ``ns`` arrived (ignored for another stamp or a repeat)."""
        return self.with_answer(ns, RUDDER_ANSWER, delta)

    def with_answer(self, ns: int, name: str, value: float) -> 'Await':
        """The command answer ``name`` for ``ns`` arrived (ignored for another stamp or a repeat)."""
        if ns != self.ns or name not in self.pending:
            return self
        return Await(self.ns, self.pending - {name}, value if name == RUDDER_ANSWER else self.delta,
                     self.values + ((name, value),))

    def value(self, name: str) -> float:
        """The command answer ``name`` (KeyError before it came)."""
        return dict(self.values)[name]

    def with_ack(self, ns: int, name: str) -> 'Await':
        """Participant ``name`` acknowledged ``ns`` (ignored for another stamp)."""
        if ns != self.ns or name not in self.pending:
            return self
        return Await(self.ns, self.pending - {name}, self.delta, self.values)

    @property
    def done(self) -> bool:
        """Every answer is in; :attr:`delta` holds the rudder."""
        return not self.pending


class Lagging(NamedTuple):
    """The newest state stamp each lagging participant has acknowledged (-1: none yet)."""

    acked: tuple[tuple[str, int], ...]

    @staticmethod
    def start(names: frozenset[str]) -> 'Lagging':
        """Nobody has acknowledged anything."""
        return Lagging(tuple((n, -1) for n in sorted(names)))

    def with_ack(self, ns: int, name: str) -> 'Lagging':
        """``name`` holds every state up to ``ns`` (an older or unknown ack changes nothing)."""
        return Lagging(tuple((n, max(a, ns) if n == name else a) for n, a in self.acked))

    def behind(self, need_ns: int) -> list[str]:
        """Participants that have not acknowledged the state stamped ``need_ns`` yet."""
        return [n for n, a in self.acked if a < need_ns]


@dataclass(frozen=True)
class Answered(Generic[A]):
    """The newest state stamp [ns] a participant answered (-1: none yet) and its ``answer``
    (whatever it publishes again for a repeat: CDR bytes, a command)."""

    ns: int = -1
    answer: A | None = None

    def stamp(self, ns: int) -> StampKind:
        """How the state stamped ``ns`` relates to :attr:`ns` (see :data:`StampKind`)."""
        if ns > self.ns:
            return 'new'
        return 'repeat' if ns == self.ns else 'older'


def ping_due(t: float, next_ping: float | None) -> bool:
    """The runner's rule: a ping is due at the first state and whenever ``t >= next_ping``."""
    return next_ping is None or t >= next_ping


def clock_interval(clock_period: float, dt: float) -> float:
    """The simulated time [s] between /clock messages the dynamics keeps for a ``clock_period``:
    whole steps of ``dt``, at least one (``clock_period`` 0: every state)."""
    return max(1, int(round(clock_period / dt))) * dt


def clock_due(t: float, interval: float) -> bool:
    """The dynamics' rule, which a recorder awaiting /clock applies too: /clock goes out with
    the state at ``t`` [s] when ``t`` is a whole multiple of ``interval`` (:func:`clock_interval`;
    <= 0: every state), so with state 0 and every ``interval / dt``-th state after it."""
    if interval <= 0.0:
        return True
    k = t / interval
    return abs(k - round(k)) < 1e-6
