"""The player's pure core: which recorded topics to publish, under which names, in what order, when.

No rclpy here; :mod:`remus_mission.recording.replay_node` publishes what :func:`plan_steps` yields.

Order: messages are played in log-time order; the messages of one log time (one lockstep step:
the recorder stamps everything with the ``/clock`` current when it arrived) form a *step* and go
out in the lockstep order of the contract -- ``/clock`` first, then the state, then the sonar
contacts, then commands, status and acks, foreign topics last, each kind in file order -- so an
autopilot fed a replay sees what it saw live: the clock, the state, then the contacts it waits
for when a ping is due.

Timing: step k is due ``(log_k - log_first) / rate`` wall seconds after the start (``rate`` 0:
no pacing); ``start_offset`` skips the first seconds of the bag, but the last message of every
transient-local topic before the offset is still played first (the mission path a fresh
autopilot needs). ``loop`` plays the selection again from the offset.
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import remus_msgs_py.cdr as cdr
import remus_msgs_py.contract as c

from .bag import BagError, RawMessage, parse_offered_qos
from .topics import TopicFilter

__all__ = ['ReplayOptions', 'Selection', 'Step', 'clock_cdr', 'plan_steps', 'select_topics',
           'step_rank', 'parse_remaps', 'is_latched', 'Readers', 'unmatched', 'new_matches',
           'Settle', 'publisher_gone']

_RANK = {name: k for k, name in enumerate((
    c.CLOCK.name, c.STATE_NED.name, c.STATE.name, c.POSE.name, c.PATH.name, c.OBSTACLES.name,
    c.POINTS.name, c.SCAN.name, c.RUDDER.name, c.STERN_PLANE.name, c.SPEED_COMMAND.name, c.DEBUG.name,
    c.STATUS.name, c.ACK.name))}
_FOREIGN_RANK = len(_RANK)


@dataclass(frozen=True)
class ReplayOptions:
    """How to replay a bag.

    ``rate`` is the speed factor (0: as fast as possible); ``start_offset`` [s] is skipped from
    the start of the bag; ``topics`` (exact names) and ``regex`` (``re.fullmatch``) select topics
    (neither given: all), ``exclude`` (``re.fullmatch``) removes some; ``remap`` renames
    ``(recorded, published)``; ``clock`` drives ``/clock`` from the bag: the recorded ``/clock``
    when it is selected, and one Clock at its log time for every step without one (the
    dynamics may publish /clock only once per ``clock_period``).
    """

    rate: float = 1.0
    start_offset: float = 0.0
    topics: tuple[str, ...] = ()
    regex: str = ''
    exclude: str = ''
    remap: tuple[tuple[str, str], ...] = ()
    loop: bool = False
    clock: bool = True

    def __post_init__(self) -> None:
        if not self.rate >= 0.0:
            raise ValueError(f'rate must be >= 0 (0: as fast as possible), got {self.rate}')
        if not self.start_offset >= 0.0:
            raise ValueError(f'start offset must be >= 0 s, got {self.start_offset}')
        self.topic_filter()  # raises for a bad regex or exclude
        targets = [dst for _, dst in self.remap]
        if len(set(targets)) != len(targets):
            raise ValueError(f'remap sends two topics to one name: {sorted(targets)}')

    @property
    def plays_recorded_clock(self) -> bool:
        """A recorded /clock goes out as /clock (not remapped away), so it drives the clock."""
        return dict(self.remap).get(c.CLOCK.name, c.CLOCK.name) == c.CLOCK.name

    def topic_filter(self) -> TopicFilter:
        """``topics``, ``regex`` and ``exclude`` as a :class:`~remus_mission.recording.topics.TopicFilter`."""
        return TopicFilter(frozenset(self.topics), self.regex, self.exclude)


class Selection(NamedTuple):
    """Recorded topics to play (name, type) and those skipped with the reason."""

    play: tuple[tuple[str, str], ...]
    skipped: tuple[tuple[str, str], ...]


def parse_remaps(items: Iterable[str]) -> tuple[tuple[str, str], ...]:
    """``FROM:=TO`` strings (the ROS remap syntax) to pairs; ValueError naming a bad one."""
    out = []
    for item in items:
        src, sep, dst = item.partition(':=')
        if not sep or not src.startswith('/') or not dst.startswith('/'):
            raise ValueError(f'remap {item!r}: expected /recorded/topic:=/published/topic')
        out.append((src, dst))
    return tuple(out)


def select_topics(recorded: Sequence[tuple[str, str, str]], options: ReplayOptions,
                  playable: Iterable[str] = ()) -> Selection:
    """Which of the ``recorded`` topics ``(name, type, message encoding)`` to play.

    A topic is skipped when not selected, excluded, not CDR, or of a type not in ``playable``
    (the types this machine can publish; empty: no check). Named ``topics`` that the bag does
    not hold are reported as skipped too, so a typo is visible; a ``remap`` of a topic not
    played raises ValueError.
    """
    known = frozenset(playable)
    pick = options.topic_filter()
    every = not options.topics and not options.regex
    play, skipped = [], []
    names = {name for name, _, _ in recorded}
    for name, type_name, encoding in recorded:
        if not (every or pick.selected(name)):
            skipped.append((name, 'not selected'))
        elif pick.excluded(name):
            skipped.append((name, 'excluded'))
        elif encoding != 'cdr':
            skipped.append((name, f'message encoding {encoding!r}, not cdr'))
        elif known and type_name not in known:
            skipped.append((name, f'type {type_name or "(no schema)"} cannot be published here '
                                  '(message package not installed)'))
        else:
            play.append((name, type_name))
    for name in options.topics:
        if name not in names:
            skipped.append((name, 'not in the bag'))
    played = {name for name, _ in play}
    if stray := sorted(src for src, _ in options.remap if src not in played):
        raise ValueError(f'--remap of {", ".join(stray)}: not among the topics played '
                         f'({", ".join(sorted(played)) or "none"})')
    return Selection(tuple(play), tuple(skipped))


def is_latched(qos_yaml: str, where: str, topic: str = '') -> bool:
    """The topic's last message matters to late joiners, so a replay from an offset plays it.
    A contract ``topic``: when the contract latches it (the suite offers its per-step topics
    transient-local too, only so a late recorder loses nothing:
    :func:`remus_msgs_py.contract.offered`). Any other: when it was offered transient-local."""
    try:
        return c.topic_by_name(topic).qos.durability == 'transient_local'
    except KeyError:
        pass
    try:
        return any(q.durability == 'transient_local' for q in parse_offered_qos(qos_yaml,
                                                                              where=where))
    except BagError:
        return False


def step_rank(topic: str) -> int:
    """Position of ``topic`` within one step (see the module docstring)."""
    return _RANK.get(topic, _FOREIGN_RANK)


def clock_cdr(ns: int) -> bytes:
    """A CDR ``rosgraph_msgs/msg/Clock`` for ``ns`` nanoseconds."""
    return cdr.clock(ns)


class Step(NamedTuple):
    """Messages to publish together: ``due`` [s, wall] after the start of this pass, the log
    time [ns] they share, and ``(topic as recorded, CDR bytes, publish time ns)`` in order.
    ``clock`` is the Clock to publish first (None: the step has its own ``/clock``)."""

    due: float
    log_time_ns: int
    messages: tuple[tuple[str, bytes, int], ...]
    clock: bytes | None


def plan_steps(messages: Iterable[RawMessage], options: ReplayOptions, *, first_ns: int,
               latched: Iterable[str] = ()) -> Iterator[Step]:
    """Group ``messages`` (log-time order, as :func:`remus_mission.recording.bag.iter_raw` yields them)
    into :class:`Step` s, for one pass. ``first_ns`` is the bag's start; ``latched`` topics keep
    their last message before the offset, played in the first step."""
    offset_ns = first_ns + int(round(options.start_offset * 1e9))
    keep = frozenset(latched)
    held: dict[str, RawMessage] = {}
    group: list[RawMessage] = []
    start_ns: int | None = None

    def emit(batch: list[RawMessage]) -> Step:
        nonlocal start_ns
        log_ns = batch[-1].log_time_ns
        if start_ns is None:
            start_ns = log_ns
        ordered = sorted(batch, key=lambda m: step_rank(m.topic))
        has_clock = options.plays_recorded_clock and any(m.topic == c.CLOCK.name for m in ordered)
        due = (log_ns - start_ns) / 1e9 / options.rate if options.rate > 0.0 else 0.0
        return Step(due, log_ns, tuple((m.topic, m.data, m.publish_time_ns) for m in ordered),
                    None if has_clock or not options.clock else clock_cdr(log_ns))

    for message in messages:
        if message.log_time_ns < offset_ns:
            if message.topic in keep:
                held[message.topic] = message
            continue
        if held:
            yield emit([m._replace(log_time_ns=message.log_time_ns) for m in held.values()])
            held = {}
        if group and message.log_time_ns != group[-1].log_time_ns:
            yield emit(group)
            group = []
        group.append(message)
    if held:
        yield emit(list(held.values()))
    if group:
        yield emit(group)


# -- discovery: when the player may publish, and when its peers are gone ----------------------
#
# A reliable publisher delivers (and repairs) every message it sends after it has matched a
# reader, but a message sent before the match is never delivered to that reader. Discovery
# runs in the background and can take seconds on a loaded machine, and a node announces its
# endpoints one after the other; so the player starts only once every reader it has discovered
# on a played topic is matched and that picture has held still for a while, and it re-sends
# the step it is waiting on as soon as a further reader matches.


class Readers(NamedTuple):
    """One published topic as the player's node sees it: ``discovered`` readers that can match
    it (same type, compatible QoS, not the player's own) and ``matched`` readers of its
    publisher."""

    topic: str
    discovered: int
    matched: int


def unmatched(view: Iterable[Readers]) -> list[str]:
    """The topics with a discovered reader not yet matched to the player's publisher."""
    return [r.topic for r in view if r.matched < r.discovered]


def new_matches(before: dict[str, int], now: dict[str, int]) -> list[str]:
    """The topics whose matched reader count grew from ``before`` to ``now``."""
    return [t for t, n in now.items() if n > before.get(t, 0)]


class Settle:
    """Whether a snapshot of the graph has stayed the same for ``period`` seconds.

    :meth:`update` takes the snapshot and the (monotonic) time and says whether it has been
    unchanged since at least ``period`` seconds before ``now``."""

    def __init__(self, period: float) -> None:
        self.period = period
        self._snapshot: object = None
        self._since = 0.0

    def update(self, snapshot: object, now: float) -> bool:
        if snapshot != self._snapshot:
            self._snapshot, self._since = snapshot, now
            return self.period <= 0.0
        return now - self._since >= self.period


def publisher_gone(seen: Iterable[bytes], now: Iterable[bytes]) -> bool:
    """The answer topic's publishers are gone: some were seen and none is there now (a
    publisher not yet discovered is not gone)."""
    return bool(set(seen)) and not set(now)
