"""Hand-written CDR (XCDR1, plain) encoders and decoders for the contract's per-step messages.

They build or read the serialised bytes with :mod:`struct`/numpy in a few microseconds, where
rclpy converts to and from C structs (figures: docs/performance.md). The nodes publish the bytes
and subscribe with ``raw=True``; on the wire these are ordinary messages of the contract types.

Layout (OMG CDR as rmw_fastrtps writes it): a 4-byte encapsulation header (``00 01 00 00``
little-endian, ``00 00 00 00`` big-endian); every primitive aligned to its own size *relative to
the end of that header*; a string is a uint32 length counting a terminating NUL, then the bytes
and the NUL; a sequence is a uint32 count, then the elements; fixed arrays have no count.
Encoders write little-endian without trailing padding; decoders accept either endianness and
ignore trailing bytes (Fast DDS leaves its padding uninitialised: compare decoded messages, never
bytes). No frames or signs here (:mod:`remus_msgs_py.ros.convert`); stamps are integer ns.
"""
from __future__ import annotations

import struct
from typing import NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

__all__ = [
    'CdrError', 'DiagnosticStatusView', 'Field', 'FixedCloud', 'JointStateView', 'PointCloudView', 'clock', 'float64_array',
    'header', 'joint_state', 'laser_scan', 'odometry', 'point_cloud', 'pose_stamped',
    'read_diagnostic_array', 'read_float64_array', 'read_header', 'read_joint_state', 'read_point_cloud', 'read_twist_stamped',
    'twist_stamped',
]

LE_HEADER = b'\x00\x01\x00\x00'
"""Encapsulation header of plain little-endian CDR."""
_NS = 1_000_000_000
_ZERO36 = bytes(36 * 8)
_TIME = struct.Struct('<iI')
_STRLEN = struct.Struct('<I')
_CLOCK = struct.Struct('<4siI')
_ARRAY_HEAD = struct.Struct('<III4x')  # dims count 0, data_offset, data count, pad to 8
_7D = struct.Struct('<7d')
_6D = struct.Struct('<6d')


class CdrError(ValueError):
    """Bytes that are not the expected CDR message; the text names the type and the offset."""


# -- writing -------------------------------------------------------------------------------

def _pad(n: int, size: int) -> bytes:
    """Padding after ``n`` body bytes (header excluded) to align the next value to ``size``."""
    return bytes(-n % size)


def _string(s: str) -> bytes:
    raw = s.encode('utf-8') + b'\0'
    return _STRLEN.pack(len(raw)) + raw


def _header_body(ns: int, frame_id: str) -> bytes:
    sec, nanosec = divmod(ns, _NS)
    return _TIME.pack(sec, nanosec) + _string(frame_id)


def clock(ns: int) -> bytes:
    """``rosgraph_msgs/msg/Clock`` at ``ns``."""
    sec, nanosec = divmod(ns, _NS)
    return _CLOCK.pack(LE_HEADER, sec, nanosec)


def header(ns: int, frame_id: str) -> bytes:
    """``std_msgs/msg/Header`` (the lockstep ack)."""
    return LE_HEADER + _header_body(ns, frame_id)


def float64_array(values: Sequence[float] | npt.NDArray[np.float64]) -> bytes:
    """``std_msgs/msg/Float64MultiArray`` with an empty layout (no dims, data_offset 0)."""
    data = np.asarray(values, dtype='<f8')
    if not data.size:  # no padding before an empty sequence
        return LE_HEADER + bytes(12)
    return LE_HEADER + _ARRAY_HEAD.pack(0, 0, data.size) + data.tobytes()


def joint_state(ns: int, frame_id: str, names: Sequence[str], position: Sequence[float]) -> bytes:
    """``sensor_msgs/msg/JointState`` with names and positions (velocity and effort empty)."""
    body = bytearray(_header_body(ns, frame_id))
    body += _pad(len(body), 4) + _STRLEN.pack(len(names))
    for name in names:
        body += _pad(len(body), 4) + _string(name)
    body += _pad(len(body), 4) + _STRLEN.pack(len(position))
    if len(position):
        body += _pad(len(body), 8) + struct.pack(f'<{len(position)}d', *position)
    body += _pad(len(body), 4) + b'\0' * 8  # velocity [], effort []
    return LE_HEADER + bytes(body)


