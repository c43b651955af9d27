"""Converters between the NED model's values and the contract's REP-103/REP-105 messages.

Every node builds and reads contract messages through these functions, so signs and frames are
decided once (with :mod:`remus_msgs_py.frames`). States are plain ``(north, east, psi, v, r)``
tuples here (the field order of ``remus_dynamics.model.VehicleState``), contacts two float64
arrays ``(range [m], bearing [rad, thesis sign: + starboard])`` of shape (k,).

Exactness: doubles the model computed travel unchanged where the lockstep needs them
(:data:`~remus_msgs_py.contract.STATE_NED`, PointCloud2 ``range``/``bearing``, the rudder
position); sign flips and swaps are exact; only viewer fields (quaternions, float32 x/y/z) round.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import numpy.typing as npt
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Odometry, Path
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, LaserScan, PointCloud2, PointField
from std_msgs.msg import Float64MultiArray, Header
from visualization_msgs.msg import Marker, MarkerArray

from .. import cdr
from .. import contract as c
from ..frames import (bearing_flu_to_frd, bearing_frd_to_flu, body_flu_to_frd, body_frd_to_flu,
                      enu_to_ned, enu_yaw_from_quaternion, enu_yaw_to_psi, ned_to_enu, psi_to_enu_yaw,
                      quaternion_from_enu_yaw)

__all__ = [
    'ConvertError', 'NedState', 'ack_msg', 'clock_msg', 'contacts_from_laserscan',
    'contacts_from_pointcloud', 'debug_from_msg', 'debug_msg', 'laserscan_from_contacts',
    'ns_of', 'obstacle_markers', 'odometry_msg', 'path_msg', 'pointcloud_from_contacts',
    'pose_msg', 'rudder_from_msg', 'rudder_msg', 'state_from_ned', 'state_from_odometry',
    'state_ned_msg', 'status_from_msg', 'status_msg', 'time_msg', 'waypoints_from_path',
    # the same messages as CDR bytes (publish with Publisher.publish(bytes), read raw=True)
    'ack_cdr', 'ack_from_cdr', 'clock_cdr', 'contacts_from_cdr', 'debug_cdr', 'debug_from_cdr',
    'joint_from_cdr', 'laserscan_cdr', 'odometry_cdr', 'pointcloud_cdr', 'pose_cdr', 'rudder_cdr', 'rudder_from_cdr',
    'state_from_ned_cdr', 'state_ned_cdr',
    # issue 13: the lost-ping cloud (contract.LOST_PING_HEIGHT)
    'lost_ping_cdr', 'ping_from_cdr',
]

FloatArray = npt.NDArray[np.float64]
NedState = tuple[float, float, float, float, float]
"""``(north, east, psi, v, r)`` in the model's units and signs."""

_POINT_DTYPE = np.dtype({'names': ['range', 'bearing', 'x', 'y', 'z'],
                         'formats': ['<f8', '<f8', '<f4', '<f4', '<f4'],
                         'offsets': [0, 8, 16, 20, 24], 'itemsize': 28})
_POINT_FIELDS = [PointField(name=n, offset=o, datatype=PointField.FLOAT64 if f == 'float64'
                            else PointField.FLOAT32, count=1)
                 for (n, f), o in zip(c.POINT_FIELDS, (0, 8, 16, 20, 24))]
_STD_NAMES = [f.name for f in _POINT_FIELDS]
_CLOUD = cdr.FixedCloud([cdr.Field(f.name, f.offset, f.datatype, f.count) for f in _POINT_FIELDS], _POINT_DTYPE)
_NP_OF_FIELD = {PointField.INT8: 'i1', PointField.UINT8: 'u1', PointField.INT16: 'i2',
                PointField.UINT16: 'u2', PointField.INT32: 'i4', PointField.UINT32: 'u4',
                PointField.FLOAT32: 'f4', PointField.FLOAT64: 'f8'}
_LEVEL_OK = b'\x00'
_LEVEL_WARN = b'\x01'
_LEVEL_ERROR = b'\x02'


class ConvertError(ValueError):
    """A message does not follow the contract; the text names the field and what was expected."""


