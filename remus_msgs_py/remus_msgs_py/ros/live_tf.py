"""Live ``/tf`` and ``/tf_static`` for viewers, where ``tf2_msgs`` is importable.

A full ROS install has ``tf2_msgs``; the PyPI wheels do not (remus_msgs_py.tf). Where the type
imports, remus-dynamics publishes ``map -> base_link`` with every state and ``base_link ->
sonar`` once on ``/tf_static`` (transient local, so a viewer that connects later still gets it),
with the bytes :mod:`remus_msgs_py.tf` writes into bags: RViz and Foxglove then place the sonar
cloud, the pose and the path in ``map`` live, as they do in a recorded bag. Where it does not
import, nothing is published and nothing else changes. ``/tf`` is built only while someone
subscribes to it, as the Odometry is.
"""
from __future__ import annotations

import importlib
from typing import Any

from .. import tf
from .qos import profile

__all__ = ['LiveTf', 'live_tf', 'tf_message_type']


def tf_message_type() -> Any | None:
    """``tf2_msgs.msg.TFMessage``, or None where ``tf2_msgs`` is not installed."""
    try:
        return importlib.import_module('tf2_msgs.msg').TFMessage
    except (ImportError, AttributeError):
        return None


class LiveTf:
    """The two tf publishers of one node; :meth:`publish` one state's ``map -> base_link``."""

    def __init__(self, node: Any, msg_type: Any) -> None:
        self.pub = node.create_publisher(msg_type, tf.TF, profile(tf.QOS[tf.TF]))
        self.static_pub = node.create_publisher(msg_type, tf.TF_STATIC, profile(tf.QOS[tf.TF_STATIC]))
        self.static_pub.publish(tf.tf_message([tf.base_to_sonar(0)]))

    def publish(self, transform: tf.Transform) -> None:
        if self.pub.get_subscription_count():
            self.pub.publish(tf.tf_message([transform]))


def live_tf(node: Any, enabled: bool = True) -> LiveTf | None:
    """The node's live tf, or None when ``enabled`` is off or ``tf2_msgs`` is missing."""
    msg_type = tf_message_type() if enabled else None
    return None if msg_type is None else LiveTf(node, msg_type)
