"""The recorder's pure core: what to record, the time of each message, when to acknowledge a step.

No rclpy here; :mod:`remus_mission.recording.recorder_node` does the ROS I/O and calls these:
:class:`RecorderParams` (with :class:`LockstepParams`), built with :func:`remus_msgs_py.params.build`
so a bad value names its parameter; :func:`recorded_topics` (a
:class:`~remus_mission.recording.topics.TopicFilter`, shared with the replay); :func:`stamp_rule` /
:func:`read_stamp`, the sender's stamp read straight from the CDR bytes (the bag's publish time;
nothing is deserialised); :class:`StepGate` / :func:`gate_receive`, the recorder's side of the
lockstep handshake as a value (x_i acknowledged only once every expected message of step i is
held, so no bounded history can overwrite one); :class:`SequenceLedger`, per-writer counts from
the publication sequence numbers, so a lost message shows in the ``remus_recorder`` record.
"""
from __future__ import annotations

import struct
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Literal

import remus_msgs_py.cdr as cdr
import remus_msgs_py.contract as c
import remus_msgs_py.tf as tf
from remus_msgs_py.lockstep import clock_due, ping_due

from .bag import OfferedQos
from .topics import TopicFilter

__all__ = [
    'LockstepParams', 'RecorderParams', 'TF_QOS', 'TopicFilter', 'recorded_topics', 'StampRule', 'stamp_rule', 'read_stamp',
    'read_array_t', 'read_frame_id', 'GatePlan', 'StepGate', 'gate_plan', 'gate_receive',
    'gate_expire', 'ack_key', 'join_topics', 'SequenceLedger', 'StreamCount', 'offered_from_spec',
    'drain_quiet_needed', 'COMPLETE_QUIET_S',
]

_CONTRACT_NAMES = tuple(t.name for t in c.TOPICS) + (tf.TF, tf.TF_STATIC)
"""The recorded topics by default: the contract's, and the tf the recorder writes from the state
(:mod:`remus_msgs_py.tf`: no tf2_msgs publisher exists here, so a viewer of the bag still gets
``map -> base_link`` and ``base_link -> sonar``)."""
TF_QOS = tf.QOS
"""The QoS a bag states for the written tf topics: tf2's own (:data:`remus_msgs_py.tf.QOS`)."""


@dataclass(frozen=True)
class LockstepParams:
    """The recorder as a lockstep participant (empty ``name``: passive, never acknowledges).

    A step opens with a message on ``trigger`` and is complete once the recorder holds one message
    of each ``per_step`` topic, of each ``per_ping`` topic when a ping is due
    (:func:`~remus_msgs_py.lockstep.ping_due`, ``ping_period`` [s]; negative: not awaited), of each
    ``per_clock`` topic when /clock is due (:func:`~remus_msgs_py.lockstep.clock_due`, the
    dynamics' ``clock_interval`` [s]; 0: every state), and the acks of ``peers``. Only recorded
    topics are awaited; after ``timeout`` [s, wall] a missing one no longer is (logged once), and
    one still without a publisher after ``join_timeout`` [s] never is. ``absent``: contract
    publishers a user's node stands in for. ``acknowledge`` False: present, never acks (realtime).
    ``ack_every`` > 1: cumulative acks every that many steps, for a lag of at least as many.
    ``at_start``: topics published once as a run starts (transient local), awaited at the join
    like the per-step ones, so a short run cannot end before the recorder matched them.
    Joining and stand-ins: docs/recording.md, "Nothing lost".
    """

    name: str = ''
    peers: tuple[str, ...] = ()
    trigger: str = c.STATE_NED.name
    per_step: tuple[str, ...] = (c.STATE.name, c.STATE_NED.name, c.POSE.name,
                                 c.RUDDER.name, c.DEBUG.name)
    per_ping: tuple[str, ...] = (c.POINTS.name, c.SCAN.name)
    ping_period: float = -1.0
    per_clock: tuple[str, ...] = (c.CLOCK.name,)
    clock_interval: float = 0.0
    timeout: float = 5.0
    join_timeout: float = 3.0
    absent: tuple[str, ...] = ()
    at_start: tuple[str, ...] = ()
    acknowledge: bool = True
    ack_every: int = 1

    def __post_init__(self) -> None:
        if self.ack_every < 1:
            raise ValueError(f'lockstep.ack_every must be >= 1 step, got {self.ack_every}')
        if self.timeout <= 0.0 or self.join_timeout <= 0.0:
            raise ValueError(f'lockstep.timeout and lockstep.join_timeout must be > 0 s, got '
                             f'{self.timeout}, {self.join_timeout}')
        if self.name and self.name in self.peers:
            raise ValueError(f'lockstep.peers must not contain the recorder itself ({self.name!r})')


