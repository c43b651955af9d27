"""Which ROS topics the Foxglove bridge subscribes: those a client wants, as a pure value.

A ROS subscription is not free for the run: each one is one more reader every publisher writes
to, and a subscriber on the Odometry, the pose or the LaserScan makes the dynamics and the sonar
build them (they skip them for nobody). So the bridge advertises every channel up front, as
foxglove_bridge does, and subscribes to a topic only while some client subscribes to a channel
fed by it (``/tf`` is fed by ``/remus/state``). Latched topics are always subscribed: they
arrive once per run, and a client that subscribes late must still get them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping

__all__ = ['Demand', 'changes', 'ros_topics', 'subscribe', 'unsubscribe', 'watched']


@dataclass(frozen=True)
class Demand:
    """``clients``: channel topic -> the ids of the clients subscribed to it (none: absent)."""

    clients: Mapping[str, frozenset[int]] = field(default_factory=dict)


def subscribe(demand: Demand, channel: str, client: int) -> Demand:
    """``client`` subscribed to ``channel`` (again: no change)."""
    clients = dict(demand.clients)
    clients[channel] = clients.get(channel, frozenset()) | {client}
    return Demand(clients)


def unsubscribe(demand: Demand, channel: str, client: int) -> Demand:
    """``client`` unsubscribed from ``channel`` or disconnected (not subscribed: no change)."""
    clients = dict(demand.clients)
    left = clients.get(channel, frozenset()) - {client}
    if left:
        clients[channel] = left
    else:
        clients.pop(channel, None)
    return Demand(clients)


def watched(demand: Demand) -> frozenset[str]:
    """The channels at least one client subscribes to."""
    return frozenset(demand.clients)


def ros_topics(channels: Iterable[str], *, sources: Mapping[str, str],
               always: Iterable[str] = ()) -> frozenset[str]:
    """The ROS topics that feed ``channels``: each channel's own topic, or its ``sources`` entry
    for a channel derived from another topic (``/tf`` -> ``/remus/state``); plus ``always``."""
    return frozenset(sources.get(name, name) for name in channels) | frozenset(always)


def changes(current: Iterable[str], wanted: Iterable[str]) -> tuple[list[str], list[str]]:
    """``(to create, to destroy)``, each sorted, to go from the ``current`` subscriptions to the
    ``wanted`` ones."""
    have, want = set(current), set(wanted)
    return sorted(want - have), sorted(have - want)
