"""``remus-foxglove``: a live graph over the Foxglove WebSocket protocol, for Foxglove to draw.

Every contract topic (the 3-D ones included) is advertised up front on a channel with its
``ros2msg`` schema (the same text the bag writer stores, so Foxglove decodes live data and bags
alike), plus ``/tf`` from each Odometry on ``/remus/state`` and ``/tf_static``
(``base_link -> sonar``), written by :mod:`remus_msgs_py.tf`, since no tf2_msgs publisher exists
here. Foxglove then places the sonar cloud, the pose, the path and the obstacles in ``map``
together (layout: docs/foxglove-layout.json). Messages go out as the CDR bytes they arrived in.

Lazy, as foxglove_bridge is: a topic is subscribed only while a client subscribes to a channel
it feeds (:mod:`.foxglove_demand`), so a bridge nobody watches adds no reader to the run, and the
dynamics and the sonar go on skipping the Odometry, pose and LaserScan nobody reads. The
WebSocket protocol has no latching, so the latched topics (path, obstacles, status: published
once) are subscribed always and their last message is sent again to each client that
subscribes to them, as is ``/tf_static``; ``/tf_static`` also goes out once a second.

Messages are logged at their sender's stamp, as the recorder stamps a bag (unstamped ones at
the newest stamp seen), and the server's time follows the simulation (Foxglove's Time
capability), broadcast at most 20 times a second of wall clock and always at its newest stamp
once the stream pauses or ends. It subscribes like any passive subscriber: in lockstep it is no
participant, so it never holds a step back (``bench/bench_foxglove.py`` measures its cost).

Parameters: ``port`` (8765; 0 picks a free one, logged), ``host`` (127.0.0.1; 0.0.0.0 to serve
other machines), ``topics`` (names; default every contract topic), ``presence`` (false; true: an
ack publisher that never acknowledges, so a realtime run's dynamics waits for the bridge).
"""
from __future__ import annotations

import dataclasses
import threading
import time
from typing import Any, Callable

from rclpy.node import Node

from remus_msgs_py import contract as c
from remus_msgs_py import tf
from remus_msgs_py.cdr import CdrError
from remus_msgs_py.ros.msgtypes import message_class
from remus_msgs_py.ros.nodes import BadMessages, node_main
from remus_msgs_py.ros.qos import profile, topic_profile

from . import foxglove_demand as demand
from .bag import message_definition
from .recorder import read_stamp, stamp_rule

__all__ = ['FoxgloveBridge', 'main']

NODE_NAME = 'remus_foxglove'
_STATIC_PERIOD_S = 1.0
_POLL_S = 0.05
_TIME_PERIOD_S = 0.05
"""[s] wall clock between time broadcasts: 20 Hz moves Foxglove's clock smoothly; one per
step was a frame per step for every client (lockstep: about 1000 a second)."""
_SOURCES = {tf.TF: c.STATE.name}
"""Channels fed by another topic than their own."""


