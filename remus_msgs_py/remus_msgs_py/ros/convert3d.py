"""The 3-D (``vertical``) run's messages: its state, pose, contacts with elevation, stern-plane
and speed commands; the planar ones are :mod:`.convert`'s and stay exactly as they are.

A 3-D state is the 12-tuple of :data:`~remus_msgs_py.contract.STATE_NED3D_FIELDS` after ``t``:
``(north, east, psi, v, r, z, theta, w, q, u, rudder_applied, stern_applied)`` in the model's
units and signs. Exactness as in :mod:`.convert`: the model's doubles travel unchanged
(:data:`~remus_msgs_py.contract.STATE_NED`, the cloud's ``range``/``bearing``/``elevation``,
the stern-plane position, the speed command); only viewer fields (quaternion, float32 x/y/z) round.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import numpy.typing as npt

from .. import cdr
from .. import contract as c
from ..frames import (bearing_flu_to_frd, bearing_frd_to_flu, body_frd_to_flu, depth_to_enu_z,
                      ned_to_enu, psi_to_enu_yaw, quaternion_from_enu_yaw_pitch, theta_to_flu_pitch,
                      vertical_frd_to_flu)
from .convert import ConvertError, _check_finite, _check_stamp, _check_time, joint_from_cdr

__all__ = ['NedState3D', 'contacts3d_from_cdr', 'odometry3d_cdr', 'pointcloud3d_cdr',
           'pose3d_cdr', 'speed_command_cdr', 'speed_command_from_cdr', 'state3d_from_ned_cdr',
           'state_ned3d_cdr', 'stern_plane_cdr', 'stern_plane_from_cdr']

FloatArray = npt.NDArray[np.float64]
NedState3D = tuple[float, ...]
"""``(north, east, psi, v, r, z, theta, w, q, u, rudder_applied, stern_applied)``."""
_N3 = len(c.STATE_NED3D_FIELDS)

_POINT3D_DTYPE = np.dtype({'names': [n for n, _ in c.POINT_FIELDS_3D],
                           'formats': ['<f8', '<f8', '<f8', '<f4', '<f4', '<f4', 'u1'],
                           'offsets': [0, 8, 16, 24, 28, 32, 36], 'itemsize': 40})
_DATATYPE = {'float64': 8, 'float32': 7, 'uint8': 2}  # sensor_msgs/PointField constants
_CLOUD3D = cdr.FixedCloud([cdr.Field(n, _POINT3D_DTYPE.fields[n][1], _DATATYPE[f])
                           for n, f in c.POINT_FIELDS_3D], _POINT3D_DTYPE)


# -- state -----------------------------------------------------------------------------------

def state_ned3d_cdr(t: float, x: Sequence[float]) -> bytes:
    """The lossless 3-D state (layout :data:`contract.STATE_NED3D_FIELDS`) as CDR bytes."""
    return cdr.float64_array((t, *x))


def state3d_from_ned_cdr(data: bytes) -> tuple[float, NedState3D]:
    """``(t, 3-D state)`` of :func:`state_ned3d_cdr`'s bytes, bit-exact; :class:`ConvertError`
    for a wrong length (e.g. a planar state), a non-finite value or a time no stamp can carry."""
    try:
        d = cdr.read_float64_array(data)
    except cdr.CdrError as exc:
        raise ConvertError(f'{c.STATE_NED.name}: {exc}') from None
    if len(d) != _N3:
        raise ConvertError(f'{c.STATE_NED.name}: expected {_N3} values {c.STATE_NED3D_FIELDS} '
                           f'(a 3-D state), got {len(d)}')
    _check_finite(d, c.STATE_NED3D_FIELDS, c.STATE_NED.name)
    _check_time(d[0], c.STATE_NED.name, 't')
    return d[0], tuple(d[1:])


def _pose3d(x: Sequence[float]) -> tuple[float, ...]:
    q = quaternion_from_enu_yaw_pitch(psi_to_enu_yaw(x[2]), theta_to_flu_pitch(x[6]))
    px, py = ned_to_enu(x[0], x[1])
    return (px, py, depth_to_enu_z(x[5]), q.x, q.y, q.z, q.w)


def odometry3d_cdr(ns: int, x: Sequence[float], current: tuple[float, float] = (0.0, 0.0)) -> bytes:
    """REP-105 Odometry of a 3-D state: position z = -depth, orientation yaw then pitch; twist in
    ``base_link`` over ground (linear.x = u plus the current's surge component, linear.y =
    -(sway over ground), linear.z = -w, angular.y = -q, angular.z = -r)."""
    psi, v, r, u = x[2], x[3], x[4], x[9]
    cn, ce = current
    if cn == 0.0 and ce == 0.0:
        u_g, v_g = u, v
    else:
        cos_p, sin_p = math.cos(psi), math.sin(psi)
        u_g, v_g = u + cn * cos_p + ce * sin_p, v - cn * sin_p + ce * cos_p
    vx, vy, wz = body_frd_to_flu(u_g, v_g, r)
    vz, wy = vertical_frd_to_flu(x[7], x[8])
    return cdr.odometry(ns, c.FRAME_MAP, c.FRAME_BASE, _pose3d(x), (vx, vy, vz, 0.0, wy, wz))


def pose3d_cdr(ns: int, x: Sequence[float]) -> bytes:
    """The 3-D vehicle pose in ``map`` for viewers."""
    return cdr.pose_stamped(ns, c.FRAME_MAP, _pose3d(x))


# -- contacts --------------------------------------------------------------------------------

def pointcloud3d_cdr(ns: int, rng: FloatArray, bearing: FloatArray, elevation: FloatArray,
                     seabed: npt.NDArray[np.bool_], frame: str = c.FRAME_SONAR) -> bytes:
    """PointCloud2 of one 3-D ping (fields :data:`contract.POINT_FIELDS_3D`), in return order;
    ``bearing`` thesis sign (+ starboard), ``elevation`` [rad, + up], ``seabed`` True for a
    seabed return."""
    pts = np.zeros(int(rng.shape[0]), dtype=_POINT3D_DTYPE)
    angle = bearing_frd_to_flu(bearing)
    pts['range'] = rng
    pts['bearing'] = angle
    pts['elevation'] = elevation
    horizontal = rng * np.cos(elevation)
    pts['x'] = horizontal * np.cos(angle)
    pts['y'] = horizontal * np.sin(angle)
    pts['z'] = rng * np.sin(elevation)
    pts['seabed'] = seabed
    return _CLOUD3D.encode(ns, frame, pts)


def contacts3d_from_cdr(data: bytes) -> tuple[int, FloatArray, FloatArray, FloatArray,
                                               npt.NDArray[np.bool_]]:
    """``(stamp ns, range [m], bearing [rad, thesis sign], elevation [rad, + up], seabed)`` of a
    3-D cloud (:func:`pointcloud3d_cdr`'s layout, exactly); :class:`ConvertError` otherwise."""
    got = _CLOUD3D.read(data)
    if got is None:
        try:
            view = cdr.read_point_cloud(data)
        except cdr.CdrError as exc:
            raise ConvertError(f'{c.POINTS.name}: {exc}') from None
        raise ConvertError(f'{c.POINTS.name}: expected a 3-D cloud with fields '
                           f'{[n for n, _ in c.POINT_FIELDS_3D]} in that layout, got '
                           f'{[f.name for f in view.fields]}')
    ns, pts = got
    return (_check_stamp(ns, c.POINTS.name), pts['range'].astype(np.float64),
            bearing_flu_to_frd(pts['bearing'].astype(np.float64)),
            pts['elevation'].astype(np.float64), pts['seabed'] != 0)


# -- commands --------------------------------------------------------------------------------

def stern_plane_cdr(ns: int, delta_s: float) -> bytes:
    """The stern-plane command answering the state stamped ``ns`` [rad, Prestero's sign]."""
    return cdr.joint_state(ns, c.FRAME_BASE, (c.STERN_PLANE_JOINT,), (delta_s,))


def stern_plane_from_cdr(data: bytes) -> tuple[int, float]:
    """``(stamp ns, delta_s)`` of any JointState with a ``stern_plane`` joint; ConvertError
    for none, a non-finite position or a negative stamp."""
    return joint_from_cdr(data, c.STERN_PLANE.name, c.STERN_PLANE_JOINT)


def speed_command_cdr(ns: int, speed: float) -> bytes:
    """The speed command answering the state stamped ``ns``: twist.linear.x = ``speed`` [m/s]."""
    return cdr.twist_stamped(ns, c.FRAME_BASE, (speed, 0.0, 0.0, 0.0, 0.0, 0.0))


def speed_command_from_cdr(data: bytes) -> tuple[int, float]:
    """``(stamp ns, speed [m/s])`` of a TwistStamped; ConvertError for a speed that is not a
    finite number > 0 or a negative stamp."""
    where = c.SPEED_COMMAND.name
    try:
        ns, _, twist = cdr.read_twist_stamped(data)
    except cdr.CdrError as exc:
        raise ConvertError(f'{where}: {exc}') from None
    _check_stamp(ns, where)
    if not (math.isfinite(twist[0]) and twist[0] > 0.0):
        raise ConvertError(f'{where}: expected a finite twist.linear.x > 0 m/s, got {twist[0]!r}')
    return ns, twist[0]
