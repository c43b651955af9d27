"""Run metrics: what an engineer checks after a run, computed from the logged trajectory.

Everything here works on plain arrays (a run log from the in-process runner, a CSV or a bag),
so the same numbers come out whichever way a run was made. Distances are metres, times seconds.

* clearance: minimum distance from the centre-of-gravity track, taken as a polyline, to the
  nearest point of each obstacle;
* collision: an obstacle point inside the hull rectangle (length x diameter, centred on the CG,
  aligned with the heading) at any logged state;
* cross-track error per leg: perpendicular distance to the leg's line while that leg is active;
* rudder reversals ("bangs", Chapter VI): changes between strictly positive and strictly
  negative rudder, zeros skipped (the definition the Octave reference figures use); also
  reported with values within :data:`RUDDER_DEADBAND` of zero skipped, since round-off around a
  zero command (e.g. 1e-14 rad on a straight leg) is counted as a bang by the plain definition;
* time at saturation: rows with the rudder at its limit, times the step;
* psi_oa statistics: largest |psi_oa| and when, mean |psi_oa| while active, active time and
  the number of avoidance episodes (maximal runs of steps with psi_oa != 0);
* moving obstacles (:mod:`.cpa`): the closest point of approach, which is also their clearance,
  and the collision test at each logged state with the obstacle where it is then.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from remus_sonar.motion import Motion

from .cpa import Approach, closest_approaches, collides_moving, with_approaches

__all__ = ['NavigationError', 'RUDDER_DEADBAND', 'RunMetrics', 'navigation_error', 'Track', 'avoidance_episodes', 'clearance', 'collides',
           'compute_metrics', 'cross_track_by_leg', 'in_hull', 'leg_cross_track', 'rudder_reversals',
           'saturated']

FloatArray = npt.NDArray[np.float64]

RUDDER_DEADBAND = 1e-6
"""[rad] (6e-5 deg): rudder values this close to zero carry no sign for the reversal count."""


@dataclass(frozen=True)
class Track:
    """What the metrics need of a scenario: legs, obstacles, hull and rudder limit."""

    start: tuple[float, float]
    waypoints: tuple[tuple[float, float], ...]
    obstacle_names: tuple[str, ...]
    obstacle_points: tuple[FloatArray, ...]
    hull_length: float
    hull_diameter: float
    rudder_limit: float
    motions: tuple[Motion | None, ...] = ()
    """How each obstacle moves (None or left out: it stands)."""


@dataclass(frozen=True)
class RunMetrics:
    """The summary of one run; :meth:`as_json` gives the documented JSON keys."""

    completed: bool
    mission_time: float | None
    duration: float
    waypoints: tuple[tuple[int, float], ...]
    waypoint_count: int
    path_length: float
    obstacles: tuple[str, ...]
    clearance: tuple[float, ...]
    min_clearance: float | None
    collision: bool
    cte_max: tuple[float | None, ...]
    cte_rms: tuple[float | None, ...]
    rudder_reversals: int
    rudder_reversals_deadband: int
    saturated_fraction: float
    psi_oa_max: float
    psi_oa_max_time: float | None
    psi_oa_active_fraction: float
    saturated_time: float = 0.0
    psi_oa_mean: float | None = None
    psi_oa_active_time: float = 0.0
    psi_oa_episodes: int = 0
    psi_oa_first_time: float | None = None
    nearest_obstacle: str | None = None
    cpa: tuple[Approach, ...] = ()
    navigation_error: NavigationError | None = None

    def as_json(self) -> dict[str, Any]:
        """Plain JSON data; angles in degrees where the key says ``_deg``."""
        d = asdict(self)
        mean = d.pop('psi_oa_mean')
        d['psi_oa_mean_deg'] = None if mean is None else math.degrees(mean)
        d['waypoints'] = [{'index': i, 'time': t} for i, t in self.waypoints]
        d['clearance'] = list(self.clearance)
        d['obstacles'] = list(self.obstacles)
        d['cte_max'] = list(self.cte_max)
        d['cte_rms'] = list(self.cte_rms)
        d['psi_oa_max_deg'] = math.degrees(d.pop('psi_oa_max'))
        cpa = d.pop('cpa')
        if cpa:  # only with moving obstacles: [{name, distance, time}]
            d['cpa'] = list(cpa)
        nav = d.pop('navigation_error')
        if nav is not None:  # only with the navigation estimate: {max, rms, final} [m]
            d['navigation_error'] = nav
        return d


@dataclass(frozen=True)
class NavigationError:
    """How far the believed position was from the true one [m] over a run: the largest, the
    RMS over the logged steps and the last (issue 12, item 9)."""

    max: float
    rms: float
    final: float


def navigation_error(north: FloatArray, east: FloatArray, believed: FloatArray) -> NavigationError:
    """The :class:`NavigationError` of a run's true ``north``, ``east`` [m] (shape (n,)) against
    its ``believed`` positions (shape (n, 2))."""
    err = np.hypot(believed[:, 0] - north, believed[:, 1] - east)
    return NavigationError(float(err.max()), float(np.sqrt(np.mean(err * err))), float(err[-1]))


def compute_metrics(track: Track, t: FloatArray, north: FloatArray, east: FloatArray,
                    psi: FloatArray, rudder: FloatArray, psi_oa: FloatArray,
                    waypoint: FloatArray, reached: Sequence[tuple[int, float]],
                    completed: bool) -> RunMetrics:
    """All metrics of one run from its logged columns (shape (n,) each)."""
    pos = np.column_stack([north, east])
    cpa = closest_approaches(track, t, pos)  # moving obstacles only (cpa.py)
    clear = with_approaches(track, tuple(clearance(pos, pts) for pts in track.obstacle_points), cpa)
    cmax, crms = cross_track_by_leg(track, pos, waypoint.astype(np.intp))
    k = int(np.argmax(np.abs(psi_oa))) if len(psi_oa) else 0
    sat = saturated(rudder, track.rudder_limit)
    steps = np.diff(pos, axis=0)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    active = psi_oa != 0.0
    return RunMetrics(
        completed=completed,
        mission_time=float(reached[-1][1]) if completed and reached else None,
        duration=float(t[-1] - t[0]) if len(t) else 0.0,
        waypoints=tuple((int(i), float(tt)) for i, tt in reached),
        waypoint_count=len(track.waypoints),
        path_length=float(np.hypot(steps[:, 0], steps[:, 1]).sum()),
        obstacles=track.obstacle_names,
        clearance=clear,
        min_clearance=min(clear) if clear else None,
        collision=any(collides(pos, psi, pts, track.hull_length, track.hull_diameter)
                      for k, pts in enumerate(track.obstacle_points)
                      if k >= len(track.motions) or track.motions[k] is None) or collides_moving(
            track, t, pos, psi, lambda dn, de, c, s: in_hull(dn, de, c, s, track.hull_length,
                                                             track.hull_diameter)),
        cte_max=cmax, cte_rms=crms,
        rudder_reversals=rudder_reversals(rudder),
        rudder_reversals_deadband=rudder_reversals(rudder, RUDDER_DEADBAND),
        saturated_fraction=float(np.mean(sat)) if len(sat) else 0.0,
        psi_oa_max=float(np.abs(psi_oa[k])) if len(psi_oa) else 0.0,
        psi_oa_max_time=float(t[k]) if len(psi_oa) and psi_oa[k] != 0.0 else None,
        psi_oa_active_fraction=float(np.mean(active)) if len(psi_oa) else 0.0,
        saturated_time=float(np.count_nonzero(sat)) * dt,
        psi_oa_mean=float(np.mean(np.abs(psi_oa[active]))) if np.any(active) else None,
        psi_oa_active_time=float(np.count_nonzero(active)) * dt,
        psi_oa_episodes=avoidance_episodes(psi_oa),
        psi_oa_first_time=float(t[np.argmax(active)]) if np.any(active) else None,
        nearest_obstacle=track.obstacle_names[int(np.argmin(clear))] if clear else None,
        cpa=cpa,
    )


def saturated(rudder: FloatArray, limit: float | FloatArray) -> npt.NDArray[np.bool_]:
    """Rudder [rad] at its ``limit`` [rad], to a relative 1e-9 (the saturation's round-off)."""
    return np.abs(rudder) >= limit * (1.0 - 1e-9)


def rudder_reversals(rudder: FloatArray, deadband: float = 0.0) -> int:
    """Sign changes of the rudder [rad], skipping values with |rudder| <= ``deadband``."""
    signs = np.sign(rudder[np.abs(rudder) > deadband])
    return int(np.count_nonzero(signs[1:] != signs[:-1]))


def avoidance_episodes(psi_oa: FloatArray) -> int:
    """Number of maximal runs of consecutive samples with psi_oa != 0."""
    active = np.asarray(psi_oa) != 0.0
    if active.size == 0:
        return 0
    return int(active[0]) + int(np.count_nonzero(active[1:] & ~active[:-1]))


def clearance(pos: FloatArray, points: FloatArray, chunk: int = 4096) -> float:
    """Minimum distance [m] from the polyline ``pos`` (shape (n, 2)) to ``points`` (shape (k, 2))."""
    if len(points) == 0:
        return math.inf
    if len(pos) == 1:
        return float(np.min(np.hypot(*(points - pos[0]).T)))
    a, d = pos[:-1], np.diff(pos, axis=0)
    lo, hi = points.min(axis=0), points.max(axis=0)
    # Segments farther from the obstacle's box than the nearest vertex cannot hold the minimum.
    box_gap = np.hypot(np.maximum(0, np.maximum(lo - pos, pos - hi))[:, 0],
                       np.maximum(0, np.maximum(lo - pos, pos - hi))[:, 1])
    seg_len = np.hypot(d[:, 0], d[:, 1])
    bound = _min_vertex_distance(pos[np.argsort(box_gap)[:64]], points) + seg_len.max()
    near = np.flatnonzero(np.minimum(box_gap[:-1], box_gap[1:]) <= bound)
    best = math.inf
    for start in range(0, len(near), chunk):
        idx = near[start:start + chunk]
        a_, d_ = a[idx][:, None, :], d[idx][:, None, :]
        l2 = np.maximum((d_ ** 2).sum(axis=2), 1e-300)
        u = np.clip(((points[None] - a_) * d_).sum(axis=2) / l2, 0.0, 1.0)
        q = a_ + u[..., None] * d_
        best = min(best, float(np.sqrt(((q - points[None]) ** 2).sum(axis=2)).min()))
    return best


def _min_vertex_distance(vertices: FloatArray, points: FloatArray) -> float:
    diff = vertices[:, None, :] - points[None, :, :]
    return float(np.sqrt((diff ** 2).sum(axis=2)).min())


def collides(pos: FloatArray, psi: FloatArray, points: FloatArray, length: float,
             diameter: float) -> bool:
    """True when any of ``points`` lies inside the hull rectangle at any state."""
    if len(points) == 0:
        return False
    lo, hi = points.min(axis=0) - length, points.max(axis=0) + length
    idx = np.flatnonzero(np.all((pos >= lo) & (pos <= hi), axis=1))
    for i in idx:
        d = points - pos[i]
        if np.any(in_hull(d[:, 0], d[:, 1], math.cos(psi[i]), math.sin(psi[i]), length, diameter)):
            return True
    return False


def in_hull(d_north: FloatArray, d_east: FloatArray, cos_psi: float | FloatArray,
            sin_psi: float | FloatArray, length: float | FloatArray,
            diameter: float | FloatArray) -> npt.NDArray[np.bool_]:
    """Points at NED offset (``d_north``, ``d_east``) [m] from the CG inside the hull rectangle
    (``length`` x ``diameter`` [m], aligned with the heading whose cos and sin are given)."""
    along = d_north * cos_psi + d_east * sin_psi
    across = -d_north * sin_psi + d_east * cos_psi
    return (np.abs(along) <= length / 2) & (np.abs(across) <= diameter / 2)


def cross_track_by_leg(track: Track, pos: FloatArray, waypoint: npt.NDArray[np.intp]
                       ) -> tuple[tuple[float | None, ...], tuple[float | None, ...]]:
    """Max and RMS |cross-track error| [m] per leg while it is active (None if never active)."""
    origins = (track.start,) + track.waypoints[:-1]
    cmax: list[float | None] = []
    crms: list[float | None] = []
    for j, (o, w) in enumerate(zip(origins, track.waypoints)):
        cte = leg_cross_track(o, w, pos[waypoint == j])
        if cte is None:
            cmax.append(None)
            crms.append(None)
            continue
        cmax.append(float(np.max(np.abs(cte))))
        crms.append(float(np.sqrt(np.mean(cte ** 2))))
    return tuple(cmax), tuple(crms)


def leg_cross_track(origin: tuple[float, float], waypoint: tuple[float, float],
                    rows: FloatArray) -> FloatArray | None:
    """Signed cross-track error [m] of the positions ``rows`` (shape (k, 2)) to the leg from
    ``origin`` to ``waypoint``; None for no rows or a leg of zero length. (Also folded chunk by
    chunk by :mod:`.analysis.metrics_fold`.)"""
    leg = np.subtract(waypoint, origin)
    length = float(np.hypot(*leg))
    if len(rows) == 0 or length == 0.0:
        return None
    rel = rows - np.asarray(origin)
    cte: FloatArray = (rel[:, 0] * leg[1] - rel[:, 1] * leg[0]) / length
    return cte