def pose_stamped(ns: int, frame_id: str, pose: Sequence[float]) -> bytes:
    """``geometry_msgs/msg/PoseStamped``; ``pose`` = (px, py, pz, qx, qy, qz, qw)."""
    body = _header_body(ns, frame_id)
    return LE_HEADER + body + _pad(len(body), 8) + _7D.pack(*pose)


def twist_stamped(ns: int, frame_id: str, twist: Sequence[float]) -> bytes:
    """``geometry_msgs/msg/TwistStamped``; ``twist`` = (vx, vy, vz, wx, wy, wz)."""
    body = _header_body(ns, frame_id)
    return LE_HEADER + body + _pad(len(body), 8) + _6D.pack(*twist)


def odometry(ns: int, frame_id: str, child_frame_id: str, pose: Sequence[float],
             twist: Sequence[float]) -> bytes:
    """``nav_msgs/msg/Odometry`` with zero covariances; ``pose`` = (px, py, pz, qx, qy, qz, qw),
    ``twist`` = (vx, vy, vz, wx, wy, wz)."""
    body = bytearray(_header_body(ns, frame_id))
    body += _pad(len(body), 4) + _string(child_frame_id)
    body += _pad(len(body), 8) + _7D.pack(*pose) + _ZERO36 + _6D.pack(*twist) + _ZERO36
    return LE_HEADER + bytes(body)


class Field(NamedTuple):
    """One ``sensor_msgs/msg/PointField``."""

    name: str
    offset: int
    datatype: int
    count: int = 1  # type: ignore[assignment]  # PointField's name, shadowing tuple.count


def point_cloud(ns: int, frame_id: str, fields: Sequence[Field], point_step: int, width: int,
                data: bytes, *, height: int = 1, is_bigendian: bool = False,
                is_dense: bool = True) -> bytes:
    """``sensor_msgs/msg/PointCloud2``; ``data`` is ``height * width * point_step`` bytes."""
    body = bytearray(_header_body(ns, frame_id))
    body += _pad(len(body), 4) + struct.pack('<III', height, width, len(fields))
    for f in fields:
        body += _pad(len(body), 4) + _string(f.name)
        body += _pad(len(body), 4) + struct.pack('<IB', f.offset, f.datatype)
        body += _pad(len(body), 4) + _STRLEN.pack(f.count)
    body += struct.pack('<?', is_bigendian)
    body += _pad(len(body), 4) + struct.pack('<III', point_step, point_step * width, len(data))
    body += data
    body += struct.pack('<?', is_dense)
    return LE_HEADER + bytes(body)


class FixedCloud:
    """PointCloud2 bytes of one fixed layout (``fields``, point record ``dtype``), height 1, dense:
    the sonar's clouds, written and read without walking the field list each time.

    The field block (count, fields, is_bigendian, point_step) always starts 4-aligned (after
    width), so its bytes do not depend on the frame name and are built once.
    """

    def __init__(self, fields: Sequence[Field], dtype: np.dtype) -> None:
        self.dtype = np.dtype(dtype)
        blk = bytearray(_STRLEN.pack(len(fields)))
        for f in fields:
            blk += _pad(len(blk), 4) + _string(f.name)
            blk += _pad(len(blk), 4) + struct.pack('<IB', f.offset, f.datatype)
            blk += _pad(len(blk), 4) + _STRLEN.pack(f.count)
        blk += b'\0'  # is_bigendian false
        blk += _pad(len(blk), 4) + _STRLEN.pack(self.dtype.itemsize)
        self.block = bytes(blk)
        self.fields = tuple(fields)

    def encode(self, ns: int, frame_id: str, points: npt.NDArray) -> bytes:
        """The cloud of ``points`` (a record array of :attr:`dtype`, shape (width,))."""
        head = _header_body(ns, frame_id)
        data = points.tobytes()
        width = int(points.shape[0])
        return b''.join((LE_HEADER, head, _pad(len(head), 4), struct.pack('<II', 1, width), self.block,
                         struct.pack('<II', self.dtype.itemsize * width, len(data)), data, b'\x01'))

    def read(self, data: bytes) -> tuple[int, npt.NDArray] | None:
        """``(stamp ns, points)`` when ``data`` is a cloud of exactly this layout, else None (then
        use :func:`read_point_cloud`). ``points`` is a read-only view into ``data``."""
        if len(data) < 16 or data[:4] != LE_HEADER:
            return None
        sec, nanosec, n = struct.unpack_from('<iII', data, 4)
        pos = 16 + n
        pos += -(pos - 4) % 4
        end = pos + 8 + len(self.block)
        if len(data) < end + 8 or data[pos + 8:end] != self.block:
            return None
        height, width = struct.unpack_from('<II', data, pos)
        count = struct.unpack_from('<I', data, end + 4)[0]
        if height != 1 or count != width * self.dtype.itemsize or end + 8 + count > len(data):
            return None
        return sec * _NS + nanosec, np.frombuffer(data, dtype=self.dtype, count=width, offset=end + 8)


