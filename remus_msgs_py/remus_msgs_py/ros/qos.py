"""Contract :class:`~remus_msgs_py.contract.QosSpec` values as rclpy QoS profiles."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from ..contract import QosSpec, Topic

__all__ = ['profile', 'topic_profile']

_RELIABILITY = {'reliable': ReliabilityPolicy.RELIABLE, 'best_effort': ReliabilityPolicy.BEST_EFFORT}
_DURABILITY = {'volatile': DurabilityPolicy.VOLATILE, 'transient_local': DurabilityPolicy.TRANSIENT_LOCAL}
_HISTORY = {'keep_last': HistoryPolicy.KEEP_LAST, 'keep_all': HistoryPolicy.KEEP_ALL}


def profile(spec: QosSpec) -> QoSProfile:
    """The rclpy profile for ``spec``."""
    return QoSProfile(reliability=_RELIABILITY[spec.reliability], durability=_DURABILITY[spec.durability],
                      history=_HISTORY[spec.history], depth=spec.depth)


def topic_profile(topic: Topic) -> QoSProfile:
    """The rclpy profile of a contract topic."""
    return profile(topic.qos)
