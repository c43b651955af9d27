"""``remus-foxglove``: a live graph over the Foxglove WebSocket protocol, for Foxglove to draw.

Every contract topic (the 3-D ones included) goes out as the CDR bytes it arrived in, on a
channel with its ``ros2msg`` schema (the same text the bag writer stores, so Foxglove decodes
live data and bags alike), plus ``/tf`` from each Odometry on ``/remus/state`` and
``/tf_static`` (``base_link -> sonar``), written by :mod:`remus_msgs_py.tf`, since no tf2_msgs
publisher exists here. Foxglove then places the sonar cloud, the pose, the path and the
obstacles in ``map`` together (layout: docs/foxglove-layout.json).

Messages are logged at their sender's stamp, as the recorder stamps a bag (unstamped ones at
the newest stamp seen), and the server's time follows the simulation (Foxglove's Time
capability). The WebSocket protocol has no latching: the mission's path and obstacles, which
are published once, are sent again to each client that subscribes to them, and ``/tf_static``
once a second. It subscribes like any passive subscriber: in lockstep it is no participant, so
it never holds a step back (``bench/bench_foxglove.py`` measures what it costs the run).

Parameters: ``port`` (8765; 0 picks a free one, logged), ``host`` (127.0.0.1; 0.0.0.0 to serve
other machines), ``topics`` (names; default every contract topic), ``presence`` (false; true: an
ack publisher that never acknowledges, so a realtime run's dynamics waits for the bridge).
"""
from __future__ import annotations

import dataclasses
from typing import Any, Callable

from rclpy.node import Node

from remus_msgs_py import contract as c
from remus_msgs_py import tf
from remus_msgs_py.cdr import CdrError
from remus_msgs_py.ros.msgtypes import message_class
from remus_msgs_py.ros.nodes import BadMessages, node_main
from remus_msgs_py.ros.qos import profile, publisher_profile, topic_profile

from .bag import message_definition
from .recorder import read_stamp, stamp_rule

__all__ = ['FoxgloveBridge', 'main']

NODE_NAME = 'remus_foxglove'
_STATIC_PERIOD_S = 1.0


class FoxgloveBridge(Node):
    """Subscribes raw to the contract topics and logs each message on its Foxglove channel."""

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
        self._now_ns = 0
        self._latched: dict[str, tuple[bytes, int]] = {}
        self._channels: dict[str, Any] = {}
        self._server = foxglove.start_server(
            name='remus-sim', host=host, port=port, capabilities=[foxglove.Capability.Time],
            supported_encodings=['cdr'], server_listener=_Resend(self))
        for topic in topics:
            self._add(foxglove, topic.name, topic.type)
            rule = stamp_rule(topic.name, topic.type, message_definition(topic.type))
            self.create_subscription(message_class(topic.type), topic.name,
                                     self._forwarder(topic, rule), _viewer_qos(topic), raw=True)
        for name in (tf.TF, tf.TF_STATIC):
            self._add(foxglove, name, tf.TF_TYPE)
        self._static = tf.tf_message([tf.base_to_sonar()])
        self._channels[tf.TF_STATIC].log(self._static, log_time=0)
        self.create_timer(_STATIC_PERIOD_S, self._send_static)
        if self.declare_parameter('presence', False).value:
            # present for a realtime run's dynamics, which starts once every participant's ack
            # publisher is seen; created after the subscriptions, so by then they have matched
            from std_msgs.msg import Header
            self._presence = self.create_publisher(Header, c.ACK.name, publisher_profile(c.ACK))
        self.get_logger().info(f'serving {len(self._channels)} channels on ws://{host}:{self._server.port}')

    @property
    def port(self) -> int:
        """The port the server listens on (``port`` 0 picks a free one)."""
        return int(self._server.port)

    def _add(self, foxglove: Any, name: str, type_name: str) -> None:
        schema = foxglove.Schema(name=type_name, encoding='ros2msg',
                                 data=message_definition(type_name).encode('utf-8'))
        self._channels[name] = foxglove.Channel(name, schema=schema, message_encoding='cdr')

    def _forwarder(self, topic: c.Topic, rule: Any) -> Callable[[bytes], None]:
        channel = self._channels[topic.name]
        latched = topic.qos.durability == 'transient_local'
        is_state = topic.name == c.STATE.name

        def forward(data: bytes) -> None:
            data = bytes(data)
            stamp = read_stamp(rule, data)
            if stamp is not None and stamp > self._now_ns:
                self._now_ns = stamp
                self._server.broadcast_time(stamp)
            log_time = stamp if stamp is not None else self._now_ns
            channel.log(data, log_time=log_time)
            if latched:
                self._latched[topic.name] = (data, log_time)
            if is_state:
                try:
                    pose = tf.odometry_transform(data)
                except CdrError as exc:
                    self._bad.drop(ValueError(f"{topic.name}: {exc}"))
                    return
                self._channels[tf.TF].log(tf.tf_message([pose]), log_time=pose.ns)
        return forward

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
        self._server.stop()
        super().destroy_node()


def _viewer_qos(topic: c.Topic) -> Any:
    """A viewer's QoS: best effort on the streams (a viewer that falls behind drops frames
    instead of making every writer repair them: reliable, the bridge took the lockstep ring
    from 1232 to 957 steps/s), the contract's on the latched topics (they are sent once)."""
    if topic.qos.durability == 'transient_local':
        return topic_profile(topic)
    return profile(dataclasses.replace(topic.qos, reliability='best_effort'))


class _Resend:
    """The server listener: a new subscriber to a latched topic gets its last message."""

    def __init__(self, bridge: FoxgloveBridge) -> None:
        self._bridge = bridge

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self._bridge.resend(channel.topic)


def main() -> None:
    """The ``remus-foxglove`` console script."""
    node_main(FoxgloveBridge)