@dataclass(frozen=True)
class RecorderParams:
    """Every recorder setting (ROS parameters of ``remus-recorder``, dotted for ``lockstep``).

    ``output`` is the MCAP file (replaced only with ``overwrite``); a topic is recorded when it is
    in ``topics`` or matches ``regex`` (``re.fullmatch``), and does not match ``exclude``.
    ``scenario_file`` (YAML) is stored verbatim in the bag's ``remus_sim`` record.
    ``flush_period`` [s, wall] bounds what a SIGKILL can lose (a chunk is closed then, or at
    ``chunk_size`` [bytes]); ``chunk_size`` and ``compression`` are passed to the bag writer.
    ``drain_quiet`` [s] is how long the recorder must see nothing new after a stop request
    before it closes the file (bounded by ``drain_timeout`` [s]).
    """

    output: str = 'run.mcap'
    overwrite: bool = False
    topics: tuple[str, ...] = _CONTRACT_NAMES
    regex: str = ''
    exclude: str = ''
    scenario_file: str = ''
    flush_period: float = 1.0
    chunk_size: int = 768 * 1024
    compression: Literal['zstd', 'lz4', 'none'] = 'zstd'
    drain_quiet: float = 0.3
    drain_timeout: float = 10.0
    lockstep: LockstepParams = field(default_factory=LockstepParams)

    def __post_init__(self) -> None:
        if not self.output:
            raise ValueError('output must name the bag file to write')
        for name in ('flush_period', 'drain_quiet', 'drain_timeout'):
            if getattr(self, name) <= 0.0:
                raise ValueError(f'{name} must be > 0 s, got {getattr(self, name)}')
        if self.chunk_size <= 0:
            raise ValueError(f'chunk_size must be > 0 bytes, got {self.chunk_size}')
        recorded_topics(self)  # raises for a bad regex or exclude
        if not self.topics and not self.regex:
            raise ValueError('nothing to record: topics is empty and regex is not set')


def recorded_topics(params: RecorderParams) -> TopicFilter:
    """The :class:`~remus_mission.recording.topics.TopicFilter` of ``params``."""
    return TopicFilter(frozenset(params.topics), params.regex, params.exclude)


# -- stamps straight from CDR ------------------------------------------------------------------

StampRule = Literal['time', 'array_t', 'none']
"""Where a message's sender stamp is: ``time``, the first field is a ``builtin_interfaces/Time``
or a ``std_msgs/Header`` (both start with sec, nanosec); ``array_t``, a contract
``Float64MultiArray`` whose ``data[0]`` is ``t`` [s]; ``none``, no stamp."""

_TIME_FIELDS = frozenset({'builtin_interfaces/Time', 'builtin_interfaces/msg/Time', 'time',
                          'std_msgs/Header', 'std_msgs/msg/Header', 'Header'})
_ARRAY_T_TOPICS = frozenset({c.STATE_NED.name, c.NAV_STATE_NED.name, c.DEBUG.name})
_ENDIAN = {0: '>', 1: '<'}  # CDR_BE, CDR_LE (the second byte of the encapsulation header)


def stamp_rule(topic: str, type_name: str, definition: str) -> StampRule:
    """The :data:`StampRule` of ``topic`` from its type and ``ros2msg`` ``definition`` text."""
    if topic in _ARRAY_T_TOPICS and type_name == 'std_msgs/msg/Float64MultiArray':
        return 'array_t'
    for line in definition.split('\n'):
        text = line.split('#', 1)[0].strip()
        if not text or '=' in text:  # blank, comment or constant
            continue
        if text.startswith('=' * 8):
            break
        return 'time' if text.split()[0] in _TIME_FIELDS else 'none'
    return 'none'


def _endian(data: bytes) -> str | None:
    return _ENDIAN.get(data[1]) if len(data) >= 4 and data[0] == 0 else None


_LATEST_T = 9.2e9
"""[s] below 2**63 ns: the latest stamp an MCAP log time (uint64 ns) and a message's time share."""


def read_stamp(rule: StampRule, data: bytes) -> int | None:
    """The sender's stamp [ns] of the CDR message ``data``; None without one, if ``data`` is
    too short, or if the stamp is no time a bag can hold (negative, NaN, infinite): such a
    message is still recorded, at the time it arrived. A zero stamp is a stamp (the first state
    is stamped 0)."""
    if rule == 'none':
        return None
    if rule == 'array_t':
        t = read_array_t(data)
        return c.stamp_ns(t) if t is not None and 0.0 <= t < _LATEST_T else None
    end = _endian(data)
    if end is None or len(data) < 12:
        return None
    sec, nanosec = struct.unpack_from(end + 'iI', data, 4)
    return int(sec * 1_000_000_000 + nanosec) if sec >= 0 else None


