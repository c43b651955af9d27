"""Quantities Appendix A derives from the steering model, computed and named correctly.

Appendix A computes ``xss = inv(A2)*B2``, ``poles = eig(A2)``, ``RadCurv = U/xss(1)`` and
``SideSlip = atan2(xss(1), U)``. ``xss`` there is minus the steady state per radian of rudder,
and ``RadCurv`` divides a speed by a sway velocity per radian, so it is not a radius. This module
returns the physical quantities (:func:`steady_turn`) and, for comparison with the appendix
printout, the appendix's own numbers (:func:`appendix_quantities`).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .model import steering_matrices
from .params import VehicleParams

__all__ = ['AppendixQuantities', 'SteadyTurn', 'appendix_quantities', 'open_loop_poles',
           'radius_of_gyration', 'steady_turn']


class SteadyTurn(NamedTuple):
    """Steady-state turn at a fixed rudder angle.

    ``v`` [m/s] and ``r`` [rad/s] solve A2 [v, r] + B2 delta = 0; ``radius`` = U / |r| [m];
    ``side_slip`` = atan2(v, U) [rad] (drift angle, positive = sway to starboard).
    """

    delta: float
    v: float
    r: float
    radius: float
    side_slip: float


class AppendixQuantities(NamedTuple):
    """The numbers Appendix A prints, with its formulas (see the module docstring)."""

    xss: npt.NDArray[np.float64]
    rad_curv: float
    side_slip_deg: float


def open_loop_poles(p: VehicleParams) -> npt.NDArray[np.complex128]:
    """Eigenvalues [1/s] of the sway-yaw block A2 (Appendix A ``poles = eig(A2)``), sorted."""
    a, _ = steering_matrices(p)
    return np.sort_complex(np.linalg.eigvals(a[:2, :2]).astype(np.complex128))


def steady_turn(p: VehicleParams, delta: float) -> SteadyTurn:
    """Steady sway, yaw rate, turning radius and side slip at rudder ``delta`` [rad]."""
    a, b = steering_matrices(p)
    v, r = np.linalg.solve(a[:2, :2], -b[:2] * delta)
    radius = p.speed / abs(r) if r != 0.0 else math.inf
    return SteadyTurn(delta, float(v), float(r), radius, math.atan2(float(v), p.speed))


def appendix_quantities(p: VehicleParams) -> AppendixQuantities:
    """``xss``, ``RadCurv`` and ``SideSlip`` exactly as Appendix A computes them."""
    a, b = steering_matrices(p)
    xss = np.linalg.inv(a[:2, :2]) @ b[:2]
    return AppendixQuantities(xss, p.speed / float(xss[0]),
                              math.degrees(math.atan2(float(xss[0]), p.speed)))


def radius_of_gyration(p: VehicleParams) -> float:
    """sqrt(I_zz / m) [m] (Appendix A ``RadGy``)."""
    return math.sqrt(p.inertia_z / p.mass)
