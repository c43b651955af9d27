"""``remus-recorder``: record a live remus-sim graph (or any ROS 2 graph) to an MCAP bag.

Messages are taken as serialised CDR bytes and written unchanged (:mod:`remus_mission.recording.bag`);
the publish time is the sender's stamp read from those bytes. The log time, with
``use_sim_time`` (the default in ``remus-sim run``), is that stamp too, or for an unstamped
message the simulation time of the latest ``/clock`` or state the recorder has received; without
it, the system time.

Nothing is lost, by construction:

* every subscription is reliable with ``keep_all`` history, so a sample the DDS layer has
  received stays queued until the recorder takes it;
* the recorder takes messages with its own wait-set loop (about 8x the rate of rclpy's
  ``SingleThreadedExecutor``, see ``bench/bench_recorder.py``), a whole batch per wake-up,
  merged in DDS receive order so an unstamped message gets the simulation time current when
  it arrived;
* in lockstep (``lockstep.name`` set and listed in the dynamics' ``lockstep.participants``) it
  acknowledges state x_i only after it holds every message of step i it expects
  (:class:`remus_mission.recording.recorder.StepGate`), so no publisher can get more than one step ahead
  of the recorder and no bounded writer history can overwrite a sample it has not delivered;
* on SIGINT/SIGTERM it keeps taking until the graph has been quiet for ``drain_quiet`` seconds,
  then finalises the file; on SIGKILL the chunks flushed every ``flush_period`` survive
  (``remus-sim bag recover``).

The loop does not run an rclpy executor, so the node offers no parameter services (it is
created with ``start_parameter_services=False``); it is configured at start-up only.
"""
from __future__ import annotations

import math
import signal
import sys
import time
from dataclasses import dataclass
from operator import itemgetter
from pathlib import Path
from typing import Any, Callable, Sequence

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

import remus_msgs_py.contract as c
import remus_msgs_py.cdr as cdr
import remus_msgs_py.tf as tf
from remus_msgs_py.cdr import CdrError
from remus_msgs_py.process import exit_now, prepare, process_age
from remus_msgs_py.params import ConfigError, build, to_mapping
from remus_msgs_py.ros.qos import profile, topic_profile
from remus_msgs_py.ros.nodes import help_requested, startup_line, usage
from remus_msgs_py.ros.rosparams import flatten, unflatten
from remus_msgs_py.ros.msgtypes import message_class

from .bag import BagError, BagWriter, OfferedQos, message_definition
from .recorder import (GatePlan, RecorderParams, SequenceLedger, StampRule, StepGate, recorded_topics,
                       ack_key, gate_expire, gate_plan, gate_receive, join_topics,
                       offered_from_spec, TF_QOS, drain_quiet_needed,
                       read_array_t, read_frame_id, read_stamp, stamp_rule)

__all__ = ['Recorder', 'StopFlag', 'main', 'message_class', 'offered_qos']

NODE_NAME = 'remus_recorder'
SUMMARY_RECORD = 'remus_recorder'
"""MCAP metadata record written at close: per-writer counts and sequence gaps."""
_GRAPH_POLL_S = 0.5
_TIME_SOURCES = frozenset((c.CLOCK.name, c.STATE_NED.name, c.STATE.name))
"""Whose stamps set the recorder's simulation time for unstamped messages: /clock and the
dynamics' states (the dynamics may publish /clock less often than a state)."""
_JOIN_SETTLE_S = 0.2
"""[s] between the last awaited publisher matching and the join: matching is seen from the
reader's side, and the writer learns of the reader from the same EDP exchange a little later; a
message published in between would be lost. Not shorter in lockstep either: the dynamics re-sends
only the step it awaits, never an older one a lagging recorder missed (0.05 s stalled a fresh
clone's demo run at its first step)."""
_NAMED_ONLY = c.TOPICS3D + c.TOPICS_IMAGE + c.TOPICS_NAV
"""Contract topics a run adds only in some set-ups (3-D, sonar image, navigation estimate)."""
_CONTRACT = frozenset(t.name for t in c.TOPICS + _NAMED_ONLY)


@dataclass
class _Feed:
    """One subscription: the topic, its type and how to read its stamp."""

    topic: str
    type_name: str
    msg_type: Any
    sub: Any
    rule: StampRule
    recorded: bool
    registered: bool = False


