"""tf for viewers: the transforms of a run as ``tf2_msgs/msg/TFMessage``, written by the project.

Foxglove and RViz place a message in ``map`` only through tf. The suite's frames are ``map`` (ENU),
``base_link`` (FLU, at the vehicle's CG) and ``sonar`` (FLU, at the CG too: the contract puts
the sonar there, so ``base_link -> sonar`` is the identity). The pose of ``base_link`` in
``map`` is the vehicle state's, converted by :mod:`remus_msgs_py.frames`, exactly as the
Odometry on ``/remus/state`` carries it.

No ``tf2_msgs`` wheel exists for the PyPI ROS 2 distribution, so rclpy cannot publish the type
here. The recorder writes ``/tf`` (one TFMessage per state) and ``/tf_static`` (once) into every
bag with these bytes, and where ``tf2_msgs`` is importable (a full ROS install) remus-dynamics
publishes the same bytes live (:mod:`remus_msgs_py.ros.live_tf`). The type's ``.msg`` file and its REP-2011 type description
(:data:`VENDORED_SHARE`, made by ``scripts/vendor-tf2-msgs`` from the installed geometry_msgs
descriptions and checked against them by tests/msgs/test_tf.py) let the bag writer store the
``ros2msg`` schema and type hash rosbag2 would.

No rclpy here.
"""
from __future__ import annotations

import struct
from pathlib import Path
from typing import NamedTuple, Sequence

from . import frames
from .cdr import LE_HEADER, CdrError
from .contract import QosSpec

__all__ = ['QOS', 'TF', 'TF_STATIC', 'TF_TYPE', 'Transform', 'VENDORED_SHARE', 'base_to_sonar',
           'map_to_base', 'odometry_transform', 'read_tf_message', 'tf_message']

TF = '/tf'
TF_STATIC = '/tf_static'
TF_TYPE = 'tf2_msgs/msg/TFMessage'
QOS = {TF: QosSpec('reliable', 'volatile', 'keep_last', 100),
       TF_STATIC: QosSpec('reliable', 'transient_local', 'keep_last', 1)}
"""tf2's own QoS for the two topics: ``/tf`` volatile, reliable, depth 100; ``/tf_static``
transient local, reliable, depth 1. Live publishers offer them and a bag states them."""
VENDORED_SHARE = Path(__file__).resolve().parent / 'data' / 'share'
"""A ``share/`` folder holding ``tf2_msgs/msg/TFMessage.msg`` and ``.json`` (see the module)."""

_NS = 1_000_000_000
_STAMP = struct.Struct('<iI')
_U32 = struct.Struct('<I')
_7D = struct.Struct('<7d')


class Transform(NamedTuple):
    """One ``geometry_msgs/msg/TransformStamped``: ``child`` in ``parent`` at ``ns``; the
    translation [m] and the rotation quaternion (x, y, z, w) of the child frame in the parent."""

    ns: int
    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


def map_to_base(ns: int, north: float, east: float, psi: float, depth: float = 0.0,
                theta: float = 0.0) -> Transform:
    """``map -> base_link`` of a vehicle state (NED [m], heading ``psi`` and pitch ``theta``
    [rad] as in the cores), in ENU/FLU as the state's Odometry."""
    x, y = frames.ned_to_enu(north, east)
    yaw = float(frames.psi_to_enu_yaw(psi))
    q = (frames.quaternion_from_enu_yaw(yaw) if theta == 0.0 else
         frames.quaternion_from_enu_yaw_pitch(yaw, float(frames.theta_to_flu_pitch(theta))))
    return Transform(ns, 'map', 'base_link', (float(x), float(y), float(frames.depth_to_enu_z(depth))),
                     (q.x, q.y, q.z, q.w))


def base_to_sonar(ns: int = 0) -> Transform:
    """``base_link -> sonar``: the identity (the contract's sonar is at the CG, axes FLU)."""
    return Transform(ns, 'base_link', 'sonar', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


def _string(s: str) -> bytes:
    raw = s.encode('utf-8') + b'\0'
    return _U32.pack(len(raw)) + raw


def tf_message(transforms: Sequence[Transform]) -> bytes:
    """The CDR bytes (plain, little-endian, with their encapsulation header) of a TFMessage."""
    body = bytearray(_U32.pack(len(transforms)))
    for t in transforms:
        body += bytes(-len(body) % 4)
        sec, nanosec = divmod(t.ns, _NS)
        body += _STAMP.pack(sec, nanosec) + _string(t.parent)
        body += bytes(-len(body) % 4) + _string(t.child)
        body += bytes(-len(body) % 8) + _7D.pack(*t.translation, *t.rotation)
    return LE_HEADER + bytes(body)


def odometry_transform(data: bytes) -> Transform:
    """The transform an ``nav_msgs/msg/Odometry``'s CDR bytes state: its child frame's pose in
    its header frame at its stamp (``map -> base_link`` for ``/remus/state``, whoever
    publishes it: a foreign dynamics' Odometry gives its tf too)."""
    parts = _reader(data, 'nav_msgs/msg/Odometry')
    ns = parts.stamp()
    parent = parts.string()
    child = parts.string()
    v = parts.take('7d', 56, 8)
    return Transform(ns, parent, child, v[:3], v[3:])


class _reader:
    """Aligned reads from plain CDR bytes, naming ``what`` in every error."""

    def __init__(self, data: bytes, what: str) -> None:
        if len(data) < 8 or data[:2] not in (b'\x00\x01', b'\x00\x00'):
            raise CdrError(f'{what}: not plain CDR (encapsulation {bytes(data[:4])!r})')
        self.end = '<' if data[1] == 1 else '>'
        self.body, self.pos, self.what = memoryview(data)[4:], 0, what

    def take(self, fmt: str, size: int, align: int) -> tuple:
        self.pos += -self.pos % align
        if self.pos + size > len(self.body):
            raise CdrError(f'{self.what}: truncated at byte {self.pos + 4} (needs {size} more)')
        out = struct.unpack_from(self.end + fmt, self.body, self.pos)
        self.pos += size
        return out

    def string(self) -> str:
        (n,) = self.take('I', 4, 4)
        if n < 1 or self.pos + n > len(self.body):
            raise CdrError(f'{self.what}: bad string length {n} at byte {self.pos + 4}')
        raw = bytes(self.body[self.pos:self.pos + n - 1])
        self.pos += n
        return raw.decode('utf-8', 'replace')

    def stamp(self) -> int:
        sec, nanosec = self.take('iI', 8, 4)
        return int(sec) * _NS + int(nanosec)


def read_tf_message(data: bytes) -> list[Transform]:
    """The transforms of a TFMessage's CDR bytes (little- or big-endian); :class:`CdrError`
    naming the offset when the bytes are not one."""
    r = _reader(data, TF_TYPE)
    (count,) = r.take('I', 4, 4)
    if count > len(r.body) // 64:
        raise CdrError(f'{TF_TYPE}: {count} transforms cannot fit in {len(data)} bytes')
    out = []
    for _ in range(count):
        ns = r.stamp()
        parent = r.string()
        child = r.string()
        v = r.take('7d', 56, 8)
        out.append(Transform(ns, parent, child, v[:3], v[3:]))
    return out
