"""Offered QoS profiles in rosbag2's YAML form (channel metadata `offered_qos_profiles`).

rosbag2 Jazzy (`rosbag2_storage/src/rosbag2_storage/qos.cpp`, metadata version 9) writes
each profile with the policy names of `rmw/qos_string_conversions` ('keep_last',
'reliable', 'transient_local', ..., 'unknown' for UNKNOWN) and durations as
`{sec, nsec}`; the infinite duration is RMW_DURATION_INFINITE = 9223372036 s 854775807 ns.
The fields are, in this order: history, depth, reliability, durability, deadline, lifespan,
liveliness, liveliness_lease_duration, avoid_ros_namespace_conventions. yaml-cpp's
`YAML::Dump` gives a block sequence with no trailing newline ('[]' when empty);
`offered_qos_yaml` reproduces it byte for byte. `parse_offered_qos` also reads the integer
policies of metadata version <= 8 and maps the Foxy-era "infinity" values to infinite, as
rosbag2 does, so a player can restore e.g. transient_local on replay.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

import yaml

from remus_msgs_py.params import parse_yaml

from .errors import BagError

__all__ = ['OfferedQos', 'INFINITE_NS', 'offered_qos_yaml', 'parse_offered_qos',
           'playback_qos']

INFINITE_NS = 9_223_372_036_854_775_807
"""RMW_DURATION_INFINITE {9223372036 s, 854775807 ns} as nanoseconds (= INT64_MAX)."""

_NS = 1_000_000_000
# rmw enum order (rmw/types.h): the index is the integer used by metadata version <= 8.
_POLICIES: dict[str, tuple[str, ...]] = {
    'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
    'reliability': ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'unknown',
                   'best_available'),
    'liveliness': ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic',
                   'unknown', 'best_available'),
}
_FIELDS = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
           'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions')
# (sec, nsec) that Foxy-era RMWs reported for "infinite" (rosbag2 qos.cpp).
_FOXY_INFINITE = {(0x7FFFFFFFFFFFFFFF // _NS, 0x7FFFFFFFFFFFFFFF % _NS),
                  (0x7FFFFFFF, 0xFFFFFFFF), (0x7FFFFFFF, 0x7FFFFFFF)}


@dataclass(frozen=True)
class OfferedQos:
    """One QoS profile offered by a publisher, as recorded for a topic.

    Durations are nanoseconds, `INFINITE_NS` meaning no limit and 0 "unspecified".
    `depth` counts messages (used with history 'keep_last'). Policy values are rmw's
    lower-case names; a profile read from a real rosbag2 recording often has history
    'unknown' and depth 0, because the ROS graph does not report a publisher's history.
    """

    history: Literal['keep_last', 'keep_all', 'system_default', 'unknown'] = 'keep_last'
    depth: int = 10
    reliability: Literal['reliable', 'best_effort', 'system_default', 'unknown',
                         'best_available'] = 'reliable'
    durability: Literal['volatile', 'transient_local', 'system_default', 'unknown',
                        'best_available'] = 'volatile'
    liveliness: Literal['automatic', 'manual_by_topic', 'manual_by_node', 'system_default',
                        'unknown', 'best_available'] = 'automatic'
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for policy, allowed in _POLICIES.items():
            value = getattr(self, policy)
            if value not in allowed:
                raise BagError(f'QoS {policy} {value!r} not understood: expected one of '
                               f'{", ".join(allowed)}')
        if not isinstance(self.depth, int) or self.depth < 0:
            raise BagError(f'QoS depth {self.depth!r}: expected an integer >= 0')
        for name in ('deadline_ns', 'lifespan_ns', 'liveliness_lease_duration_ns'):
            value = getattr(self, name)
            if not isinstance(value, int) or not 0 <= value <= INFINITE_NS:
                raise BagError(f'QoS {name} {value!r}: expected 0..{INFINITE_NS} ns')


def _duration_lines(name: str, ns: int) -> list[str]:
    return [f'  {name}:', f'    sec: {ns // _NS}', f'    nsec: {ns % _NS}']


def offered_qos_yaml(profiles: Sequence[OfferedQos]) -> str:
    """The YAML text rosbag2 Jazzy writes as `offered_qos_profiles` for these profiles."""
    if not profiles:
        return '[]'
    lines: list[str] = []
    for qos in profiles:
        lines += [f'- history: {qos.history}', f'  depth: {qos.depth}',
                  f'  reliability: {qos.reliability}', f'  durability: {qos.durability}']
        lines += _duration_lines('deadline', qos.deadline_ns)
        lines += _duration_lines('lifespan', qos.lifespan_ns)
        lines.append(f'  liveliness: {qos.liveliness}')
        lines += _duration_lines('liveliness_lease_duration', qos.liveliness_lease_duration_ns)
        lines.append('  avoid_ros_namespace_conventions: '
                     + ('true' if qos.avoid_ros_namespace_conventions else 'false'))
    return '\n'.join(lines)


def _policy(item: Mapping[str, Any], policy: str, where: str) -> str:
    value = item[policy]
    allowed = _POLICIES[policy]
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise BagError(f'{where}: QoS {policy} {value!r}: expected a name or an integer')
    if isinstance(value, int):
        if not 0 <= value < len(allowed):
            raise BagError(f'{where}: QoS {policy} {value} out of range 0..{len(allowed) - 1}')
        return allowed[value]
    if value not in allowed:
        raise BagError(f'{where}: QoS {policy} {value!r}: expected one of {", ".join(allowed)}')
    return value


def _duration(item: Mapping[str, Any], name: str, where: str) -> int:
    value = item[name]
    try:
        sec, nsec = int(value['sec']), int(value['nsec'])
    except (TypeError, KeyError, ValueError):
        raise BagError(f'{where}: QoS {name} {value!r}: expected {{sec, nsec}}') from None
    if (sec, nsec) in _FOXY_INFINITE:
        return INFINITE_NS
    return min(sec * _NS + nsec, INFINITE_NS)


def parse_offered_qos(text: str, *, where: str = 'offered_qos_profiles'
                      ) -> tuple[OfferedQos, ...]:
    """Profiles from rosbag2's `offered_qos_profiles` YAML (any metadata version >= 4).

    `where` names the file/topic in error messages. An empty string gives no profiles.
    Raises BagError on YAML that is not a sequence of complete profiles.
    """
    if not text.strip():
        return ()
    try:
        items = parse_yaml(text)
    except yaml.YAMLError as exc:
        raise BagError(f'{where}: offered_qos_profiles is not YAML: {exc}') from None
    if items is None:
        return ()
    if not isinstance(items, list):
        raise BagError(f'{where}: offered_qos_profiles: expected a YAML sequence, got '
                       f'{type(items).__name__}')
    profiles = []
    for index, item in enumerate(items):
        label = f'{where}[{index}]'
        if not isinstance(item, dict) or (missing := [k for k in _FIELDS if k not in item]):
            raise BagError(f'{label}: expected a mapping with {", ".join(_FIELDS)}; missing '
                           f'{missing if isinstance(item, dict) else "all"}')
        profiles.append(OfferedQos(
            history=_policy(item, 'history', label),  # type: ignore[arg-type]
            depth=int(item['depth']),
            reliability=_policy(item, 'reliability', label),  # type: ignore[arg-type]
            durability=_policy(item, 'durability', label),  # type: ignore[arg-type]
            liveliness=_policy(item, 'liveliness', label),  # type: ignore[arg-type]
            deadline_ns=_duration(item, 'deadline', label),
            lifespan_ns=_duration(item, 'lifespan', label),
            liveliness_lease_duration_ns=_duration(item, 'liveliness_lease_duration', label),
            avoid_ros_namespace_conventions=bool(item['avoid_ros_namespace_conventions'])))
    return tuple(profiles)


def playback_qos(profiles: Sequence[OfferedQos], *, depth: int = 10) -> OfferedQos:
    """The profile a player should offer, as rosbag2's `adapt_offer_to_recorded_offers`.

    If all recorded profiles agree on the policies that affect compatibility (reliability,
    durability, deadline, liveliness, lease duration), the first one with history
    keep_last(`depth`); otherwise, or with no profiles, the default profile.
    """
    if not profiles:
        return OfferedQos(depth=depth)
    first = profiles[0]

    def key(qos: OfferedQos) -> tuple[object, ...]:
        return (qos.reliability, qos.durability, qos.deadline_ns, qos.liveliness,
                qos.liveliness_lease_duration_ns)

    if all(key(qos) == key(first) for qos in profiles):
        return replace(first, history='keep_last', depth=depth)
    return OfferedQos(depth=depth)