def _mission_status(data: bytes, msg_type: Any) -> tuple[str, float | None]:
    """The ``state`` and ``t`` [s] values of a serialised mission status: ('', None) for what has
    none or does not parse (a foreign status must not end the drain early). ``t`` is when the
    state that caused the status was: its log time with sim time, so it does not depend on
    whether that state or the status reached the recorder first."""
    from rclpy.serialization import deserialize_message
    try:
        values = {kv.key: kv.value for kv in deserialize_message(data, msg_type).values}
    except Exception:  # noqa: BLE001 - any undecodable status is just not an end
        return '', None
    try:
        t: float | None = float(values.get('t', ''))
    except ValueError:
        t = None
    if t is not None and not (math.isfinite(t) and 0.0 <= t < 9.2e9):
        t = None
    return values.get('state', ''), t


class StopFlag:
    """Set by SIGINT/SIGTERM; a second signal also sets :attr:`urgent` (skip the drain)."""

    def __init__(self) -> None:
        self.requested = False
        self.urgent = False

    def install(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)

    def _handle(self, signum: int, frame: object) -> None:
        self.urgent = self.requested
        self.requested = True

    def __call__(self) -> bool:
        return self.requested


def _policy_name(value: Any) -> str:
    return str(getattr(value, 'name', value)).lower()


def offered_qos(qos: QoSProfile) -> OfferedQos:
    """A publisher's QoS from the ROS graph as the bag layer's :class:`OfferedQos`."""
    limit = 9_223_372_036_854_775_807
    return OfferedQos(
        history=_policy_name(qos.history),  # type: ignore[arg-type]
        depth=int(qos.depth), reliability=_policy_name(qos.reliability),  # type: ignore[arg-type]
        durability=_policy_name(qos.durability),  # type: ignore[arg-type]
        liveliness=_policy_name(qos.liveliness),  # type: ignore[arg-type]
        deadline_ns=min(qos.deadline.nanoseconds, limit),
        lifespan_ns=min(qos.lifespan.nanoseconds, limit),
        liveliness_lease_duration_ns=min(qos.liveliness_lease_duration.nanoseconds, limit),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions))