_MAX_T = float(2 ** 31 - 1)
"""[s] the latest time a ``builtin_interfaces/Time`` (int32 seconds) can carry."""


def _check_time(t: float, where: str, name: str) -> None:
    """Raise unless field ``name`` [s] of ``where`` is a time a stamp can carry: in [0, 2**31 - 1)."""
    if not 0.0 <= t < _MAX_T:  # False for NaN too
        raise ConvertError(f'{where} {name}: expected a time in [0, {_MAX_T:.0f}) s, got {t!r}')


def _check_stamp(ns: int, where: str) -> int:
    """``ns`` when it is a stamp of simulation time (not negative), else raise."""
    if ns < 0:
        raise ConvertError(f'{where}: expected a stamp >= 0, got {ns / 1e9!r} s')
    return ns


def _check_finite(values: Sequence[float], names: Sequence[str], where: str) -> None:
    """Raise naming the first of ``values`` that is NaN or infinite."""
    total = sum(values)
    if total - total == 0.0:  # all finite: the per-step readers' fast path (inf - inf is NaN)
        return
    for name, v in zip(names, values):  # a NaN or inf, or finite values whose sum overflowed
        if not math.isfinite(v):
            raise ConvertError(f'{where}: expected a finite {name}, got {v!r}')


# -- time ------------------------------------------------------------------------------------

def time_msg(ns: int) -> Time:
    """``builtin_interfaces/Time`` for integer nanoseconds (see :func:`contract.stamp_ns`)."""
    out = Time()
    out.sec, out.nanosec = divmod(ns, 1_000_000_000)
    return out