def laser_scan(ns: int, frame_id: str, angles: Sequence[float], times: Sequence[float],
               limits: Sequence[float], ranges: npt.NDArray[np.float32],
               intensities: npt.NDArray[np.float32] | None = None) -> bytes:
    """``sensor_msgs/msg/LaserScan``: ``angles`` = (min, max, increment), ``times`` =
    (time_increment, scan_time), ``limits`` = (range_min, range_max), float32 arrays."""
    body = bytearray(_header_body(ns, frame_id))
    ranges = np.asarray(ranges, dtype='<f4')
    inten = np.asarray(intensities if intensities is not None else (), dtype='<f4')
    body += _pad(len(body), 4) + struct.pack('<7fI', *angles, *times, *limits, ranges.size)
    body += ranges.tobytes() + _STRLEN.pack(inten.size) + inten.tobytes()
    return LE_HEADER + bytes(body)


# -- reading -------------------------------------------------------------------------------

class _Reader:
    """A cursor over one serialised message; offsets are relative to the body (after the header)."""

    __slots__ = ('data', 'pos', 'end', 'what')

    def __init__(self, data: bytes, what: str) -> None:
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise CdrError(f'{what}: not plain CDR (encapsulation header {bytes(data[:4]).hex()!r})')
        self.data = data
        self.pos = 4
        self.end = '<' if data[1] == 1 else '>'
        self.what = what

    def take(self, fmt: str, size: int, align: int) -> tuple:
        self.pos += -(self.pos - 4) % align
        try:
            out = struct.unpack_from(self.end + fmt, self.data, self.pos)
        except struct.error:
            raise CdrError(f'{self.what}: truncated at byte {self.pos} of {len(self.data)}') from None
        self.pos += size
        return out

    def u32(self) -> int:
        return self.take('I', 4, 4)[0]

    def string(self) -> str:
        n = self.u32()
        raw = bytes(self.data[self.pos:self.pos + n])
        if n == 0 or len(raw) != n or raw[-1] != 0:
            raise CdrError(f'{self.what}: bad string of length {n} at byte {self.pos}')
        self.pos += n
        try:
            return raw[:-1].decode('utf-8')
        except UnicodeDecodeError as exc:
            raise CdrError(f'{self.what}: string at byte {self.pos - n} is not UTF-8 ({exc.reason} '
                           f'at {exc.start})') from None

    def stamp(self) -> int:
        sec, nanosec = self.take('iI', 8, 4)
        return sec * _NS + nanosec

    def array(self, dtype: str, size: int, n: int) -> npt.NDArray:
        if n:
            self.pos += -(self.pos - 4) % size
        end = self.pos + n * size
        if end > len(self.data):
            raise CdrError(f'{self.what}: sequence of {n} overruns the message at byte {self.pos}')
        out = np.frombuffer(self.data, dtype=self.end + dtype, count=n, offset=self.pos)
        self.pos = end
        return out

    def doubles(self) -> tuple[float, ...]:
        """A float64 sequence as Python floats (cheaper than numpy for a handful)."""
        n = self.u32()
        if not n:
            return ()
        return self.take(f'{n}d', 8 * n, 8)