class Recorder(Node):
    """Subscribes raw to the selected topics and writes what arrives to one MCAP bag."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, start_parameter_services=False)
        from rcl_interfaces.msg import ParameterDescriptor
        desc = ParameterDescriptor(dynamic_typing=True)
        defaults = flatten(to_mapping(RecorderParams()))
        values = {}
        for name, default in defaults.items():
            value = self.declare_parameter(name, default, desc).value
            values[name] = list(value) if isinstance(value, (list, tuple)) else (
                [] if value is None and isinstance(default, list) else value)
        self.params = build(RecorderParams, unflatten(values), 'remus-recorder parameters')
        self._sim_time = bool(self.get_parameter('use_sim_time').value)
        p = self.params
        scenario = ''
        if p.scenario_file:
            try:
                scenario = Path(p.scenario_file).read_text(encoding='utf-8')
            except OSError as exc:
                raise ConfigError(p.scenario_file, '', f'cannot read scenario file '
                                  f'({exc.strerror})') from None
        self._filter = recorded_topics(p)
        self._writer = BagWriter(
            p.output, scenario_yaml=scenario, overwrite=p.overwrite, chunk_size=p.chunk_size,
            compression=p.compression,
            flush_interval_ns=None,  # chunks close at chunk_size and every flush_period (wall),
            # not per second of log time: a lockstep run's simulated seconds made ~4 KB chunks,
            # each ~1 KB of index the writer holds to the end (bench/bench_soak.py)
            extra_metadata={'recorder': NODE_NAME, 'lockstep_participant': p.lockstep.name,
                            'clock': 'sim' if self._sim_time else 'system'})
        self._feeds: list[_Feed] = []
        self._known: set[str] = set()
        self._waitset: Any = None
        self._ledger = SequenceLedger()
        self._now_ns = 0
        self._last_flush = time.monotonic()
        self._written_since_flush = 0
        self._last_poll = 0.0
        self._dropped: set[str] = set()
        self._closed = False
        self._mission_ended = False  # the last mission status taken says complete or aborted
        for topic in c.TOPICS + _NAMED_ONLY:  # those only when named (a vertical run's, ...)
            if self._filter(topic.name):
                self._subscribe(topic.name, topic.type, self._contract_qos(topic), True)
        if self._sim_time and not self._filter(c.CLOCK.name):
            self._subscribe(c.CLOCK.name, c.CLOCK.type, self._contract_qos(c.CLOCK), False)
        self._tf_topics = [n for n in (tf.TF, tf.TF_STATIC) if self._filter(n)]
        self._known |= set(self._tf_topics)  # written from the state, never subscribed to
        self._tf_registered: set[str] = set()
        self._tf_errors = 0
        if self._tf_topics and not self._filter(c.STATE.name):
            self._subscribe(c.STATE.name, c.STATE.type, self._contract_qos(c.STATE), False)
        self._plan: GatePlan | None = gate_plan(p.lockstep, [f.topic for f in self._feeds
                                                              if f.recorded])
        self._gate = StepGate()
        self._open_since: float | None = None
        self._ack_pub: Any = None
        self._acked_ns = -1  # newest stamp acknowledged
        self._held_ns, self._held = -1, 0  # newest completed but not yet acknowledged, how many
        self._join = join_topics(p.lockstep, [f.topic for f in self._feeds if f.recorded])
        self._join_pending = bool(p.lockstep.name)
        self._matched_at: float | None = None
        self._started = time.monotonic()
        if p.lockstep.name and p.lockstep.acknowledge and self._plan is None:
            self.get_logger().warning(
                f'lockstep.name {p.lockstep.name!r} set but {p.lockstep.trigger} is not '
                'recorded: not acknowledging any step')
        self._wants_discovery = bool(p.regex) or any(
            name not in _CONTRACT for name in p.topics)
        self.get_logger().info(
            f'recording {len(self._feeds)} topics to {p.output}'
            + (f' (lockstep participant {p.lockstep.name!r})' if self._plan else '')
            + (f' (present as {p.lockstep.name!r}, not acknowledging)'
               if p.lockstep.name and not self._plan else ''))

    # -- subscriptions ---------------------------------------------------------------------

    @staticmethod
    def _contract_qos(topic: c.Topic) -> QoSProfile:
        spec = topic.qos
        return profile(c.QosSpec(spec.reliability, spec.durability, 'keep_all', spec.depth))

    def _subscribe(self, name: str, type_name: str, qos: QoSProfile, recorded: bool) -> None:
        try:
            msg_type = message_class(type_name)
            definition = message_definition(type_name)
        except (ImportError, AttributeError, ValueError, BagError) as exc:
            self.get_logger().warning(f'{name}: cannot record type {type_name} ({exc}); skipped')
            self._known.add(name)
            return
        sub = self.create_subscription(msg_type, name, lambda *_: None, qos, raw=True)
        self._feeds.append(_Feed(name, type_name, msg_type, sub,
                                 stamp_rule(name, type_name, definition), recorded))
        self._known.add(name)
        self._waitset = None

    def _discover(self) -> None:
        """Subscribe to matching topics that have appeared, with a QoS their publishers offer
        (reliable/transient-local only if all of them are), as ``ros2 bag record`` adapts."""
        for name, types in self.get_topic_names_and_types():
            if name in self._known or not self._filter(name):
                continue
            infos = self.get_publishers_info_by_topic(name)
            if not infos:
                continue
            if len(types) != 1:
                self.get_logger().warning(f'{name}: several types {types}; skipped')
                self._known.add(name)
                continue
            reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
            latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for i in infos)
            qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1,
                             reliability=ReliabilityPolicy.RELIABLE if reliable
                             else ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                             else DurabilityPolicy.VOLATILE)
            self._subscribe(name, types[0], qos, True)

    def _write_tf(self, state: bytes, log_ns: int) -> None:
        """``/tf`` (``map -> base_link``) from one Odometry, ``/tf_static`` once, at its time."""
        try:
            pose = tf.odometry_transform(state)
        except CdrError as exc:
            self._tf_errors += 1
            if self._tf_errors <= 3:
                self.get_logger().warning(f'{c.STATE.name}: no tf written for a bad state: {exc}')
            return
        for name in self._tf_topics:
            if name in self._tf_registered:
                continue
            self._writer.add_topic(name, tf.TF_TYPE, [offered_from_spec(TF_QOS[name])])
            self._tf_registered.add(name)
            if name == tf.TF_STATIC:
                self._writer.write(name, tf.tf_message([tf.base_to_sonar(pose.ns)]), log_ns, pose.ns)
        if tf.TF in self._tf_registered:
            self._writer.write(tf.TF, tf.tf_message([pose]), log_ns, pose.ns)
        self._written_since_flush += 1

    def _register(self, feed: _Feed) -> None:
        """Add the bag channel, with the QoS the topic's publishers offer now (rosbag2's
        ``offered_qos_profiles``; the contract's QoS if none is known)."""
        try:
            offered = [offered_qos(i.qos_profile)
                       for i in self.get_publishers_info_by_topic(feed.topic)]
        except BagError:
            offered = []
        if not offered:
            try:
                offered = [offered_from_spec(c.topic_by_name(feed.topic).qos)]
            except KeyError:
                pass
        self._writer.add_topic(feed.topic, feed.type_name, offered)
        feed.registered = True

    # -- the loop --------------------------------------------------------------------------

    def spin_once(self, timeout_ns: int, sent_before_ns: int | None = None) -> int:
        """Wait up to ``timeout_ns`` for messages, take every queued one, process them in DDS
        receive order; return how many were taken (with ``sent_before_ns``, how many of them
        their publishers sent before that system time [ns])."""
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        if self._waitset is None:
            self._waitset = _rclpy.WaitSet(len(self._feeds), 0, 0, 0, 0, 0,
                                           self.context.handle)
        ws = self._waitset
        ws.clear_entities()
        for feed in self._feeds:
            ws.add_subscription(feed.sub.handle)
        ws.wait(timeout_ns)
        ready = set(ws.get_ready_entities('subscription'))
        batch: list[tuple[int, int, _Feed, bytes, dict[str, Any]]] = []
        order = 0
        for feed in self._feeds:
            handle = feed.sub.handle
            if handle.pointer not in ready:
                continue
            with handle:
                while (taken := handle.take_message(feed.msg_type, True)) is not None:
                    data, info = taken
                    batch.append((info['received_timestamp'], order, feed, data, info))
                    order += 1
        batch.sort(key=itemgetter(0, 1))
        for _, _, feed, data, info in batch:
            self._process(feed, data, info['publication_sequence_number'])
        if sent_before_ns is None:
            return len(batch)
        return sum(1 for *_, info in batch if info['source_timestamp'] < sent_before_ns)

    def _process(self, feed: _Feed, data: bytes, seq: int | None) -> None:
        stamp = read_stamp(feed.rule, data)
        if stamp is not None and feed.topic in _TIME_SOURCES:
            self._now_ns = stamp
        caused_ns = None  # a mission status: the time of the state that caused it (STATUS_KEYS)
        if feed.topic == c.STATUS.name:
            state, t = _mission_status(data, feed.msg_type)
            self._mission_ended = state in c.MISSION_ENDED
            caused_ns = None if t is None else c.stamp_ns(t)
        if self._sim_time:  # the simulation time the message belongs to: its stamp, else now
            log_ns = stamp if stamp is not None else caused_ns if caused_ns is not None else self._now_ns
        else:
            log_ns = time.time_ns()
        participant = read_frame_id(data) if feed.topic == c.ACK.name else None
        if feed.recorded:
            if not feed.registered:
                self._register(feed)
            self._writer.write(feed.topic, data, log_ns, stamp if stamp is not None else log_ns)
            self._written_since_flush += 1
            self._ledger.note(feed.topic if participant is None
                              else f'{feed.topic}#{participant}', seq)
        if feed.topic == c.STATE.name and self._tf_topics:
            self._write_tf(data, log_ns)
        if self._plan is not None:
            if participant is not None:
                key = ack_key(participant)
            else:
                key = feed.topic
            t = None
            if key == self._plan.trigger and stamp is not None:
                t = read_array_t(data) if feed.rule == 'array_t' else stamp / 1e9
            self._gate, acks = gate_receive(self._plan, self._gate, key, stamp, t)
            self._acknowledge(acks)

    def _join_when_matched(self, now: float) -> None:
        """Create the ack publisher once every awaited topic has a matched publisher or will not
        get one (:meth:`_not_coming`) and ``_JOIN_SETTLE_S`` has passed (discovery completes
        both ways), or after the timeout."""
        unmatched = [f.topic for f in self._feeds
                     if f.topic in self._join and f.sub.get_publisher_count() < 1]
        not_coming = self._not_coming(unmatched)
        missing = [t for t in unmatched if t not in not_coming]
        if missing:
            self._matched_at = None
            if now - self._started < self.params.lockstep.join_timeout:
                return
            self.get_logger().warning(
                f'joining the lockstep without publishers on {", ".join(sorted(missing))} after '
                f'{self.params.lockstep.join_timeout} s; not waiting for them')
            if self._plan is not None:  # e.g. a foreign autopilot without the debug topic
                self._plan = self._plan.without(missing)
            self._dropped |= set(missing)
        elif self._matched_at is None:
            self._matched_at = now
            return
        elif now - self._matched_at < _JOIN_SETTLE_S:
            return
        if not_coming:
            self.get_logger().info(
                f'not waiting for {", ".join(sorted(not_coming))}: published by '
                f'{", ".join(sorted({c.topic_by_name(t).publisher for t in not_coming}))}, which '
                'this run does not start, and its stand-in does not publish them')
            if self._plan is not None:
                self._plan = self._plan.without(not_coming)
            self._dropped |= set(not_coming)
        from std_msgs.msg import Header
        self._ack_pub = self.create_publisher(Header, c.ACK.name, topic_profile(c.ACK))
        self._join_pending = False
        self.get_logger().info(f'joined the lockstep as {self.params.lockstep.name!r}'
                               + ('' if self._plan else ' (present only, no acks)'))

    def _not_coming(self, unmatched: Sequence[str]) -> list[str]:
        """Of the awaited ``unmatched`` topics, those of a publisher the run does not start
        (``lockstep.absent``) whose stand-in is up (another topic of that publisher has a
        matched publisher) and does not publish them."""
        absent = set(self.params.lockstep.absent)
        if not absent:
            return []
        up = {c.topic_by_name(f.topic).publisher for f in self._feeds
              if f.recorded and f.topic in _CONTRACT and f.sub.get_publisher_count() > 0}
        return [t for t in unmatched
                if t in _CONTRACT and c.topic_by_name(t).publisher in absent & up]

    def _acknowledge(self, stamps: Sequence[int]) -> None:
        """Publish acks for ``stamps`` (oldest first): re-acks of re-sent states at once, new
        completions every ``ack_every`` steps as one cumulative ack of the newest."""
        every = self.params.lockstep.ack_every
        for ns in stamps:
            if ns <= self._acked_ns:
                self._publish_ack(ns)
            else:
                self._held_ns, self._held = ns, self._held + 1
        if self._held >= every:
            self._release_held()
        if self._gate.open:
            if self._open_since is None or stamps:
                self._open_since = time.monotonic()
        else:
            self._open_since = None

    def _release_held(self) -> None:
        if self._held:
            self._publish_ack(self._held_ns)
            self._acked_ns, self._held = self._held_ns, 0

    def _publish_ack(self, ns: int) -> None:
        if self._ack_pub is not None:  # not joined: the dynamics cannot have started without us
            self._ack_pub.publish(cdr.header(ns, self.params.lockstep.name))

    def _housekeeping(self) -> None:
        now = time.monotonic()
        if self._join_pending:
            self._join_when_matched(now)
        if self._written_since_flush and now - self._last_flush >= self.params.flush_period:
            self._writer.flush()
            self._written_since_flush = 0
            self._last_flush = now
        elif not self._written_since_flush:
            self._last_flush = now
        if (self._plan is not None and self._open_since is not None
                and now - self._open_since >= self.params.lockstep.timeout):
            self._plan, self._gate, acks, dropped = gate_expire(self._plan, self._gate)
            self.get_logger().warning(
                f'step {self._gate.acked * 1e-9:.4f} s: no {", ".join(sorted(dropped))} within '
                f'{self.params.lockstep.timeout} s; no longer waiting for them')
            self._dropped |= dropped
            self._acknowledge(acks)
        if self._wants_discovery and now - self._last_poll >= _GRAPH_POLL_S:
            self._last_poll = now
            self._discover()

    def record(self, stop: Callable[[], bool], urgent: Callable[[], bool] = lambda: False
               ) -> None:
        """Record until ``stop()``; then drain until ``drain_quiet`` s pass with nothing new
        sent before the stop (at most ``drain_timeout`` s, or until ``urgent()``). What was sent
        after the stop is still written if it comes, but does not keep the drain going: a
        publisher outside the run that never pauses (a sensor driver) would, until
        ``drain_timeout``."""
        while not stop():
            # a stop request is seen when the wait returns (the signal handler runs then): at
            # most 20 ms late when idle; joining, the check comes every 10 ms
            wait = 5_000_000 if self._held else 10_000_000 if self._join_pending else 20_000_000
            if not self.spin_once(wait):
                self._release_held()  # nothing new: whatever completed is acknowledged now
            self._housekeeping()
        p = self.params
        stopped_ns = time.time_ns()
        start = quiet_since = time.monotonic()
        while not urgent():
            needed = self._quiet_needed()
            taken = self.spin_once(int(min(p.drain_quiet, 0.05, needed) * 1e9), stopped_ns)
            now = time.monotonic()
            if taken:
                quiet_since = now
            elif now - quiet_since >= needed or now - start >= p.drain_timeout:
                break
            self._housekeeping()

    def _quiet_needed(self) -> float:
        """Seconds with nothing new that end the drain (:func:`.recorder.drain_quiet_needed`)."""
        return drain_quiet_needed(self.params.drain_quiet, self._plan, self._gate,
                                  self._mission_ended)

    def close(self) -> None:
        """Register topics that never had a message, write the summary record, finalise the bag.
        Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        writer = self._writer
        with writer:
            for feed in self._feeds:
                if feed.recorded and not feed.registered:
                    self._register(feed)
            streams = self._ledger.streams
            summary = {name: s.as_text() for name, s in sorted(streams.items())}
            summary['messages'] = str(writer.message_count)
            summary['missing'] = str(self._ledger.missing)
            summary['not_awaited'] = ','.join(sorted(self._dropped))
            writer.add_metadata(SUMMARY_RECORD, summary)
        lost = self._ledger.missing
        (self.get_logger().error if lost else self.get_logger().info)(
            f'wrote {writer.message_count} messages on {len(streams)} streams to '
            f'{writer.path} ({lost} known lost'
            + (': gaps in ' + ', '.join(n for n, s in sorted(streams.items()) if s.missing)
               if lost else '') + ')')

    @property
    def lost(self) -> int:
        """Messages known lost (gaps in the publishers' sequence numbers)."""
        return self._ledger.missing


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``remus-recorder``: record until SIGINT/SIGTERM, then finalise.

    rclpy's own signal handlers are not installed: they shut the context down at once, which
    would lose what is still queued; the recorder drains first, then shuts down. Exit codes:
    0 done, 1 the bag could not be written, 2 bad parameters or the output exists, 4 the bag is
    finalised but messages were lost (gaps in the publishers' sequence numbers: only possible
    when the recorder does not take part in the lockstep and was starved longer than the DDS
    buffers last), so a lossy recording never passes silently. Called without ``args`` (the
    console script) it ends the process with that code (:func:`remus_msgs_py.process.exit_now`);
    with them it returns the code.
    """
    age = process_age()
    t_main = time.monotonic()
    argv = list(sys.argv if args is None else args)
    if help_requested(argv):
        print(usage(Recorder, argv[0] if argv else 'remus-recorder'))
        return 0
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    stop = StopFlag()
    stop.install()
    prepare()
    rclpy.init(args=argv,
               signal_handler_options=SignalHandlerOptions.NO)
    t_init = time.monotonic()
    node = None
    code = 0
    try:
        node = Recorder()
        node.get_logger().info(startup_line(age, t_main, t_init))
        node.record(stop, lambda: stop.urgent)
    except (ConfigError, ValueError) as exc:
        print(f'remus-recorder: error: {exc}', file=sys.stderr)
        code = 2
    except BagError as exc:
        print(f'remus-recorder: error: {exc}', file=sys.stderr)
        code = 2 if node is None else 1
    finally:
        if node is not None:
            try:
                node.close()
                if node.lost and code == 0:
                    code = 4
            except BagError as exc:
                print(f'remus-recorder: error: {exc}', file=sys.stderr)
                code = 1
            node.destroy_node()
        rclpy.try_shutdown()
    if args is None:  # the console script: this is the process's main, end it now
        exit_now(code)
    return code


if __name__ == '__main__':
    sys.exit(main())
