"""ROS 2 message definitions and type hashes, as rosbag2 stores them in MCAP schemas.

`message_definition` rebuilds the `ros2msg` schema text that rosbag2 (Jazzy) writes for a
topic type, following rosbag2_cpp's `LocalMessageDefinitionSource::get_full_text`: the root
`.msg` file verbatim, then every dependency once, depth first, dependencies of one file in
sorted order, each block preceded by a line of 80 '=' and a line `MSG: pkg/Type`.
`type_hash` reads the REP-2011 `RIHS01_...` hash that rosidl writes next to the `.msg` file.

Only files are read: the `share/<pkg>/msg/` directories are found from `AMENT_PREFIX_PATH`,
then `sys.prefix`/`sys.base_prefix`, then upwards from the installed Python package of
`<pkg>` (pip-installed ROS wheels put `share/` in the venv prefix). No ROS import.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from remus_msgs_py.tf import VENDORED_SHARE

from .errors import BagError

__all__ = ['compute_type_hash', 'message_definition', 'type_hash', 'share_dirs']

SEPARATOR = '=' * 80
"""The line rosbag2 puts between the blocks of a concatenated definition."""

# Same patterns as rosbag2_cpp local_message_definition_source.cpp (Jazzy).
_TYPE_NAME = re.compile(r'^([a-zA-Z0-9_]+)/(?:msg/)?([a-zA-Z0-9_]+)$')
_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
# rosbag2's list plus 'wstring', which rosbag2 would wrongly look up as a message.
_PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'})
_MAX_DEPTH = 50


def share_dirs(package: str) -> list[Path]:
    """Candidate `share/` directories that may hold `<package>/msg/`, best first.

    Order: each `AMENT_PREFIX_PATH` entry's `share`, `sys.prefix/share`,
    `sys.base_prefix/share`, `share` beside the parents of the installed Python package
    `package` (found without importing it), then the project's own vendored `share/` (last:
    an installed package always wins). Duplicates are dropped.
    """
    found: list[Path] = []
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            found.append(Path(prefix) / 'share')
    found += [Path(sys.prefix) / 'share', Path(sys.base_prefix) / 'share']
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.submodule_search_locations:
        for location in spec.submodule_search_locations:
            found += [parent / 'share' for parent in Path(location).resolve().parents]
    found.append(VENDORED_SHARE)  # tf2_msgs/TFMessage, which no PyPI wheel ships (remus_msgs_py.tf)
    unique: list[Path] = []
    for path in found:
        if path not in unique:
            unique.append(path)
    return unique


def _split(type_name: str) -> tuple[str, str]:
    """('nav_msgs', 'Odometry') from 'nav_msgs/msg/Odometry' or 'nav_msgs/Odometry'."""
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise BagError(
            f'message type {type_name!r} not understood: expected pkg/msg/Type or pkg/Type')
    return match.group(1), match.group(2)


def _find_file(type_name: str, suffix: str, dirs: Sequence[Path] | None,
               needed_by: str | None) -> Path:
    """The `share/<pkg>/msg/<Type><suffix>` file for `type_name`, or a BagError saying where
    it was looked for."""
    package, name = _split(type_name)
    candidates = list(dirs) if dirs is not None else share_dirs(package)
    for share in candidates:
        path = share / package / 'msg' / f'{name}{suffix}'
        if path.is_file():
            return path
    context = f' (needed by {needed_by!r})' if needed_by else ''
    looked = ', '.join(str(share) for share in candidates) or 'no share directories'
    raise BagError(
        f'no message definition for {type_name!r}{context}: expected '
        f'{package}/msg/{name}{suffix} in one of {looked}; is the package installed and '
        f'AMENT_PREFIX_PATH set?')


def _dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types named in a `.msg` text, as `pkg/Type`, sorted like
    rosbag2's std::set (byte order)."""
    deps: set[str] = set()
    for match in _FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVES:
            continue
        deps.add(field_type if '/' in field_type else f'{package}/{field_type}')
    return sorted(deps)


def message_definition(type_name: str, *, dirs: Sequence[Path] | None = None) -> str:
    """The rosbag2 `ros2msg` schema text for `type_name` (e.g. 'nav_msgs/msg/Odometry').

    `dirs` overrides the searched share directories (each holding `<pkg>/msg/`); by default
    `share_dirs(pkg)` is used per package. Raises BagError naming the missing type, and the
    type that needed it, when a `.msg` file cannot be found.
    """
    seen: set[str] = set()

    def append(name: str, depth: int, needed_by: str | None) -> str:
        if depth <= 0:
            raise BagError(f'reached max recursion depth resolving definition of {type_name!r}')
        path = _find_file(name, '.msg', dirs, needed_by)
        try:
            text = path.read_bytes().decode('utf-8')
        except (OSError, UnicodeDecodeError) as exc:
            raise BagError(f'{path}: cannot read message definition of {name!r}: {exc}') from None
        result = text
        for dep in _dependencies(text, _split(name)[0]):
            if dep not in seen:
                seen.add(dep)
                result += f'\n{SEPARATOR}\nMSG: {dep}\n' + append(dep, depth - 1, name)
        return result

    return append(type_name, _MAX_DEPTH, None)


def type_hash(type_name: str, *, dirs: Sequence[Path] | None = None) -> str:
    """The REP-2011 hash ('RIHS01_' + 64 hex digits) of `type_name`, read from
    `share/<pkg>/msg/<Type>.json`; rosbag2 stores it as channel metadata `topic_type_hash`.

    Raises BagError if the file is missing, unreadable or does not list the type.
    """
    package, name = _split(type_name)
    full_name = f'{package}/msg/{name}'
    path = _find_file(type_name, '.json', dirs, None)
    try:
        description = json.loads(path.read_text(encoding='utf-8'))
        entries = description['type_hashes']
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise BagError(f'{path}: expected a rosidl type description with type_hashes: {exc}'
                       ) from None
    for entry in entries:
        if isinstance(entry, dict) and entry.get('type_name') == full_name:
            value = entry.get('hash_string', '')
            if isinstance(value, str) and value.startswith('RIHS01_'):
                return value
            raise BagError(f'{path}: hash of {full_name!r} is {value!r}, expected RIHS01_...')
    raise BagError(f'{path}: no type_hashes entry for {full_name!r}')


def compute_type_hash(description: dict) -> str:
    """The REP-2011 ``RIHS01_`` hash of a rosidl type description (the ``type_description_msg``
    of a ``.json`` file next to a ``.msg``): sha256 of its JSON without default values, the
    referenced types sorted by name, as rosidl_generator_type_description writes it. Used to
    make the vendored tf2_msgs description; tested against the installed packages' hashes."""
    def strip(t: dict) -> dict:
        return {'type_name': t['type_name'],
                'fields': [{'name': f['name'], 'type': f['type']} for f in t['fields']]}
    hashable = {'type_description': strip(description['type_description']),
                'referenced_type_descriptions': sorted(
                    (strip(t) for t in description['referenced_type_descriptions']),
                    key=lambda t: t['type_name'])}
    text = json.dumps(hashable, ensure_ascii=True, allow_nan=False, separators=(', ', ': '))
    return 'RIHS01_' + hashlib.sha256(text.encode('utf-8')).hexdigest()