def read_array_t(data: bytes) -> float | None:
    """``data[0]`` of a CDR ``std_msgs/msg/Float64MultiArray`` (any layout), None if empty or
    malformed."""
    try:
        values = cdr.read_float64_array(data)
    except (cdr.CdrError, struct.error):
        return None
    return float(values[0]) if values else None


def read_frame_id(data: bytes) -> str | None:
    """``frame_id`` of a CDR ``std_msgs/msg/Header`` (the lockstep ack's participant name)."""
    try:
        return cdr.read_header(data)[1]
    except (cdr.CdrError, struct.error, UnicodeDecodeError):
        return None


# -- the lockstep gate -------------------------------------------------------------------------

def ack_key(participant: str) -> str:
    """The gate's key for an acknowledgement by ``participant``."""
    return f'ack:{participant}'


@dataclass(frozen=True)
class GatePlan:
    """What one step needs before the recorder acknowledges it (keys: topic names and
    :func:`ack_key` of each peer). ``ping_period`` None: contacts are not awaited;
    ``per_clock`` is awaited on the states :func:`~remus_msgs_py.lockstep.clock_due` names."""

    trigger: str
    per_step: frozenset[str]
    per_ping: frozenset[str]
    ping_period: float | None
    per_clock: frozenset[str] = frozenset()
    clock_interval: float = 0.0

    @property
    def topics(self) -> frozenset[str]:
        """Every topic the plan awaits (acks excluded)."""
        return frozenset(k for k in self.per_step | self.per_ping | self.per_clock | {self.trigger}
                         if not k.startswith('ack:'))

    def without(self, keys: Iterable[str]) -> GatePlan:
        """The plan no longer awaiting ``keys`` (after a timeout)."""
        gone = frozenset(keys)
        return replace(self, per_step=self.per_step - gone, per_ping=self.per_ping - gone,
                       per_clock=self.per_clock - gone)


def gate_plan(params: LockstepParams, recorded: Iterable[str]) -> GatePlan | None:
    """The plan for ``params`` given the recorded topic names; None when the recorder does not
    acknowledge (no name, ``acknowledge`` off) or does not record the trigger topic."""
    names = frozenset(recorded)
    if not params.name or not params.acknowledge or params.trigger not in names:
        return None
    per_step = (frozenset(params.per_step) & names) - {params.trigger}
    per_step |= {ack_key(p) for p in params.peers}
    per_ping = frozenset(params.per_ping) & names
    period = params.ping_period if params.ping_period >= 0.0 else None
    per_clock = (frozenset(params.per_clock) & names) - {params.trigger}
    return GatePlan(params.trigger, per_step, per_ping if period is not None else frozenset(),
                    period, per_clock, params.clock_interval)


def join_topics(params: LockstepParams, recorded: Iterable[str]) -> frozenset[str]:
    """Topics that must have a matched publisher before the recorder joins the handshake."""
    if not params.name:
        return frozenset()
    return frozenset(recorded) & (frozenset(params.per_step) | frozenset(params.per_ping)
                                  | frozenset(params.per_clock) | frozenset(params.at_start)
                                  | {params.trigger})


@dataclass(frozen=True)
class StepGate:
    """The gate between steps: ``open`` the stamp [ns] being waited for and what it still
    misses; ``early`` what arrived for stamps not opened yet; ``acked`` the last stamp
    acknowledged (-1: none); ``next_ping`` [s] as in the runner (None before the first state)."""

    open: tuple[tuple[int, frozenset[str]], ...] = ()
    early: Mapping[int, frozenset[str]] = field(default_factory=dict)
    acked: int = -1
    next_ping: float | None = None


def gate_receive(plan: GatePlan, gate: StepGate, key: str, ns: int | None,
                 t: float | None = None) -> tuple[StepGate, tuple[int, ...]]:
    """Take one message (topic name or :func:`ack_key`) stamped ``ns``; return the new gate and
    the stamps to acknowledge now, oldest first.

    The trigger with a new stamp opens the step (``t`` [s] is the state's time for the ping
    rule); the trigger with an acknowledged stamp is a re-send and is acknowledged again, as
    every lockstep participant answers a repeated state. Other messages complete the open step
    with their stamp or wait in ``early``; stale stamps and unknown keys are ignored.
    """
    if ns is None:
        return gate, ()
    if key == plan.trigger:
        if ns <= gate.acked:
            return gate, (ns,)
        if any(s == ns for s, _ in gate.open):
            return gate, ()
        expected = plan.per_step
        if plan.per_clock and (t is None or clock_due(t, plan.clock_interval)):
            expected = expected | plan.per_clock
        next_ping = gate.next_ping
        if plan.ping_period is not None and t is not None and ping_due(t, next_ping):
            expected = expected | plan.per_ping
            next_ping = t + plan.ping_period
        early = dict(gate.early)
        missing = expected - early.pop(ns, frozenset())
        early = {s: k for s, k in early.items() if s > ns}
        gate = replace(gate, open=gate.open + ((ns, missing),), early=early, next_ping=next_ping)
        return _release(gate)
    if key not in plan.per_step and key not in plan.per_ping and key not in plan.per_clock:
        return gate, ()
    if any(s == ns for s, _ in gate.open):
        opened = tuple((s, m - {key}) if s == ns else (s, m) for s, m in gate.open)
        return _release(replace(gate, open=opened))
    if ns > gate.acked:
        early = dict(gate.early)
        early[ns] = early.get(ns, frozenset()) | {key}
        return replace(gate, early=early), ()
    return gate, ()