def read_header(data: bytes) -> tuple[int, str]:
    """``(stamp ns, frame_id)`` of a ``std_msgs/msg/Header``."""
    r = _Reader(data, 'std_msgs/msg/Header')
    return r.stamp(), r.string()


def read_float64_array(data: bytes) -> tuple[float, ...]:
    """The ``data`` of a ``std_msgs/msg/Float64MultiArray`` as Python floats (bit-exact), any layout."""
    if len(data) >= 16 and data[:4] == LE_HEADER and data[4:8] == b'\0\0\0\0':  # no dims: fast path
        n = struct.unpack_from('<I', data, 12)[0]
        if n == 0:
            return ()
        try:
            return struct.unpack_from(f'<{n}d', data, 20)
        except struct.error:
            raise CdrError(f'std_msgs/msg/Float64MultiArray: {n} values overrun {len(data)} bytes') from None
    r = _Reader(data, 'std_msgs/msg/Float64MultiArray')
    for _ in range(r.u32()):
        r.string()
        r.take('II', 8, 4)
    r.u32()  # data_offset
    return tuple(r.array('f8', 8, r.u32()).tolist())


class JointStateView(NamedTuple):
    """The fields of a ``sensor_msgs/msg/JointState`` (arrays float64)."""

    ns: int
    frame_id: str
    name: list[str]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


def read_joint_state(data: bytes) -> JointStateView:
    r = _Reader(data, 'sensor_msgs/msg/JointState')
    ns, frame = r.stamp(), r.string()
    names = [r.string() for _ in range(r.u32())]
    return JointStateView(ns, frame, names, r.doubles(), r.doubles(), r.doubles())


def read_twist_stamped(data: bytes) -> tuple[int, str, tuple[float, ...]]:
    """``(stamp ns, frame_id, (vx, vy, vz, wx, wy, wz))`` of a ``geometry_msgs/msg/TwistStamped``."""
    r = _Reader(data, 'geometry_msgs/msg/TwistStamped')
    ns, frame = r.stamp(), r.string()
    return ns, frame, r.take('6d', 48, 8)


class PointCloudView(NamedTuple):
    """The fields of a ``sensor_msgs/msg/PointCloud2``; ``data`` a view into the message bytes."""

    ns: int
    frame_id: str
    height: int
    width: int
    fields: list[Field]
    is_bigendian: bool
    point_step: int
    row_step: int
    data: npt.NDArray[np.uint8]
    is_dense: bool


def read_point_cloud(data: bytes) -> PointCloudView:
    r = _Reader(data, 'sensor_msgs/msg/PointCloud2')
    ns, frame = r.stamp(), r.string()
    height, width, n = r.take('III', 12, 4)
    fields = []
    for _ in range(n):
        name = r.string()
        offset, datatype = r.take('IB', 5, 4)
        fields.append(Field(name, offset, datatype, r.u32()))
    bigendian = r.take('?', 1, 1)[0]
    point_step, row_step = r.take('II', 8, 4)
    raw = r.array('u1', 1, r.u32())
    dense = r.take('?', 1, 1)[0]
    return PointCloudView(ns, frame, height, width, fields, bool(bigendian), point_step, row_step, raw,
                          bool(dense))


class DiagnosticStatusView(NamedTuple):
    """One ``diagnostic_msgs/msg/DiagnosticStatus`` of a DiagnosticArray, read from CDR."""

    level: int
    name: str
    message: str
    hardware_id: str
    values: tuple[tuple[str, str], ...]


def read_diagnostic_array(data: bytes) -> tuple[int, list[DiagnosticStatusView]]:
    """``(stamp ns, statuses)`` of a ``diagnostic_msgs/msg/DiagnosticArray``'s CDR bytes (the
    realtime health the dynamics puts on ``/diagnostics``); CdrError naming the offset."""
    r = _Reader(data, 'diagnostic_msgs/msg/DiagnosticArray')
    ns = r.stamp()
    r.string()  # frame_id
    statuses = []
    for _ in range(r.u32()):
        (level,) = r.take('B', 1, 1)
        name, message, hardware_id = r.string(), r.string(), r.string()
        values = tuple((r.string(), r.string()) for _ in range(r.u32()))
        statuses.append(DiagnosticStatusView(level, name, message, hardware_id, values))
    return ns, statuses
