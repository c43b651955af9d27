"""The player: publish a bag's recorded topics into a live graph (``remus-sim replay``).

Messages go out as the recorded CDR bytes (no deserialisation) on publishers with the QoS the
recorded publishers offered (:func:`remus_mission.recording.bag.playback_qos`: a transient-local topic
stays transient-local, so a node started later still gets the mission path), in the order and
at the times :mod:`remus_mission.recording.replay` plans; ``/clock`` is driven from the bag, so nodes
running ``use_sim_time`` see the recorded time.

``wait_for`` turns the replay into a lockstep driver for a node under test: after each step
that holds a message on ``answer_to`` (default the lossless state), the player waits until a
message stamped like it arrives on ``wait_for`` (e.g. a fresh remus-autopilot's rudder) before
the next step, so the node never falls behind and the replay is deterministic at any rate. While
it waits it re-publishes the step's messages every ``resend_period``, as the dynamics does in a
lockstep run (docs/contract.md): a message sent before the node's subscription matched is
silently dropped, and the node answers a repeated stamp with its cached answer. Transient-local
topics are not re-sent (a late subscriber gets them from the publisher's history, and a
repeated mission would restart it).
"""
from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

import remus_msgs_py.contract as c
from remus_msgs_py.process import prepare
from remus_msgs_py.ros.msgtypes import message_class
from remus_msgs_py.ros.qos import topic_profile

from .bag import BagError, BagInfo, OfferedQos, bag_info, iter_raw, message_definition
from .bag import parse_offered_qos, playback_qos
from .recorder import read_stamp, stamp_rule
from .replay import Readers, ReplayOptions, Settle, Step, is_latched, new_matches, plan_steps
from .replay import publisher_gone, select_topics, unmatched

__all__ = ['NodeUnderTestGone', 'Player', 'ReplayReport', 'playable_types', 'replay']

_RELIABILITY = {'reliable': ReliabilityPolicy.RELIABLE, 'best_effort': ReliabilityPolicy.BEST_EFFORT}
_DURABILITY = {'transient_local': DurabilityPolicy.TRANSIENT_LOCAL,
               'volatile': DurabilityPolicy.VOLATILE}


class NodeUnderTestGone(RuntimeError):
    """With ``wait_for``: a state went unanswered and nothing publishes the answer topic."""


@dataclass
class ReplayReport:
    """What a replay did: messages published per (published) topic, topics skipped and why,
    steps whose answer never came (with ``wait_for``), re-sends of a step while waiting for
    its answer, passes played, interrupted or not."""

    published: dict[str, int] = field(default_factory=dict)
    skipped: tuple[tuple[str, str], ...] = ()
    unanswered: list[float] = field(default_factory=list)
    resent: int = 0
    passes: int = 0
    interrupted: bool = False


def playable_types(types: Iterable[str]) -> set[str]:
    """The types among ``types`` whose Python message class imports here."""
    ok = set()
    for type_name in types:
        try:
            message_class(type_name)
        except (ImportError, AttributeError, ValueError):
            continue
        ok.add(type_name)
    return ok


def _qos(profile: OfferedQos) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=profile.depth,
                      reliability=_RELIABILITY.get(profile.reliability, ReliabilityPolicy.RELIABLE),
                      durability=_DURABILITY.get(profile.durability, DurabilityPolicy.VOLATILE))


def _serves(offered: QoSProfile, requested: QoSProfile) -> bool:
    """A publisher offering ``offered`` can match a subscription requesting ``requested``
    (reliability and durability, the policies a recorded profile sets)."""
    if (requested.reliability == ReliabilityPolicy.RELIABLE
            and offered.reliability != ReliabilityPolicy.RELIABLE):
        return False
    return not (requested.durability == DurabilityPolicy.TRANSIENT_LOCAL
                and offered.durability != DurabilityPolicy.TRANSIENT_LOCAL)


def _policy(qos: QoSProfile) -> str:
    return f'{qos.reliability.name.lower()} {qos.durability.name.lower()}'


