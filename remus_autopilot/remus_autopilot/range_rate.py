"""Contacts tracked from ping to ping, their range rate, and closing contacts weighted nearer
(issue 12, item 8; Thesis Ch. VI.B: "by incorporating a range rate variable into the avoidance
control, the vehicle could compare its own speed with the relative speed at which it closes
the obstacle and thus determine if the detected obstacle is moving").

* **Tracker.** Each ping's contacts are placed in the world (NED, from the vehicle's pose) and
  associated with the last ping's tracks, predicted to this ping, by global nearest neighbour
  within ``gate`` [m] (the closest pair first, each contact and track used once). An
  associated track is updated by an alpha-beta filter (Kalata 1984: ``p += alpha res``,
  ``v += beta res / dt``); a contact left over starts a track at rest; a track left over is
  dropped. The state is a value (:class:`ContactTracks`): the step returns the next one.
* **Range rate** of a contact: ``(p - x) . (v_obstacle - v_vehicle) / r`` [m/s] with the
  vehicle's NED velocity given by the caller; NaN for a track younger than ``min_age`` pings.
* **Closing speed** of a contact: the obstacle's own speed towards the vehicle,
  ``-(p - x) . v_obstacle / r`` [m/s] (own motion taken out: the thesis's comparison of the
  closing rate with the vehicle's speed), 0 within ``deadband`` or for a young track.
* **The avoidance option** (:func:`avoidance_contacts`, off by default: ``enabled: false``,
  and then nothing here is called and the thesis's law is exactly as before) changes only what
  the avoidance law (eq. 46-50, unchanged) is handed:

  - ``mode: nearer``, the thesis's "range rate as a weighting factor": a contact closing at
    ``c`` is handed at range ``r - c horizon``, where it will be after ``horizon`` [s] if it
    keeps closing, so its range weight (eq. 47) grows and it is avoided earlier and harder;
  - ``mode: predicted``: every contact of a track moving faster than ``deadband`` is handed
    where it will be after ``horizon`` (range and bearing from the vehicle's pose now), so a
    vessel crossing the bow is avoided on the side it leaves, not the side it comes from.

  On crossing_contact (a vessel from starboard) ``nearer`` makes the closest approach smaller
  (the law turns away from where the vessel is, into where it goes, only sooner), ``predicted``
  larger: docs/world.md, "Range rate", has the figures.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ['ContactTracks', 'Estimates', 'NO_TRACKS', 'RangeRateParams', 'avoidance_contacts',
           'closing_ranges', 'on_ping', 'predicted_contacts', 'track_contacts']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


@dataclass(frozen=True)
class RangeRateParams:
    """The tracker and the closing-contact option, as written in YAML (SI units).

    ``gate`` [m]: the farthest a contact may be from a track's prediction to continue it;
    ``alpha``, ``beta``: the alpha-beta filter's gains (0 < alpha <= 1, 0 <= beta < 2); a
    track's estimates count from ``min_age`` pings on; ``deadband`` [m/s]: closing speeds below
    it are noise (a still point's apparent speed from range bins and bearing steps);
    ``horizon`` [s]: how far ahead a contact is weighted. ``enabled`` switches the avoidance
    option ``mode`` on (module docstring; the tracker is the caller's to run).
    """

    enabled: bool = False
    mode: Literal['nearer', 'predicted'] = 'predicted'
    gate: float = 3.0
    alpha: float = 0.3
    beta: float = 0.005
    min_age: int = 16
    deadband: float = 0.5
    horizon: float = 5.0

    def __post_init__(self) -> None:
        for name in ('gate', 'deadband', 'horizon'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name}: expected a finite number >= 0, got {value}')
        if not 0.0 < self.alpha <= 1.0:
            raise ValueError(f'alpha: expected 0 < alpha <= 1, got {self.alpha}')
        if not 0.0 <= self.beta < 2.0:
            raise ValueError(f'beta: expected 0 <= beta < 2, got {self.beta}')
        if self.min_age < 1:
            raise ValueError(f'min_age: expected an integer >= 1, got {self.min_age}')


class ContactTracks(NamedTuple):
    """The tracks after a ping at ``t`` [s]: NED position ``north``, ``east`` [m] and velocity
    ``v_north``, ``v_east`` [m/s], shape (m,) each; ``age`` (m,) pings each has been seen; ``ids``
    (m,) a number per track, new tracks numbered from ``next_id``."""

    t: float
    north: FloatArray
    east: FloatArray
    v_north: FloatArray
    v_east: FloatArray
    age: IntArray
    ids: IntArray
    next_id: int = 0


NO_TRACKS = ContactTracks(math.nan, np.empty(0), np.empty(0), np.empty(0), np.empty(0),
                          np.empty(0, np.intp), np.empty(0, np.intp))
"""No track yet: the tracker's state before the first ping."""


class Estimates(NamedTuple):
    """Per contact of the ping, in its order, shape (k,) each: the ``track`` id it continues
    or starts, its ``range_rate`` [m/s] (NaN: too young) and ``closing`` speed [m/s] (0: too
    young, within the deadband or opening)."""

    track: IntArray
    range_rate: FloatArray
    closing: FloatArray


def _associate(d2: FloatArray, gate: float) -> tuple[IntArray, IntArray]:
    """Global nearest neighbour: (contact, track) pairs, the closest first, each used once,
    within ``gate`` [m] (``d2`` (k, m) squared distances)."""
    contact, track = np.nonzero(d2 <= gate * gate)
    order = np.lexsort((track, contact, d2[contact, track]))  # ties: the lower indices first
    used_c: set[int] = set()
    used_t: set[int] = set()
    pairs_c, pairs_t = [], []
    for i, j in zip(contact[order].tolist(), track[order].tolist()):
        if i not in used_c and j not in used_t:
            used_c.add(i)
            used_t.add(j)
            pairs_c.append(i)
            pairs_t.append(j)
    return np.array(pairs_c, dtype=np.intp), np.array(pairs_t, dtype=np.intp)


def track_contacts(p: RangeRateParams, tracks: ContactTracks, t: float, north: float, east: float,
                   psi: float, v_north: float, v_east: float, rng: FloatArray, bearing: FloatArray
                   ) -> tuple[ContactTracks, Estimates]:
    """One ping's contacts (``rng`` [m], ``bearing`` [rad, + starboard], shape (k,)) seen at
    ``t`` [s] from ``(north, east)`` [m] at heading ``psi`` [rad], the vehicle moving at
    ``(v_north, v_east)`` [m/s]: the next tracks and the contacts' estimates (module docstring)."""
    rng = np.asarray(rng, dtype=np.float64)
    a = psi + np.asarray(bearing, dtype=np.float64)
    pn, pe = north + rng * np.cos(a), east + rng * np.sin(a)
    k = rng.shape[0]
    dt = t - tracks.t if math.isfinite(tracks.t) else 0.0
    qn, qe = tracks.north + tracks.v_north * dt, tracks.east + tracks.v_east * dt
    if len(qn) and k and dt > 0.0:
        dn, de = pn[:, None] - qn[None, :], pe[:, None] - qe[None, :]
        ci, tj = _associate(dn * dn + de * de, p.gate)
    else:
        ci = tj = np.empty(0, dtype=np.intp)
    new_n, new_e = pn.copy(), pe.copy()
    vn, ve = np.zeros(k), np.zeros(k)
    age = np.ones(k, dtype=np.intp)
    ids = np.empty(k, dtype=np.intp)
    if ci.size:
        rn, re = pn[ci] - qn[tj], pe[ci] - qe[tj]  # the residuals
        new_n[ci], new_e[ci] = qn[tj] + p.alpha * rn, qe[tj] + p.alpha * re
        vn[ci] = tracks.v_north[tj] + (p.beta / dt) * rn
        ve[ci] = tracks.v_east[tj] + (p.beta / dt) * re
        age[ci] = tracks.age[tj] + 1
        ids[ci] = tracks.ids[tj]
    fresh = np.setdiff1d(np.arange(k, dtype=np.intp), ci)
    ids[fresh] = tracks.next_id + np.arange(fresh.size, dtype=np.intp)
    out = ContactTracks(t, new_n, new_e, vn, ve, age, ids, tracks.next_id + int(fresh.size))
    return out, _estimates(p, out, north, east, v_north, v_east, pn, pe, rng)


def _estimates(p: RangeRateParams, tr: ContactTracks, north: float, east: float, v_north: float,
               v_east: float, pn: FloatArray, pe: FloatArray, rng: FloatArray) -> Estimates:
    """Range rate and closing speed of each contact from its track's velocity."""
    grown = tr.age >= p.min_age
    with np.errstate(invalid='ignore', divide='ignore'):
        un, ue = (pn - north) / rng, (pe - east) / rng  # the unit line of sight (NaN at r = 0)
    rate = un * (tr.v_north - v_north) + ue * (tr.v_east - v_east)
    closing = -(un * tr.v_north + ue * tr.v_east)
    closing = np.where(grown & (closing > p.deadband), closing, 0.0)
    return Estimates(tr.ids.copy(), np.where(grown, rate, np.nan), np.nan_to_num(closing))


def closing_ranges(p: RangeRateParams, rng: FloatArray, closing: FloatArray) -> FloatArray:
    """The ranges [m] to hand the avoidance law: each contact ``closing`` [m/s] nearer by
    ``closing * horizon``, never below 0 (shape (k,))."""
    return np.maximum(np.asarray(rng, dtype=np.float64) - p.horizon * np.asarray(closing), 0.0)


def predicted_contacts(p: RangeRateParams, tracks: ContactTracks, north: float, east: float,
                       psi: float, rng: FloatArray, bearing: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The contacts (``rng`` [m], ``bearing`` [rad], shape (k,), the ping's order, as
    :func:`track_contacts` returned ``tracks`` for them) with those of grown tracks moving
    faster than ``deadband`` moved to where they will be after ``horizon`` [s]: range and
    bearing (wrapped to [-pi, pi)) from ``(north, east, psi)``."""
    moving = (tracks.age >= p.min_age) & (np.hypot(tracks.v_north, tracks.v_east) > p.deadband)
    if not np.any(moving):
        return np.asarray(rng, dtype=np.float64), np.asarray(bearing, dtype=np.float64)
    h = np.where(moving, p.horizon, 0.0)
    dn = tracks.north + tracks.v_north * h - north
    de = tracks.east + tracks.v_east * h - east
    ahead = np.mod(np.arctan2(de, dn) - psi + np.pi, 2.0 * np.pi) - np.pi
    return np.where(moving, np.hypot(dn, de), rng), np.where(moving, ahead, bearing)


def avoidance_contacts(p: RangeRateParams, tracks: ContactTracks, est: Estimates, north: float,
                       east: float, psi: float, rng: FloatArray, bearing: FloatArray
                       ) -> tuple[FloatArray, FloatArray]:
    """What the avoidance law is handed for this ping under the option's ``mode`` (module
    docstring): ``(range [m], bearing [rad])``, shape (k,) each."""
    if p.mode == 'nearer':
        return closing_ranges(p, rng, est.closing), np.asarray(bearing, dtype=np.float64)
    return predicted_contacts(p, tracks, north, east, psi, rng, bearing)


def on_ping(p: RangeRateParams, tracks: ContactTracks, t: float, north: float, east: float,
            psi: float, u: float, v: float, rng: FloatArray, bearing: FloatArray
            ) -> tuple[ContactTracks, FloatArray, FloatArray]:
    """One ping through the option, as the runner and the autopilot node's gate both take it:
    its contacts seen at ``t`` [s] from the vehicle at ``(north, east)`` [m], heading ``psi``
    [rad], surge ``u`` and sway ``v`` [m/s] (body frame) are tracked, and the contacts the
    avoidance law is handed come back with the next tracks."""
    c, s = math.cos(psi), math.sin(psi)
    tracks, est = track_contacts(p, tracks, t, north, east, psi, u * c - v * s, u * s + v * c,
                                 rng, bearing)
    handed_rng, handed_bearing = avoidance_contacts(p, tracks, est, north, east, psi, rng, bearing)
    return tracks, handed_rng, handed_bearing