def ns_of(stamp: Time) -> int:
    """Integer nanoseconds of a stamp."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def clock_msg(ns: int) -> Clock:
    """``/clock`` for simulation time ``ns``."""
    out = Clock()
    out.clock = time_msg(ns)
    return out


# -- vehicle state ---------------------------------------------------------------------------

def state_ned_msg(t: float, x: Sequence[float], out: Float64MultiArray | None = None) -> Float64MultiArray:
    """The lossless state message (layout :data:`contract.STATE_NED_FIELDS`)."""
    out = out if out is not None else Float64MultiArray()
    out.data = [t, x[0], x[1], x[2], x[3], x[4]]
    return out


def state_ned_cdr(t: float, x: Sequence[float]) -> bytes:
    """:func:`state_ned_msg` as CDR bytes (the doubles unchanged)."""
    return cdr.float64_array((t, x[0], x[1], x[2], x[3], x[4]))


def state_from_ned_cdr(data: bytes) -> tuple[float, NedState]:
    """:func:`state_from_ned` of the CDR bytes of a Float64MultiArray; bit-exact."""
    try:
        return _state_from_values(cdr.read_float64_array(data))
    except cdr.CdrError as exc:
        raise ConvertError(f'{c.STATE_NED.name}: {exc}') from None


def state_from_ned(msg: Float64MultiArray) -> tuple[float, NedState]:
    """``(t, (north, east, psi, v, r))`` from :func:`state_ned_msg`; bit-exact."""
    return _state_from_values(msg.data)


def _state_from_values(d: Sequence[float]) -> tuple[float, NedState]:
    if len(d) != len(c.STATE_NED_FIELDS):
        raise ConvertError(f'{c.STATE_NED.name}: expected {len(c.STATE_NED_FIELDS)} values '
                           f'{c.STATE_NED_FIELDS}, got {len(d)}')
    _check_finite(d, c.STATE_NED_FIELDS, c.STATE_NED.name)
    _check_time(d[0], c.STATE_NED.name, c.STATE_NED_FIELDS[0])
    return d[0], (d[1], d[2], d[3], d[4], d[5])


def _odometry_values(x: Sequence[float], speed: float, current: tuple[float, float]
                     ) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """REP-105 ``(pose, twist)`` of NED state ``x``: pose (px, py, pz, qx, qy, qz, qw) in ``map``,
    twist (vx, vy, vz, wx, wy, wz) in ``base_link`` over ground."""
    north, east, psi, v, r = x[0], x[1], x[2], x[3], x[4]
    q = quaternion_from_enu_yaw(psi_to_enu_yaw(psi))
    cn, ce = current
    if cn == 0.0 and ce == 0.0:
        u_g, v_g = speed, v
    else:
        cos_p, sin_p = math.cos(psi), math.sin(psi)
        u_g, v_g = speed + cn * cos_p + ce * sin_p, v - cn * sin_p + ce * cos_p
    px, py = ned_to_enu(north, east)
    vx, vy, wz = body_frd_to_flu(u_g, v_g, r)
    return (px, py, 0.0, 0.0, 0.0, q.z, q.w), (vx, vy, 0.0, 0.0, 0.0, wz)


def odometry_msg(ns: int, x: Sequence[float], speed: float, current: tuple[float, float] = (0.0, 0.0),
                 out: Odometry | None = None) -> Odometry:
    """REP-105 Odometry of state ``x`` at stamp ``ns``: pose in ``map`` (ENU), twist in ``base_link``.

    ``speed`` is the surge through the water U_o [m/s]; ``current`` (north, east) [m/s] is added
    so the twist is over ground, as REP-105 asks.
    """
    if out is None:
        out = Odometry()
        out.header.frame_id = c.FRAME_MAP
        out.child_frame_id = c.FRAME_BASE
    out.header.stamp = time_msg(ns)
    pose, twist = _odometry_values(x, speed, current)
    pos = out.pose.pose.position
    pos.x, pos.y = pose[0], pose[1]
    ori = out.pose.pose.orientation
    ori.z, ori.w = pose[5], pose[6]
    tw = out.twist.twist
    tw.linear.x, tw.linear.y = twist[0], twist[1]
    tw.angular.z = twist[5]
    return out


def odometry_cdr(ns: int, x: Sequence[float], speed: float, current: tuple[float, float] = (0.0, 0.0)) -> bytes:
    """:func:`odometry_msg` as CDR bytes."""
    pose, twist = _odometry_values(x, speed, current)
    return cdr.odometry(ns, c.FRAME_MAP, c.FRAME_BASE, pose, twist)


def state_from_odometry(msg: Odometry, psi_near: float | None = None) -> tuple[int, NedState]:
    """``(stamp ns, (north, east, psi, v, r))`` from any REP-105 Odometry.

    psi comes from the quaternion, so it is exact only to round-off; ``psi_near`` (the previous
    heading) unwraps it to the nearest turn. ``v`` is the over-ground sway (no current known).
    Raises :class:`ConvertError` for a negative stamp, a non-finite value or a zero quaternion.
    """
    p = msg.pose.pose.position
    o = msg.pose.pose.orientation
    tw = msg.twist.twist
    where = c.STATE.name
    ns = _check_stamp(ns_of(msg.header.stamp), where)
    _check_finite((p.x, p.y, o.x, o.y, o.z, o.w, tw.linear.y, tw.angular.z),
                  ('position.x', 'position.y', 'orientation.x', 'orientation.y', 'orientation.z',
                   'orientation.w', 'twist.linear.y', 'twist.angular.z'), where)
    if o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w < 1e-12:
        raise ConvertError(f'{where}: expected a unit orientation quaternion, got all zeros')
    psi = enu_yaw_to_psi(enu_yaw_from_quaternion(o.x, o.y, o.z, o.w))
    if psi_near is not None:
        psi += 2.0 * math.pi * round((psi_near - psi) / (2.0 * math.pi))
    north, east = enu_to_ned(p.x, p.y)
    _, v, r = body_flu_to_frd(tw.linear.x, tw.linear.y, tw.angular.z)
    return ns, (north, east, psi, v, r)


def _pose_values(x: Sequence[float]) -> tuple[float, ...]:
    q = quaternion_from_enu_yaw(psi_to_enu_yaw(x[2]))
    px, py = ned_to_enu(x[0], x[1])
    return (px, py, 0.0, 0.0, 0.0, q.z, q.w)


def pose_msg(ns: int, x: Sequence[float], out: PoseStamped | None = None) -> PoseStamped:
    """The vehicle pose in ``map`` for viewers."""
    if out is None:
        out = PoseStamped()
        out.header.frame_id = c.FRAME_MAP
    out.header.stamp = time_msg(ns)
    v = _pose_values(x)
    out.pose.position.x, out.pose.position.y = v[0], v[1]
    out.pose.orientation.z, out.pose.orientation.w = v[5], v[6]
    return out


def pose_cdr(ns: int, x: Sequence[float]) -> bytes:
    """:func:`pose_msg` as CDR bytes."""
    return cdr.pose_stamped(ns, c.FRAME_MAP, _pose_values(x))


# -- sonar contacts --------------------------------------------------------------------------

def _points(rng: FloatArray, bearing: FloatArray) -> npt.NDArray[np.void]:
    pts = np.empty(int(rng.shape[0]), dtype=_POINT_DTYPE)
    angle = bearing_frd_to_flu(bearing)  # thesis + starboard -> REP-103 + port, exact
    pts['range'] = rng
    pts['bearing'] = angle
    pts['x'] = rng * np.cos(angle)
    pts['y'] = rng * np.sin(angle)
    pts['z'] = 0.0
    return pts


def pointcloud_from_contacts(ns: int, rng: FloatArray, bearing: FloatArray,
                             frame: str = c.FRAME_SONAR) -> PointCloud2:
    """PointCloud2 of one ping (fields :data:`contract.POINT_FIELDS`), in return order."""
    k = int(rng.shape[0])
    out = PointCloud2()
    out.header.stamp = time_msg(ns)
    out.header.frame_id = frame
    out.height, out.width = 1, k
    out.fields = _POINT_FIELDS
    out.is_bigendian = False
    out.point_step = _POINT_DTYPE.itemsize
    out.row_step = out.point_step * k
    out.data = _points(rng, bearing).tobytes()
    out.is_dense = True
    return out


def pointcloud_cdr(ns: int, rng: FloatArray, bearing: FloatArray, frame: str = c.FRAME_SONAR) -> bytes:
    """:func:`pointcloud_from_contacts` as CDR bytes."""
    return _CLOUD.encode(ns, frame, _points(rng, bearing))


def contacts_from_cdr(data: bytes) -> tuple[int, FloatArray, FloatArray]:
    """``(stamp ns, range, bearing)`` of the CDR bytes of any PointCloud2, as
    :func:`contacts_from_pointcloud`."""
    std = _CLOUD.read(data)
    if std is not None:  # remus-sonar's layout: no field walk
        return (_check_stamp(std[0], c.POINTS.name), std[1]['range'].astype(np.float64),
                bearing_flu_to_frd(std[1]['bearing']))
    try:
        view = cdr.read_point_cloud(data)
    except cdr.CdrError as exc:
        raise ConvertError(f'{c.POINTS.name}: {exc}') from None
    return (_check_stamp(view.ns, c.POINTS.name),
            *contacts_from_pointcloud(view))  # type: ignore[arg-type]


def lost_ping_cdr(ns: int, frame: str = c.FRAME_SONAR) -> bytes:
    """The cloud marking the ping at ``ns`` as lost (:data:`contract.LOST_PING_HEIGHT`): height
    0, width 0, the usual fields, no data."""
    from rclpy.serialization import serialize_message
    msg = PointCloud2()
    msg.header.stamp = time_msg(ns)
    msg.header.frame_id = frame
    msg.height, msg.width = c.LOST_PING_HEIGHT, 0
    msg.fields = list(_POINT_FIELDS)
    msg.is_bigendian = False
    msg.point_step, msg.row_step = _POINT_DTYPE.itemsize, 0
    msg.is_dense = True
    data: bytes = serialize_message(msg)
    return data


def ping_from_cdr(data: bytes) -> tuple[int, FloatArray, FloatArray, bool]:
    """``(stamp ns, range, bearing, lost)``: :func:`contacts_from_cdr`, and whether the cloud is
    the lost-ping marker (height :data:`contract.LOST_PING_HEIGHT`, width 0; no contacts)."""
    std = _CLOUD.read(data)
    if std is not None:  # height 1: a ping made, empty or not
        return (_check_stamp(std[0], c.POINTS.name), std[1]['range'].astype(np.float64),
                bearing_flu_to_frd(std[1]['bearing']), False)
    try:
        view = cdr.read_point_cloud(data)
    except cdr.CdrError as exc:
        raise ConvertError(f'{c.POINTS.name}: {exc}') from None
    ns = _check_stamp(view.ns, c.POINTS.name)
    if view.height == c.LOST_PING_HEIGHT and view.width == 0:
        return ns, np.empty(0), np.empty(0), True
    return (ns, *contacts_from_pointcloud(view), False)  # type: ignore[arg-type]


def contacts_from_pointcloud(msg: PointCloud2) -> tuple[FloatArray, FloatArray]:
    """``(range, bearing)`` (thesis sign) of a PointCloud2, from a remus-sonar or any driver.

    Uses the ``range`` and ``bearing`` fields when present (exact); otherwise computes them from
    ``x`` and ``y`` in the sonar frame. Raises :class:`ConvertError` naming what is missing or
    inconsistent (a field past the point, data shorter than the points).
    """
    where = c.POINTS.name
    if msg.is_bigendian:
        raise ConvertError(f'{where}: big-endian clouds are not supported')
    fields = {f.name: f for f in msg.fields}
    n = msg.width * msg.height
    if n == 0:
        return np.empty(0), np.empty(0)
    if len(msg.data) < n * msg.point_step:
        raise ConvertError(f'{where}: expected {n} points of {msg.point_step} bytes '
                           f'(width {msg.width} x height {msg.height}), got {len(msg.data)} bytes of data')
    if msg.point_step == _POINT_DTYPE.itemsize and [f.name for f in msg.fields] == _STD_NAMES \
            and all(f.offset == g.offset and f.datatype == g.datatype for f, g in zip(msg.fields, _POINT_FIELDS)):
        std = np.frombuffer(msg.data, dtype=_POINT_DTYPE, count=n)
        return std['range'].astype(np.float64), bearing_flu_to_frd(std['bearing'])
    have = [name for name in ('range', 'bearing', 'x', 'y') if name in fields]
    try:
        formats = ['<' + _NP_OF_FIELD[fields[h].datatype] for h in have]
    except KeyError as exc:
        raise ConvertError(f'{where}: unsupported field datatype {exc}') from None
    for name, fmt in zip(have, formats):
        if fields[name].offset + np.dtype(fmt).itemsize > msg.point_step:
            raise ConvertError(f'{where}: field {name!r} at offset {fields[name].offset} does not fit '
                               f'in a point_step of {msg.point_step} bytes')
    dtype = np.dtype({'names': have, 'formats': formats,
                      'offsets': [fields[h].offset for h in have], 'itemsize': msg.point_step})
    pts = np.frombuffer(msg.data, dtype=dtype, count=n)
    if 'range' in fields and 'bearing' in fields:
        return pts['range'].astype(np.float64), bearing_flu_to_frd(pts['bearing'].astype(np.float64))
    if 'x' in fields and 'y' in fields:
        x = pts['x'].astype(np.float64)
        y = pts['y'].astype(np.float64)
        return np.hypot(x, y), bearing_flu_to_frd(np.arctan2(y, x))
    raise ConvertError(f"{where}: expected fields 'range' and 'bearing' or 'x' and 'y', got {sorted(fields)}")


def _scan_values(rng: FloatArray, bearing: FloatArray, half_fov: float | None, increment: float
                 ) -> tuple[float, float, npt.NDArray[np.float32]]:
    """``(angle_min, angle_max, ranges)`` of the LaserScan view of one ping."""
    if half_fov is None:
        angle_min, count = -math.pi, int(round(2.0 * math.pi / increment))
    else:
        count = int(round(2.0 * half_fov / increment)) + 1
        angle_min = -half_fov
    ranges = np.full(count, np.inf, dtype=np.float32)
    if rng.size:
        angle = np.mod(bearing_frd_to_flu(bearing) + np.pi, 2.0 * np.pi) - np.pi
        k = np.rint((angle - angle_min) / increment).astype(np.intp)
        if half_fov is None:
            k %= count
        ok = (k >= 0) & (k < count)
        np.minimum.at(ranges, k[ok], rng[ok].astype(np.float32))
    return angle_min, angle_min + (count - 1) * increment, ranges


def laserscan_from_contacts(ns: int, rng: FloatArray, bearing: FloatArray, *, max_range: float,
                            half_fov: float | None, increment: float = math.pi / 180.0,
                            frame: str = c.FRAME_SONAR) -> LaserScan:
    """LaserScan view of one ping: one beam per ``increment`` [rad], nearest return, +inf if none.

    ``half_fov`` None means the full circle. Bearings are wrapped to (-pi, pi] for the view.
    """
    angle_min, angle_max, ranges = _scan_values(rng, bearing, half_fov, increment)
    out = LaserScan()
    out.header.stamp = time_msg(ns)
    out.header.frame_id = frame
    out.angle_min = angle_min
    out.angle_max = angle_max
    out.angle_increment = increment
    out.range_min = 0.0
    out.range_max = max_range
    out.ranges = ranges.tolist()
    return out


def laserscan_cdr(ns: int, rng: FloatArray, bearing: FloatArray, *, max_range: float,
                  half_fov: float | None, increment: float = math.pi / 180.0,
                  frame: str = c.FRAME_SONAR) -> bytes:
    """:func:`laserscan_from_contacts` as CDR bytes (the float32 fields rounded as rclpy does)."""
    angle_min, angle_max, ranges = _scan_values(rng, bearing, half_fov, increment)
    return cdr.laser_scan(ns, frame, (angle_min, angle_max, increment), (0.0, 0.0), (0.0, max_range), ranges)


def contacts_from_laserscan(msg: LaserScan) -> tuple[FloatArray, FloatArray]:
    """``(range, bearing)`` (thesis sign) of every beam with a return in [range_min, range_max].

    Raises :class:`ConvertError` for a negative stamp, non-finite angles, a zero increment with
    more than one beam, or a beam count that does not span angle_min..angle_max (one beam of
    slack, for drivers that count the fan's ends differently).
    """
    where = c.SCAN.name
    _check_stamp(ns_of(msg.header.stamp), where)
    _check_finite((msg.angle_min, msg.angle_max, msg.angle_increment),
                  ('angle_min', 'angle_max', 'angle_increment'), where)
    beams = len(msg.ranges)
    if beams > 1:
        if msg.angle_increment == 0.0:
            raise ConvertError(f'{where}: expected a non-zero angle_increment for {beams} beams')
        span = msg.angle_min + (beams - 1) * msg.angle_increment - msg.angle_max
        if abs(span) > abs(msg.angle_increment) * 1.01 + 1e-6:
            raise ConvertError(f'{where}: {beams} beams of {msg.angle_increment!r} rad from '
                               f'angle_min {msg.angle_min!r} end at '
                               f'{msg.angle_max + span!r}, not at angle_max {msg.angle_max!r}')
    r = np.asarray(msg.ranges, dtype=np.float64)
    k = np.flatnonzero(np.isfinite(r) & (r >= msg.range_min) & (r <= msg.range_max))
    angle = msg.angle_min + k * msg.angle_increment
    return r[k], bearing_flu_to_frd(angle)


# -- rudder, debug, acknowledgements -------------------------------------------------------

def rudder_msg(ns: int, delta: float, out: JointState | None = None) -> JointState:
    """The rudder command answering the state stamped ``ns``; ``delta`` [rad], thesis sign."""
    if out is None:
        out = JointState()
        out.header.frame_id = c.FRAME_BASE
        out.name = [c.RUDDER_JOINT]
    out.header.stamp = time_msg(ns)
    out.position = [delta]
    return out


def rudder_from_msg(msg: JointState) -> tuple[int, float]:
    """``(stamp ns, delta)``; raises :class:`ConvertError` when there is no rudder joint, its
    position is not finite or the stamp is negative."""
    try:
        i = list(msg.name).index(c.RUDDER_JOINT)
        delta = float(msg.position[i])
    except (ValueError, IndexError):
        raise ConvertError(f"{c.RUDDER.name}: expected a joint named {c.RUDDER_JOINT!r} with a "
                           f'position, got names {list(msg.name)}') from None
    return _checked_rudder(ns_of(msg.header.stamp), delta)


def _checked_rudder(ns: int, delta: float) -> tuple[int, float]:
    _check_stamp(ns, c.RUDDER.name)
    if not math.isfinite(delta):
        raise ConvertError(f'{c.RUDDER.name}: expected a finite {c.RUDDER_JOINT} position, got {delta!r}')
    return ns, delta


def rudder_cdr(ns: int, delta: float) -> bytes:
    """:func:`rudder_msg` as CDR bytes."""
    return cdr.joint_state(ns, c.FRAME_BASE, (c.RUDDER_JOINT,), (delta,))


def rudder_from_cdr(data: bytes) -> tuple[int, float]:
    """:func:`rudder_from_msg` of the CDR bytes of any JointState."""
    return joint_from_cdr(data, c.RUDDER.name, c.RUDDER_JOINT)


def joint_from_cdr(data: bytes, where: str, joint: str) -> tuple[int, float]:
    """``(stamp ns, position)`` of the joint named ``joint`` in the CDR bytes of any
    JointState on topic ``where``: the rudder's and the stern plane's one reader. ConvertError
    (naming ``where``) for no such joint, a non-finite position or a negative stamp."""
    try:
        msg = cdr.read_joint_state(data)
    except cdr.CdrError as exc:
        raise ConvertError(f'{where}: {exc}') from None
    try:
        position = float(msg.position[msg.name.index(joint)])
    except (ValueError, IndexError):
        raise ConvertError(f"{where}: expected a joint named {joint!r} with a "
                           f'position, got names {msg.name}') from None
    _check_stamp(msg.ns, where)
    if not math.isfinite(position):
        raise ConvertError(f'{where}: expected a finite {joint} position, got {position!r}')
    return msg.ns, position


def debug_msg(values: c.DebugValues, out: Float64MultiArray | None = None) -> Float64MultiArray:
    """Autopilot internals, built by name as :class:`contract.DebugValues` (the order of
    :data:`contract.DEBUG_FIELDS`)."""
    out = out if out is not None else Float64MultiArray()
    out.data = [float(v) for v in values]
    return out


def debug_from_msg(msg: Float64MultiArray) -> dict[str, float]:
    """The debug values by name; raises :class:`ConvertError` on a wrong length or a ``t``
    no stamp can carry."""
    return _debug_values(msg.data)


def _debug_values(values: Sequence[float]) -> dict[str, float]:
    """By name, :data:`contract.DEBUG_FIELDS` or, from a 3-D run, :data:`contract.DEBUG3D_FIELDS`."""
    if len(values) not in (len(c.DEBUG_FIELDS), len(c.DEBUG3D_FIELDS)):
        raise ConvertError(f'{c.DEBUG.name}: expected {len(c.DEBUG_FIELDS)} values (3-D run: '
                           f'{len(c.DEBUG3D_FIELDS)}), got {len(values)}')
    _check_time(values[0], c.DEBUG.name, c.DEBUG_FIELDS[0])
    return dict(zip(c.DEBUG_FIELDS if len(values) == len(c.DEBUG_FIELDS) else c.DEBUG3D_FIELDS, values))


def debug_cdr(values: c.DebugValues) -> bytes:
    """:func:`debug_msg` as CDR bytes."""
    return cdr.float64_array([float(v) for v in values])


def debug_from_cdr(data: bytes) -> dict[str, float]:
    """:func:`debug_from_msg` of the CDR bytes of a Float64MultiArray."""
    try:
        values = cdr.read_float64_array(data)
    except cdr.CdrError as exc:
        raise ConvertError(f'{c.DEBUG.name}: {exc}') from None
    return _debug_values(values)


def ack_cdr(ns: int, participant: str) -> bytes:
    """:func:`ack_msg` as CDR bytes."""
    return cdr.header(ns, participant)


def ack_from_cdr(data: bytes) -> tuple[int, str]:
    """``(stamp ns, participant)`` of the CDR bytes of an ack."""
    try:
        ns, participant = cdr.read_header(data)
    except cdr.CdrError as exc:
        raise ConvertError(f'{c.ACK.name}: {exc}') from None
    return _check_stamp(ns, c.ACK.name), participant


def clock_cdr(ns: int) -> bytes:
    """:func:`clock_msg` as CDR bytes."""
    return cdr.clock(ns)


def ack_msg(ns: int, participant: str) -> Header:
    """Lockstep acknowledgement of the state stamped ``ns`` by ``participant``."""
    out = Header()
    out.stamp = time_msg(ns)
    out.frame_id = participant
    return out


# -- mission ---------------------------------------------------------------------------------

def path_msg(start: tuple[float, float], waypoints: Sequence[tuple[float, float]]) -> Path:
    """The mission Path: poses[0] = start, then the waypoints (NED in, ENU out, exact)."""
    out = Path()
    out.header.frame_id = c.FRAME_MAP
    prev = start
    for k, (north, east) in enumerate([start, *waypoints]):
        p = PoseStamped()
        p.header.frame_id = c.FRAME_MAP
        p.pose.position.x, p.pose.position.y = ned_to_enu(north, east)
        if k > 0:
            q = quaternion_from_enu_yaw(psi_to_enu_yaw(math.atan2(east - prev[1], north - prev[0])))
            p.pose.orientation.z, p.pose.orientation.w = q.z, q.w
        out.poses.append(p)
        prev = (north, east)
    return out


def waypoints_from_path(msg: Path) -> tuple[tuple[float, float], list[tuple[float, float]]]:
    """``(start, waypoints)`` NED from :func:`path_msg`; raises when there is no waypoint or a
    position is not finite (a leg of zero length is the track's to refuse:
    ``remus_autopilot.guidance.make_track``)."""
    pts = [enu_to_ned(p.pose.position.x, p.pose.position.y) for p in msg.poses]
    if len(pts) < 2:
        raise ConvertError(f'{c.PATH.name}: expected the start and at least one waypoint, got {len(pts)} poses')
    for k, (north, east) in enumerate(pts):
        _check_finite((east, north), (f'poses[{k}] x', f'poses[{k}] y'), c.PATH.name)
    return pts[0], pts[1:]


def obstacle_markers(names: Sequence[str], points: Sequence[FloatArray], spacing: float = 1.0) -> MarkerArray:
    """One CUBE_LIST marker per obstacle (points NED shape (n, 2) in, ENU out)."""
    out = MarkerArray()
    for i, (name, pts) in enumerate(zip(names, points)):
        m = Marker()
        m.header.frame_id = c.FRAME_MAP
        m.ns = 'obstacles'
        m.id = i
        m.type = Marker.CUBE_LIST
        m.action = Marker.ADD
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = m.scale.z = spacing
        m.color.r, m.color.g, m.color.b, m.color.a = 0.9, 0.3, 0.1, 0.8
        m.text = name
        enu = ned_to_enu(*np.asarray(pts, dtype=np.float64).reshape(-1, 2).T)
        m.points = [Point(x=x, y=y, z=0.0) for x, y in zip(*(a.tolist() for a in enu))]
        out.markers.append(m)
    return out


def status_msg(state: str, waypoint: int, waypoints: int, t: float, reason: str = '',
               degraded: str = '') -> DiagnosticStatus:
    """Mission status (keys :data:`contract.STATUS_KEYS`); level ERROR when aborted, WARN while
    ``degraded`` (the reason, '' when not)."""
    if state not in c.MISSION_STATES:
        raise ValueError(f'mission state must be one of {c.MISSION_STATES}, got {state!r}')
    out = DiagnosticStatus()
    out.level = _LEVEL_ERROR if state == 'aborted' else _LEVEL_WARN if degraded else _LEVEL_OK
    out.name = 'remus_mission'
    out.message = state if not reason else f'{state}: {reason}'
    if degraded:
        out.message += f' (degraded: {degraded})'
    out.values = [KeyValue(key=k, value=str(v)) for k, v in
                  zip(c.STATUS_KEYS, (state, waypoint, waypoints, repr(t), reason, degraded))]
    return out


def status_from_msg(msg: DiagnosticStatus) -> dict[str, str]:
    """Status values by key (missing keys are absent)."""
    return {kv.key: kv.value for kv in msg.values}