class Player(Node):
    """Publishes one bag; :meth:`play` runs the replay in the caller's thread."""

    def __init__(self, bag: Path, options: ReplayOptions, *, wait_for: str = '',
                 answer_to: str = c.STATE_NED.name, wait_timeout: float = 5.0,
                 resend_period: float = 0.5, settle: float = 0.5) -> None:
        super().__init__('remus_replay')
        self.bag = bag
        self.options = options
        self.info: BagInfo = bag_info(bag)
        recorded = [(t.name, t.type_name, t.message_encoding) for t in self.info.topics]
        self.selection = select_topics(recorded, options,
                                       playable_types({t for _, t, _ in recorded}))
        self.remap = dict(options.remap)
        self.report = ReplayReport(skipped=self.selection.skipped)
        self.latched: set[str] = set()
        self.pubs: dict[str, Any] = {}
        self._types: dict[str, str] = {}  # published name -> type
        for name, type_name in self.selection.play:
            info = self.info.topic(name)
            where = f'{bag}: {name}'
            offered = parse_offered_qos(info.qos_yaml, where=where) if info.qos_yaml else ()
            qos = playback_qos(offered, depth=max(100, *(q.depth for q in offered), 1))
            if is_latched(info.qos_yaml, where, name):
                self.latched.add(name)
            out = self.remap.get(name, name)
            self.pubs[name] = self.create_publisher(message_class(type_name), out, _qos(qos))
            self._types[out] = type_name
            self.report.published[out] = 0
        self.clock_pub = None  # for the steps without a recorded /clock
        if options.clock:
            self.clock_pub = self.pubs.get(c.CLOCK.name) if options.plays_recorded_clock else None
            if self.clock_pub is None:
                from rosgraph_msgs.msg import Clock
                self.clock_pub = self.create_publisher(Clock, c.CLOCK.name, topic_profile(c.CLOCK))
                self._types[c.CLOCK.name] = c.CLOCK.type
                self.report.published[c.CLOCK.name] = 0
        self.wait_for = wait_for
        self.answer_to = answer_to
        self.wait_timeout = wait_timeout
        self.resend_period = resend_period
        self.settle = settle
        self._answers: set[int] = set()
        self._seen_answerers: set[bytes] = set()  # gids of the wait_for publishers seen
        self._warned: set[tuple[str, str, str]] = set()
        if wait_for:
            if answer_to not in self.pubs:
                raise ValueError(f'{bag}: --answer-to {answer_to} is not among the topics played '
                                 f'({", ".join(sorted(self.pubs)) or "none"})')
            state_type = self.info.topic(answer_to).type_name
            self._state_rule = stamp_rule(answer_to, state_type, message_definition(state_type))
            self._answer_type = self._type_of(wait_for)
            definition = message_definition(self._answer_type)
            self._answer_rule = stamp_rule(wait_for, self._answer_type, definition)
            self.create_subscription(message_class(self._answer_type), wait_for, self._on_answer,
                                     QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1,
                                                reliability=ReliabilityPolicy.RELIABLE), raw=True)

    def _type_of(self, topic: str) -> str:
        try:
            return self.info.topic(topic).type_name
        except BagError:  # not recorded: the contract says what it carries
            pass
        try:
            return c.topic_by_name(topic).type
        except KeyError:
            raise ValueError(f'--wait-for {topic}: neither recorded in {self.bag} nor a contract '
                             f'topic, so its type (and where its stamp is) is unknown; answer on '
                             f'a contract topic such as {c.RUDDER.name}') from None

    def _on_answer(self, data: bytes) -> None:
        ns = read_stamp(self._answer_rule, data)
        if ns is not None:
            self._answers.add(ns)

    # -- playing ---------------------------------------------------------------------------

    def _spin_until(self, executor: Any, deadline: float, done: Callable[[], bool]) -> bool:
        while not done():
            left = deadline - time.monotonic()
            if left <= 0.0:
                return done()
            executor.spin_once(timeout_sec=min(left, 0.05))
        return True

    # -- discovery -------------------------------------------------------------------------

    def outputs(self) -> dict[str, Any]:
        """Every publisher by the name it publishes on, the Clock of the steps without a
        recorded one included."""
        out = {self.remap.get(name, name): pub for name, pub in self.pubs.items()}
        if self.clock_pub is not None:
            out.setdefault(c.CLOCK.name, self.clock_pub)
        return out

    def readers(self) -> list[Readers]:
        """Per published topic: the readers discovered that can match it, and those matched.

        A reader of another type or with a QoS the publisher cannot serve (a transient-local
        reader of a topic recorded volatile) never matches; it is reported once as a warning
        instead of being waited for."""
        me = (self.get_name(), self.get_namespace())
        view = []
        for topic, pub in self.outputs().items():
            discovered = 0
            for info in self.get_subscriptions_info_by_topic(topic):
                if (info.node_name, info.node_namespace) == me:
                    continue
                why = ''
                if info.topic_type != self._types[topic]:
                    why = f'type {info.topic_type}, not {self._types[topic]}'
                elif not _serves(pub.qos_profile, info.qos_profile):
                    why = (f'{_policy(info.qos_profile)} QoS, which the recorded '
                           f'{_policy(pub.qos_profile)} one cannot serve')
                if not why:
                    discovered += 1
                    continue
                key = (topic, info.node_namespace, info.node_name)
                if key not in self._warned:
                    self._warned.add(key)
                    node = f'{info.node_namespace.rstrip("/")}/{info.node_name}'
                    self.get_logger().warning(f'{node} subscribes to {topic} with {why}; '
                                              'it gets nothing from this replay')
            view.append(Readers(topic, discovered, pub.get_subscription_count()))
        return view

    def matched(self) -> dict[str, int]:
        """Readers matched per published topic."""
        return {topic: pub.get_subscription_count() for topic, pub in self.outputs().items()}

    def answer_publishers(self) -> set[bytes]:
        """The ``wait_for`` topic's publishers now, remembered as seen."""
        now = {bytes(i.endpoint_gid) for i in self.get_publishers_info_by_topic(self.wait_for)}
        self._seen_answerers |= now
        return now

    def unplayed_inputs(self) -> list[str]:
        """Topics the ``wait_for`` publishers' nodes subscribe to that this replay does not
        play (say the mission path a bag lacks): why a node under test may never answer."""
        played = set(self.outputs())
        topics: set[str] = set()
        for info in self.get_publishers_info_by_topic(self.wait_for):
            try:
                subs = self.get_subscriber_names_and_types_by_node(info.node_name,
                                                                   info.node_namespace)
            except Exception:  # noqa: BLE001 -- the node left the graph meanwhile
                continue
            topics |= {name for name, _ in subs}
        return sorted(topics - played - {'/parameter_events', '/rosout'})

    def answerer_gone(self) -> bool:
        """A publisher of ``wait_for`` was seen and none is there any more."""
        return publisher_gone(self._seen_answerers, self.answer_publishers())

    def _wait_discovery(self, executor: Any, timeout: float,
                        required: Callable[[], list[str]]) -> list[str]:
        """Spin until ``required()`` is empty, every discovered reader of a played topic is
        matched and the graph has held still for ``settle`` s (a node announces its endpoints
        one by one, and the far side matches a moment after this one); what ``required()``
        still lacks after ``timeout`` s. Readers still unmatched then are logged, not fatal."""
        settle = Settle(self.settle)
        deadline = time.monotonic() + timeout

        def ready() -> bool:
            view = self.readers()
            graph = (tuple(view), tuple(sorted(self.answer_publishers())) if self.wait_for
                     else ())
            ok = not required() and not unmatched(view)
            return settle.update(graph, time.monotonic()) and ok

        self._spin_until(executor, deadline, ready)
        missing = required()
        if not missing and (late := unmatched(self.readers())):
            self.get_logger().warning(f'readers of {", ".join(late)} still not matched after '
                                      f'{timeout:g} s; playing anyway')
        return missing

    def wait_for_peers(self, executor: Any, timeout: float) -> list[str]:
        """With ``wait_for``: wait until the node under test publishes it and subscribes to
        ``answer_to``, and every reader discovered on a played topic (the node's other inputs)
        is matched; return what is still missing after ``timeout`` s."""
        if not self.wait_for:
            return []
        answer_pub = self.pubs.get(self.answer_to)

        def missing() -> list[str]:
            out = []
            if not self.answer_publishers():
                out.append(f'publisher on {self.wait_for}')
            if answer_pub is not None and answer_pub.get_subscription_count() < 1:
                out.append(f'subscriber on {self.remap.get(self.answer_to, self.answer_to)}')
            return out

        return self._wait_discovery(executor, timeout, missing)

    def wait_for_subscribers(self, executor: Any, timeout: float) -> list[str]:
        """Wait until every topic to be played (the Clock of steps without a recorded one
        included) has a matched subscription (discovery can take seconds on a loaded
        machine); return the published names still without one."""
        def missing() -> list[str]:
            return [topic for topic, pub in self.outputs().items()
                    if pub.get_subscription_count() < 1]

        return self._wait_discovery(executor, timeout, missing)

    def play(self, executor: Any, stop: Callable[[], bool] = lambda: False) -> ReplayReport:
        """Play the selection (again and again with ``loop``) until done or ``stop()``."""
        names = [name for name, _ in self.selection.play]
        if not names:
            return self.report
        first = self.info.start_ns or 0
        while True:
            self.report.passes += 1
            if self.report.passes > 1:  # a looping replay says so, once per pass
                self.get_logger().info(f'pass {self.report.passes} of {self.bag}')
            steps = plan_steps(iter_raw(self.bag, names), self.options, first_ns=first,
                               latched=self.latched)
            if not self._play_pass(executor, steps, stop):
                self.report.interrupted = stop()
                return self.report
            if not self.options.loop or stop():
                return self.report

    def _play_pass(self, executor: Any, steps: Iterable[Step], stop: Callable[[], bool]) -> bool:
        start = time.monotonic()
        shift = 0.0  # wall seconds spent waiting for answers, added to every later due time
        for step in steps:
            if stop():
                return False
            due = start + step.due + shift
            if due > time.monotonic():
                self._spin_until(executor, due, stop)
            if step.clock is not None and self.clock_pub is not None:
                self.clock_pub.publish(step.clock)
                self.report.published[c.CLOCK.name] += 1
            awaited = None
            matched = self.matched() if self.wait_for else {}  # before: a match from now on re-sends
            for topic, data, _ in step.messages:
                self.pubs[topic].publish(data)
                self.report.published[self.remap.get(topic, topic)] += 1
                if self.wait_for and topic == self.answer_to:
                    awaited = read_stamp(self._state_rule, data)
            if awaited is not None:
                began = time.monotonic()
                ok = self._await_answer(executor, step, awaited, matched, stop)
                if not ok:
                    self.report.unanswered.append(awaited / 1e9)
                    unplayed = self.unplayed_inputs()
                    self.get_logger().warning(
                        f'no answer on {self.wait_for} to the state at t={awaited / 1e9} s '
                        f'within {self.wait_timeout} s'
                        + (f' (the node under test also subscribes to {", ".join(unplayed)}, '
                           'which this replay does not play)' if unplayed else ''))
                    if self.answerer_gone():
                        raise NodeUnderTestGone(
                            f'{self.wait_for} has no publisher any more (did the node under '
                            f'test exit?); stopped at the state at t={awaited / 1e9} s')
                shift += time.monotonic() - began
        executor.spin_once(timeout_sec=0.0)
        return True

    def _await_answer(self, executor: Any, step: Step, awaited: int, matched: dict[str, int],
                      stop: Callable[[], bool]) -> bool:
        """Spin until the answer stamped ``awaited`` is in (True) or ``wait_timeout`` passes,
        re-publishing the step's volatile messages every ``resend_period``, and at once when a
        further reader matches a played topic than ``matched`` (the readers per topic when the
        step went out): it missed them, and the wait starts over."""
        deadline = time.monotonic() + self.wait_timeout
        grew = False

        def answered() -> bool:
            return awaited in self._answers or stop()

        def done() -> bool:
            nonlocal matched, grew
            if answered():
                return True
            now = self.matched()
            grew = bool(new_matches(matched, now))
            matched = now
            return grew

        while True:
            resend_at = min(deadline, time.monotonic() + self.resend_period)
            grew = False
            if self._spin_until(executor, resend_at, done) and not grew:
                return True
            if grew:
                deadline = time.monotonic() + self.wait_timeout
            elif time.monotonic() >= deadline:
                return False
            for topic, data, _ in step.messages:
                if topic not in self.latched:
                    self.pubs[topic].publish(data)
            self.report.resent += 1