def gate_expire(plan: GatePlan, gate: StepGate) -> tuple[GatePlan, StepGate, tuple[int, ...],
                                                          frozenset[str]]:
    """Give up on what the oldest open step misses: the plan without those keys, the gate, the
    stamps to acknowledge and the keys dropped (for the log)."""
    if not gate.open:
        return plan, gate, (), frozenset()
    dropped = gate.open[0][1]
    plan = plan.without(dropped)
    opened = tuple((s, m - dropped) for s, m in gate.open)
    gate, acks = _release(replace(gate, open=opened))
    return plan, gate, acks, dropped


def _release(gate: StepGate) -> tuple[StepGate, tuple[int, ...]]:
    """Acknowledge complete steps from the oldest until one is incomplete (acks go in order)."""
    acks: list[int] = []
    opened = list(gate.open)
    while opened and not opened[0][1]:
        acks.append(opened.pop(0)[0])
    if not acks:
        return gate, ()
    return replace(gate, open=tuple(opened), acked=max(gate.acked, acks[-1])), tuple(acks)


# -- the drain ---------------------------------------------------------------------------------

COMPLETE_QUIET_S = 0.1
"""[s] The drain's quiet period once every step is complete but the mission's end is not known
(:func:`drain_quiet_needed`)."""


def drain_quiet_needed(drain_quiet: float, plan: GatePlan | None, gate: StepGate,
                       mission_ended: bool) -> float:
    """Seconds with nothing new that end a stopped recorder's drain.

    ``drain_quiet`` in general: nothing tells the recorder what is still on its way. A lockstep
    participant none of whose steps is incomplete (every state taken has all its messages, no
    answer waits for its state) knows every per-step message sent before the stop is in; what
    else a run publishes (path, obstacles, status) goes out before its last step's answers, so
    :data:`COMPLETE_QUIET_S` covers it. Once it also holds the mission's final status
    (``mission_ended``: ``complete`` or ``aborted``, published before ``mission.json`` is
    written, and ``remus-sim run`` stops the recorder only after reading that file), nothing of
    the run can still be coming and the drain ends at once (0.0)."""
    if plan is not None and not gate.open and not gate.early:
        return 0.0 if mission_ended else min(drain_quiet, COMPLETE_QUIET_S)
    return drain_quiet


# -- loss accounting ---------------------------------------------------------------------------

@dataclass
class StreamCount:
    """Messages of one writer: received count, first and last publication sequence numbers,
    how many numbers were skipped (lost) and how many arrived out of order or twice."""

    count: int = 0
    first: int = 0
    last: int = 0
    missing: int = 0
    disordered: int = 0

    def as_text(self) -> str:
        return (f'count={self.count} first_seq={self.first} last_seq={self.last} '
                f'missing={self.missing} disordered={self.disordered}')


class SequenceLedger:
    """Per-writer counts from the DDS publication sequence number of each message.

    A stream is a topic, or for :data:`~remus_msgs_py.contract.ACK` (one writer per participant)
    the topic and the participant. A writer numbers its samples 1, 2, ...; a skipped number is a
    message that this recorder never received. ``first > 1`` means the recorder joined after the
    writer had published (only a transient-local topic then delivers its last samples).
    """

    def __init__(self) -> None:
        self._streams: dict[str, StreamCount] = {}

    def note(self, stream: str, seq: int | None) -> None:
        s = self._streams.get(stream)
        if s is None:
            s = self._streams[stream] = StreamCount()
        s.count += 1
        if not seq:
            return
        if s.first == 0:
            s.first = s.last = seq
        elif seq > s.last:
            s.missing += seq - s.last - 1
            s.last = seq
        else:
            s.disordered += 1

    @property
    def streams(self) -> Mapping[str, StreamCount]:
        return dict(self._streams)

    @property
    def missing(self) -> int:
        """Messages known lost, all streams."""
        return sum(s.missing for s in self._streams.values())


def offered_from_spec(spec: c.QosSpec) -> OfferedQos:
    """The contract QoS as an offered profile (used when no publisher is known yet)."""
    return OfferedQos(history=spec.history, depth=spec.depth, reliability=spec.reliability,
                      durability=spec.durability)