class FoxgloveBridge(Node):
    """Advertises every channel; subscribes raw to a topic while a client wants it, and logs each
    message on its Foxglove channel."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, start_parameter_services=False)
        import foxglove
        port = int(self.declare_parameter('port', 8765).value)
        host = str(self.declare_parameter('host', '127.0.0.1').value)
        wanted = [w for w in self.declare_parameter('topics', ['']).value if w]  # none: all
        topics = [t for t in c.TOPICS + c.TOPICS3D if not wanted or t.name in wanted]
        unknown = sorted(set(wanted) - {t.name for t in topics})
        if unknown:
            raise ValueError(f'topics: not contract topics: {", ".join(unknown)}')
        self._bad = BadMessages(self.get_logger())
        self._now_ns = 0  # the newest stamp seen [ns]: the server's time
        self._time_sent, self._time_at = -1, 0.0  # the time last broadcast, and when (monotonic)
        self._topics = {t.name: t for t in topics}
        self._latched: dict[str, tuple[bytes, int]] = {}
        self._always = frozenset(t.name for t in topics if t.qos.durability == 'transient_local')
        self._ros_subs: dict[str, Any] = {}  # topic -> its subscription, while wanted
        self._lock = threading.Lock()  # guards _demand, which the server's thread changes
        self._demand = demand.Demand()
        self._watched: frozenset[str] = frozenset()
        self._channels: dict[str, Any] = {}
        for topic in topics:
            self._add(foxglove, topic.name, topic.type)
        for name in (tf.TF, tf.TF_STATIC):
            self._add(foxglove, name, tf.TF_TYPE)
        self._static = tf.tf_message([tf.base_to_sonar()])
        self._static_at = time.monotonic()
        self._changed = False  # the demand changed since the last reconcile
        self.reconcile()  # the latched topics, before any client
        self._server = foxglove.start_server(
            name='remus-sim', host=host, port=port, capabilities=[foxglove.Capability.Time],
            supported_encodings=['cdr'], server_listener=_Listener(self))
        if self.declare_parameter('presence', False).value:
            # present for a realtime run's dynamics, which starts once every participant's ack
            # publisher is seen; the streams are subscribed when a client asks for them
            from std_msgs.msg import Header
            self._presence = self.create_publisher(Header, c.ACK.name, topic_profile(c.ACK))
        self.get_logger().info(f'serving {len(self._channels)} channels on ws://{host}:{self._server.port}')

    @property
    def port(self) -> int:
        """The port the server listens on (``port`` 0 picks a free one)."""
        return int(self._server.port)

    def _add(self, foxglove: Any, name: str, type_name: str) -> None:
        schema = foxglove.Schema(name=type_name, encoding='ros2msg',
                                 data=message_definition(type_name).encode('utf-8'))
        self._channels[name] = foxglove.Channel(name, schema=schema, message_encoding='cdr')

    def client_changed(self, channel: str, client: int, *, subscribed: bool) -> None:
        """The server's thread: a client (un)subscribed. :meth:`poll` reconciles, so
        subscriptions are made and destroyed on the executor's thread only (the events executor
        has no guard conditions to wake it)."""
        with self._lock:
            change = demand.subscribe if subscribed else demand.unsubscribe
            self._demand = change(self._demand, channel, client)
            self._changed = True
        if subscribed:
            self.resend(channel)

    def reconcile(self) -> None:
        """Subscribe to the topics the watched channels need and drop the others."""
        with self._lock:
            watched = demand.watched(self._demand)
            self._changed = False
        self._watched = watched
        wanted = demand.ros_topics(watched, sources=_SOURCES, always=self._always) & self._topics.keys()
        create, destroy = demand.changes(self._ros_subs, wanted)
        for name in destroy:
            self.destroy_subscription(self._ros_subs.pop(name))
        for name in create:
            topic = self._topics[name]
            rule = stamp_rule(name, topic.type, message_definition(topic.type))
            self._ros_subs[name] = self.create_subscription(
                message_class(topic.type), name, self._forwarder(topic, rule), _viewer_qos(topic),
                raw=True)

    def _forwarder(self, topic: c.Topic, rule: Any) -> Callable[[bytes], None]:
        channel = self._channels[topic.name]
        name = topic.name
        latched = name in self._always
        is_state = name == c.STATE.name

        def forward(data: bytes) -> None:
            stamp = read_stamp(rule, data)
            if stamp is not None and stamp > self._now_ns:
                self._now_ns = stamp
                if time.monotonic() - self._time_at >= _TIME_PERIOD_S:
                    self._broadcast_time()
            log_time = stamp if stamp is not None else self._now_ns
            if latched:  # logged watched or not: a client may have subscribed since reconcile
                self._latched[name] = (data, log_time)
            if latched or name in self._watched:
                channel.log(data, log_time=log_time)
            if is_state and tf.TF in self._watched:
                self._log_tf(data)
        return forward

    def _log_tf(self, data: bytes) -> None:
        try:
            pose = tf.odometry_transform(data)
        except CdrError as exc:
            self._bad.drop(ValueError(f"{c.STATE.name}: {exc}"))
            return
        self._channels[tf.TF].log(tf.tf_message([pose]), log_time=pose.ns)

    def _broadcast_time(self) -> None:
        self._time_at = time.monotonic()
        self._time_sent = self._now_ns
        self._server.broadcast_time(self._now_ns)

    def poll_timeout(self) -> float:
        """[s] between polls: how late a subscription follows a client's."""
        return _POLL_S

    def poll(self) -> None:
        """Between spins: follow the clients' subscriptions; ``/tf_static`` once a second
        (timers do not fire in the events executor, remus_msgs_py.ros.nodes)."""
        if self._changed:
            self.reconcile()
        if self._time_sent != self._now_ns:  # the newest stamp, once the stream pauses or ends
            self._broadcast_time()
        now = time.monotonic()
        if now - self._static_at >= _STATIC_PERIOD_S:
            self._static_at = now
            self._send_static()

    def _send_static(self) -> None:
        self._channels[tf.TF_STATIC].log(self._static, log_time=self._now_ns)

    def resend(self, topic: str) -> None:
        """Log a latched topic's last message again (a client just subscribed to it)."""
        last = self._latched.get(topic)
        if last is not None:
            self._channels[topic].log(last[0], log_time=last[1])
        elif topic == tf.TF_STATIC:
            self._send_static()

    def destroy_node(self) -> None:
        if self._time_sent != self._now_ns:  # a run's end stops the bridge within a poll
            self._broadcast_time()
        self._server.stop()
        super().destroy_node()


def _viewer_qos(topic: c.Topic) -> Any:
    """A viewer's QoS: best effort on the streams (a viewer that falls behind drops frames
    instead of making every writer repair them: reliable, the bridge took the lockstep ring
    from 1232 to 957 steps/s), the contract's on the latched topics (they are sent once)."""
    if topic.qos.durability == 'transient_local':
        return topic_profile(topic)
    return profile(dataclasses.replace(topic.qos, reliability='best_effort'))


class _Listener:
    """The server listener, called on the server's thread as clients subscribe and leave."""

    def __init__(self, bridge: FoxgloveBridge) -> None:
        self._bridge = bridge

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self._bridge.client_changed(channel.topic, client.id, subscribed=True)

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        self._bridge.client_changed(channel.topic, client.id, subscribed=False)


def main() -> None:
    """The ``remus-foxglove`` console script."""
    node_main(FoxgloveBridge)
