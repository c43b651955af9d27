"""The two MCAP metadata records of a remus-sim bag: `rosbag2` and `remus_sim`.

`rosbag2`: as rosbag2_storage_mcap's `MCAPStorage::update_metadata` writes it (Jazzy,
`rosbag2_storage_mcap/src/mcap_storage.cpp`): one key, `serialized_metadata`, holding the
YAML of `rosbag2_storage::BagMetadata` (version 9, field order of `rosbag2_storage/yaml.hpp`:
version, storage_identifier, duration{nanoseconds}, starting_time{nanoseconds_since_epoch},
message_count, topics_with_message_count, compression_format, compression_mode,
relative_file_paths, files, custom_data, ros_distro). rosbag2's SequentialWriter writes it
once at open (starting_time INT64_MAX, no topics) and again at close; readers keep the last.
The same mapping under `rosbag2_bagfile_information` is a bag directory's metadata.yaml.

`remus_sim`: this project's own record, written at open so that a recovered bag keeps it:
`scenario` (the scenario YAML text), `version` (remus-sim version), plus free extras.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version as dist_version
from typing import Any

import yaml

from remus_msgs_py.params import dump_yaml, parse_yaml

from .errors import BagError

__all__ = ['TopicCount', 'bag_metadata', 'serialized_metadata', 'metadata_yaml',
           'remus_version', 'ROSBAG2_RECORD', 'REMUS_RECORD']

ROSBAG2_RECORD = 'rosbag2'
REMUS_RECORD = 'remus_sim'
SERIALIZED_KEY = 'serialized_metadata'
METADATA_VERSION = 9
STORAGE_IDENTIFIER = 'mcap'
_NO_START_NS = 9_223_372_036_854_775_807  # rosbag2's starting_time before any message


@dataclass(frozen=True)
class TopicCount:
    """One topic as listed in the bag metadata: name, ROS type ('pkg/msg/Type'), the
    `offered_qos_profiles` YAML, the RIHS01 hash ('' if unknown) and its message count."""

    name: str
    type_name: str
    qos_yaml: str
    type_hash: str
    message_count: int


def remus_version() -> str:
    """The installed remus-sim (remus_mission) version, '0+unknown' when not installed."""
    try:
        return dist_version('remus_mission')
    except PackageNotFoundError:
        return '0+unknown'


def bag_metadata(*, file_name: str, topics: Sequence[TopicCount], start_ns: int | None,
                 end_ns: int | None, ros_distro: str = 'jazzy',
                 custom_data: Mapping[str, str] | None = None) -> dict[str, Any]:
    """The rosbag2 BagMetadata mapping for one MCAP file.

    `start_ns`/`end_ns` are the earliest and latest message log times (ns since the epoch
    of the bag's clock), None for a bag without messages. Durations are end - start.
    """
    topic_entries = []
    for topic in topics:
        try:
            qos = parse_yaml(topic.qos_yaml) if topic.qos_yaml.strip() else []
        except yaml.YAMLError as exc:
            raise BagError(f'topic {topic.name!r}: offered_qos_profiles is not YAML: {exc}'
                           ) from None
        topic_entries.append({
            'topic_metadata': {
                'name': topic.name, 'type': topic.type_name, 'serialization_format': 'cdr',
                'offered_qos_profiles': qos if isinstance(qos, list) else [],
                'type_description_hash': topic.type_hash},
            'message_count': topic.message_count})
    count = sum(topic.message_count for topic in topics)
    if start_ns is None or end_ns is None:
        start, duration = _NO_START_NS, 0
    else:
        start, duration = start_ns, end_ns - start_ns
    return {
        'version': METADATA_VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': topic_entries,
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{'path': file_name,
                   'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration},
                   'message_count': count}],
        'custom_data': dict(custom_data or {}),
        'ros_distro': ros_distro,
    }


def serialized_metadata(metadata: Mapping[str, Any]) -> str:
    """YAML text for the `serialized_metadata` key of the `rosbag2` record."""
    return str(dump_yaml(dict(metadata), sort_keys=False, default_flow_style=False,
                              width=1 << 16))


def metadata_yaml(metadata: Mapping[str, Any]) -> str:
    """A bag directory's metadata.yaml text (as rosbag2 `MetadataIo::write_metadata`)."""
    return str(dump_yaml({'rosbag2_bagfile_information': dict(metadata)},
                              sort_keys=False, default_flow_style=False, width=1 << 16))


def parse_serialized_metadata(text: str, *, where: str) -> dict[str, Any]:
    """The BagMetadata mapping from a `rosbag2` record's YAML; BagError naming `where`."""
    try:
        value = parse_yaml(text)
    except yaml.YAMLError as exc:
        raise BagError(f'{where}: rosbag2 serialized_metadata is not YAML: {exc}') from None
    if not isinstance(value, dict):
        raise BagError(f'{where}: rosbag2 serialized_metadata: expected a mapping')
    return value
