"""Fuzzy range x bearing obstacle avoidance of Chapter IV.C (Thesis eq. 46-50).

Each contact gets a bearing weight (gaussian, eq. 46) and a range weight (z-shaped spline,
eq. 47). Contacts whose product reaches the window threshold are averaged into the avoidance
heading ``psi_oa``, each pushing the vehicle away from its side:

    psi_oa(c) = -/+ w_bearing w_range max_heading      (eq. 48; minus for a starboard contact)
    psi_oa    = sum over the window / number in the window  (eq. 49-50)

Eq. 46 in the text prints the gaussian with base 10; the appendix (and MATLAB's ``gaussmf``,
which produced the thesis's figures) use base e, and so does this module.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .params import AvoidanceParams

__all__ = ['Avoidance', 'AvoidanceTerm', 'avoidance_term', 'bearing_weight', 'range_weight']

FloatArray = npt.NDArray[np.float64]


class AvoidanceTerm(NamedTuple):
    """``psi_oa`` [rad] and the number of contacts in the window (the thesis's ``cc``)."""

    psi_oa: float
    in_window: int


NO_AVOIDANCE = AvoidanceTerm(0.0, 0)
"""The term when no contact is in the window."""


@dataclass(frozen=True)
class Avoidance:
    """:class:`AvoidanceParams` compiled to radians, ready for :func:`avoidance_term`."""

    enabled: bool
    center_deg: float
    shape_deg: float
    a: float
    b: float
    threshold: float
    inclusive: bool
    max_heading: float
    appendix_increase_weight: bool
    cluster_distance: float

    @staticmethod
    def from_params(p: AvoidanceParams) -> 'Avoidance':
        """Compile ``p``; the maximum heading is converted to radians once here."""
        return Avoidance(p.enabled, p.bearing_center_deg, p.bearing_shape_deg,
                         p.range_breakpoints[0], p.range_breakpoints[1], p.threshold,
                         p.threshold_inclusive, math.radians(p.max_heading_deg),
                         p.increase_weight == 'appendix', p.cluster_distance)

    @property
    def relevance_range(self) -> float:
        """Range [m] beyond which a contact has zero weight and cannot change ``psi_oa``.

        Doubling keeps a zero weight zero, but the appendix flag, once raised by any pair of
        returns, stays raised for the rest of the ping; with that rule live every return counts.
        """
        if self.appendix_increase_weight and self.cluster_distance > 0.0:
            return math.inf
        return self.b


def range_weight(rng: FloatArray, a: float, b: float) -> FloatArray:
    """MATLAB ``zmf(x, [a b])``: 1 below a, 0 above b, two quadratic arcs between (eq. 47)."""
    mid = (a + b) / 2.0
    span = b - a
    near = 1.0 - 2.0 * ((rng - a) / span) ** 2
    far = 2.0 * ((rng - b) / span) ** 2
    return np.where(rng <= a, 1.0, np.where(rng <= mid, near, np.where(rng < b, far, 0.0)))


def bearing_weight(bearing_deg: FloatArray, center_deg: float, shape_deg: float) -> FloatArray:
    """MATLAB ``gaussmf(x, [sigma c])`` = exp(-(x - c)^2 / (2 sigma^2)), x in degrees (eq. 46)."""
    return np.exp(-(bearing_deg - center_deg) ** 2 / (2.0 * shape_deg ** 2))


def avoidance_term(av: Avoidance, rng: FloatArray, bearing: FloatArray) -> AvoidanceTerm:
    """``psi_oa`` for one ping: contacts ``rng`` [m] and ``bearing`` [rad, + starboard], shape (k,).

    Contacts must be in obstacle-point order when the appendix increase-weight rule is on,
    because it compares each return with the one before it.
    """
    if not av.enabled or rng.size == 0:
        return NO_AVOIDANCE
    w_range = range_weight(rng, av.a, av.b)
    w_bearing = bearing_weight(bearing * (180.0 / math.pi), av.center_deg, av.shape_deg)
    if av.appendix_increase_weight:
        doubled = _appendix_increase_weight(rng, bearing, av.cluster_distance)
        w_range = np.where(doubled, 2.0 * w_range, w_range)
        w_bearing = np.where(doubled, 2.0 * w_bearing, w_bearing)
    weight = w_range * w_bearing
    window = weight >= av.threshold if av.inclusive else weight > av.threshold
    count = int(np.count_nonzero(window))
    if count == 0:
        return NO_AVOIDANCE
    signed = np.where(bearing[window] > 0.0, -weight[window], weight[window]) * av.max_heading
    total = float(np.cumsum(signed)[-1])  # sequential sum, as the appendix accumulates
    return AvoidanceTerm(total / count, count)  # Thesis eq. 48-50


def _appendix_increase_weight(rng: FloatArray, bearing: FloatArray, limit: float
                              ) -> npt.NDArray[np.bool_]:
    """Appendix A's ``increaseweight`` flag per contact.

    It is raised at the first contact whose law-of-cosines *squared* distance to the previous
    contact is below ``limit`` (2 D in the appendix, where D had been overwritten with 0) and is
    never reset within the ping, so it stays raised for every later contact.
    """
    if rng.size < 2:
        return np.zeros(rng.shape, dtype=bool)
    sep = np.abs(bearing[1:] - bearing[:-1])
    sq = rng[1:] ** 2 + rng[:-1] ** 2 - 2.0 * rng[1:] * rng[:-1] * np.cos(sep)
    hit = np.concatenate([[False], sq < limit])
    return np.logical_or.accumulate(hit)