def replay(bag: Path, options: ReplayOptions, *, wait_for: str = '',
           answer_to: str = c.STATE_NED.name, wait_timeout: float = 5.0,
           resend_period: float = 0.5, delay: float = 0.0,
           peer_timeout: float = 30.0, wait_subscribers: bool = False,
           log: Callable[[str], None] = print, args: list[str] | None = None) -> ReplayReport:
    """Initialise rclpy, play ``bag`` once (or in a loop), shut down; the report.

    Skipped topics are reported through ``log`` before playing. Raises BagError for a bag
    that cannot be read (missing, truncated, corrupt), ValueError for bad options, and
    RuntimeError when ``wait_for`` peers (or with ``wait_subscribers`` a subscriber on every
    played topic) do not appear within ``peer_timeout`` s, and :class:`NodeUnderTestGone` (a
    RuntimeError) when a state goes unanswered and the ``wait_for`` topic has lost its
    publisher. Ctrl-C ends the replay early (``report.interrupted``).
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    bag_info(bag)  # check the file before starting ROS
    prepare()
    rclpy.init(args=args)
    node = None
    try:
        node = Player(bag, options, wait_for=wait_for, answer_to=answer_to,
                      wait_timeout=wait_timeout, resend_period=resend_period)
        unselected = [name for name, reason in node.report.skipped if reason == 'not selected']
        for name, reason in node.report.skipped:
            if reason != 'not selected':
                log(f'skipped {name}: {reason}')
        if unselected:
            log(f'not selected: {", ".join(unselected)}')
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        try:
            missing = node.wait_for_peers(executor, peer_timeout)
            if missing:
                raise RuntimeError(f'no {" and no ".join(missing)} after {peer_timeout:g} s '
                                   f'(is the node under test running on this ROS domain?)')
            if wait_subscribers:
                alone = node.wait_for_subscribers(executor, peer_timeout)
                if alone:
                    raise RuntimeError(f'no subscriber on {", ".join(alone)} after '
                                       f'{peer_timeout:g} s')
            if delay > 0.0:
                node._spin_until(executor, time.monotonic() + delay, lambda: False)
            return node.play(executor)
        except (KeyboardInterrupt, ExternalShutdownException):
            node.report.interrupted = True
            return node.report
        except RuntimeError:
            if rclpy.ok():
                raise
            node.report.interrupted = True  # a publish that raced Ctrl-C's shutdown
            return node.report
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
