"""The one place where the thesis's NED/FRD frames meet REP-103/REP-105 ENU/FLU messages.

Inside remus-sim every quantity is in the thesis's frames (Chapter II, Figure 2):

* world: NED, ``north`` (the thesis's X), ``east`` (Y), heading ``psi`` measured from north
  towards east (clockwise seen from above), radians;
* body: FRD, surge ``u`` forward, sway ``v`` to starboard, yaw rate ``r`` positive turning to
  starboard.

Every ROS message uses REP-103/REP-105: the ``map`` frame is ENU (x east, y north, z up) and
``base_link`` is FLU (x forward, y left, z up). These functions are the only conversions; they
work on floats and on numpy arrays alike.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = [
    'Quaternion', 'bearing_flu_to_frd', 'bearing_frd_to_flu', 'body_flu_to_frd', 'body_frd_to_flu',
    'depth_to_enu_z', 'enu_to_ned', 'enu_yaw_to_psi', 'enu_z_to_depth', 'flu_pitch_from_quaternion',
    'flu_pitch_to_theta', 'ned_to_enu', 'psi_to_enu_yaw', 'quaternion_from_enu_yaw',
    'quaternion_from_enu_yaw_pitch', 'enu_yaw_from_quaternion', 'theta_to_flu_pitch',
    'vertical_frd_to_flu', 'wrap_angle', 'wrap_to_pi',
]

ArrayOrFloat = float | npt.NDArray[np.float64]


class Quaternion(NamedTuple):
    """A rotation as (x, y, z, w), the geometry_msgs order."""

    x: float
    y: float
    z: float
    w: float


def ned_to_enu(north: ArrayOrFloat, east: ArrayOrFloat) -> tuple[ArrayOrFloat, ArrayOrFloat]:
    """Map a horizontal NED position [m] to ENU ``(x, y)`` [m]: x = east, y = north."""
    return east, north


def enu_to_ned(x: ArrayOrFloat, y: ArrayOrFloat) -> tuple[ArrayOrFloat, ArrayOrFloat]:
    """Map an ENU ``(x, y)`` position [m] back to NED ``(north, east)`` [m]."""
    return y, x


def psi_to_enu_yaw(psi: ArrayOrFloat) -> ArrayOrFloat:
    """Heading ``psi`` (from north, clockwise) [rad] to ENU yaw (from east, counter-clockwise).

    The result is wrapped to (-pi, pi].
    """
    return wrap_to_pi(math.pi / 2 - psi)


def enu_yaw_to_psi(yaw: ArrayOrFloat) -> ArrayOrFloat:
    """ENU yaw [rad] back to NED heading ``psi`` in (-pi, pi]."""
    return wrap_to_pi(math.pi / 2 - yaw)


def body_frd_to_flu(u: ArrayOrFloat, v: ArrayOrFloat, r: ArrayOrFloat
                    ) -> tuple[ArrayOrFloat, ArrayOrFloat, ArrayOrFloat]:
    """Body velocities FRD ``(u, v, r)`` to FLU ``(linear.x, linear.y, angular.z)``.

    Sway to starboard becomes negative ``linear.y``; a starboard turn becomes negative ``angular.z``.
    The map is its own inverse.
    """
    return u, -v, -r


def body_flu_to_frd(x: ArrayOrFloat, y: ArrayOrFloat, yaw_rate: ArrayOrFloat
                    ) -> tuple[ArrayOrFloat, ArrayOrFloat, ArrayOrFloat]:
    """FLU ``(linear.x, linear.y, angular.z)`` back to FRD ``(u, v, r)``: the same sign flips."""
    return x, -y, -yaw_rate


def bearing_frd_to_flu(bearing: ArrayOrFloat) -> ArrayOrFloat:
    """A body-frame bearing [rad], thesis sign (+ starboard), to the REP-103 angle (+ port)."""
    return -bearing


def bearing_flu_to_frd(angle: ArrayOrFloat) -> ArrayOrFloat:
    """A REP-103 body-frame angle [rad] (+ port) back to the thesis's bearing (+ starboard)."""
    return -angle


def quaternion_from_enu_yaw(yaw: float) -> Quaternion:
    """Rotation about ENU z by ``yaw`` [rad] (the vehicle is level in the planar model)."""
    half = 0.5 * yaw
    return Quaternion(0.0, 0.0, math.sin(half), math.cos(half))


def enu_yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """ENU yaw [rad] of a quaternion; pitch and roll are ignored (assumed zero)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def depth_to_enu_z(z: ArrayOrFloat) -> ArrayOrFloat:
    """NED depth ``z`` [m, + down] to the ENU/FLU height [m, + up]: exact, its own inverse."""
    return -z


def enu_z_to_depth(z: ArrayOrFloat) -> ArrayOrFloat:
    """ENU height [m, + up] back to NED depth [m, + down]."""
    return -z


def theta_to_flu_pitch(theta: ArrayOrFloat) -> ArrayOrFloat:
    """NED/FRD pitch ``theta`` [rad, + nose up, about the starboard axis] to the REP-103 pitch:
    the rotation about FLU y (port), which is + nose **down**; so the sign flips (exact)."""
    return -theta


def flu_pitch_to_theta(pitch: ArrayOrFloat) -> ArrayOrFloat:
    """REP-103 pitch [rad, about FLU y, + nose down] back to theta [rad, + nose up]."""
    return -pitch


def vertical_frd_to_flu(w: ArrayOrFloat, q: ArrayOrFloat) -> tuple[ArrayOrFloat, ArrayOrFloat]:
    """FRD heave ``w`` [m/s, + down] and pitch rate ``q`` [rad/s, + nose up] to FLU
    ``(linear.z, angular.y)``: both flip sign (z up; y to port). Its own inverse."""
    return -w, -q


def quaternion_from_enu_yaw_pitch(yaw: float, pitch: float) -> Quaternion:
    """Rotation about ENU z by ``yaw`` [rad], then about the turned body y by the REP-103
    ``pitch`` [rad, + nose down] (:func:`theta_to_flu_pitch`): q = q_z(yaw) q_y(pitch). With
    ``pitch`` 0 it is :func:`quaternion_from_enu_yaw` to the bit."""
    if pitch == 0.0:
        return quaternion_from_enu_yaw(yaw)
    sz, cz = math.sin(0.5 * yaw), math.cos(0.5 * yaw)
    sy, cy = math.sin(0.5 * pitch), math.cos(0.5 * pitch)
    return Quaternion(-sz * sy, cz * sy, sz * cy, cz * cy)


def flu_pitch_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The REP-103 pitch [rad, + nose down] of a unit quaternion (yaw-pitch-roll order)."""
    return math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))


def wrap_to_pi(angle: ArrayOrFloat) -> ArrayOrFloat:
    """Wrap an angle [rad] (a float or an array) to (-pi, pi]."""
    if isinstance(angle, np.ndarray):
        wrapped = np.mod(angle + np.pi, 2.0 * np.pi) - np.pi
        return np.where(wrapped == -np.pi, np.pi, wrapped)
    return wrap_angle(angle)


def wrap_angle(angle: float) -> float:
    """Wrap a float angle [rad] to (-pi, pi]; the scalar fast path of :func:`wrap_to_pi`."""
    if -math.pi < angle <= math.pi:
        return angle
    wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi
