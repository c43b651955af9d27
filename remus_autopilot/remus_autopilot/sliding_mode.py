"""Sliding-mode heading controller of Chapter III.C: design by pole placement, and the law.

Design (Thesis eq. 37-40): place the closed-loop poles of A - B k at ``poles`` (one of them at
zero) with Ackermann's formula, then take the sliding surface ``s`` as the left eigenvector of
A_c = A - B k for the zero pole, so that s' A_c = 0. For a single input the gain is unique,
so this reproduces MATLAB's ``place`` to round-off.

Law (Thesis eq. 40-41, as Appendix A codes it; side slip is treated as a disturbance and left
out of both the surface and the feedback)::

    sigma = s_r (r_com - r) + s_psi psi_error
    delta = -k_r r - eta tanh(sigma / phi),   saturated at +/- rudder_limit
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import numpy.typing as npt

from .params import HeadingParams

__all__ = ['SlidingModeDesign', 'design', 'place_single_input', 'sliding_surface']

FloatArray = npt.NDArray[np.float64]


class DesignError(ValueError):
    """The vehicle model cannot be controlled as asked (uncontrollable, bad poles)."""


def place_single_input(a: FloatArray, b: FloatArray, poles: Sequence[float]) -> FloatArray:
    """State-feedback gain k (shape (n,)) with eig(A - b k) = ``poles``, by Ackermann's formula."""
    n = a.shape[0]
    ctrb = np.column_stack([np.linalg.matrix_power(a, i) @ b for i in range(n)])
    if abs(np.linalg.det(ctrb)) < 1e-12 * max(1.0, float(np.abs(ctrb).max()) ** n):
        raise DesignError('the steering model (A, B) is not controllable: cannot place poles')
    coeffs = np.poly(np.asarray(poles, dtype=np.float64))
    char_a = sum(c * np.linalg.matrix_power(a, n - i) for i, c in enumerate(coeffs))
    last = np.zeros(n)
    last[-1] = 1.0
    return np.asarray(last @ np.linalg.solve(ctrb, char_a), dtype=np.float64)


def sliding_surface(a_closed: FloatArray, b: FloatArray) -> FloatArray:
    """Unit left eigenvector of ``a_closed`` for its eigenvalue nearest zero (Appendix A ``S``).

    The sign is fixed so that s'b < 0: with sigma built from command-minus-state errors this
    is the sign that makes the tanh term drive sigma to zero (it is the sign LAPACK gives the
    appendix's ``eig(Ac')``).
    """
    values, vectors = np.linalg.eig(a_closed.T)
    i = int(np.argmin(np.abs(values)))
    s = np.real(vectors[:, i])
    s = s / np.linalg.norm(s)
    if float(s @ b) > 0.0:
        s = -s
    return np.asarray(s, dtype=np.float64)


@dataclass(frozen=True)
class SlidingModeDesign:
    """Gains and surface for the heading law; angles in radians.

    ``k`` is the full gain [k_v, k_r, k_psi] (the thesis's [0.769, -0.6, 0.0]); ``s`` the
    surface [s_v, s_r, s_psi]; ``rudder_limit`` [rad].
    """

    k: tuple[float, float, float]
    s: tuple[float, float, float]
    eta: float
    phi: float
    rudder_limit: float
    r_com: float

    def sigma(self, r: float, psi_error: float) -> float:
        """Sliding surface value for yaw rate ``r`` [rad/s] and heading error [rad]."""
        return self.s[1] * (self.r_com - r) + self.s[2] * psi_error

    def rudder(self, r: float, sigma: float) -> float:
        """Saturated rudder command [rad] (Thesis eq. 41 with Appendix A's saturation)."""
        delta = -self.k[1] * r - self.eta * math.tanh(sigma / self.phi)
        if abs(delta) > self.rudder_limit:
            delta = math.copysign(self.rudder_limit, delta)
        return delta


def design(a: FloatArray, b: FloatArray, params: HeadingParams) -> SlidingModeDesign:
    """Design the controller for x_dot = A x + B delta (x = [v, r, psi]) with ``params``."""
    k = place_single_input(a, b, params.poles)
    s = sliding_surface(a - np.outer(b, k), b)
    limit = params.rudder_limit_deg * math.pi / 180.0  # Appendix A: sat*pi/180
    return SlidingModeDesign((float(k[0]), float(k[1]), float(k[2])),
                             (float(s[0]), float(s[1]), float(s[2])),
                             params.eta, params.phi, limit, params.r_com)
