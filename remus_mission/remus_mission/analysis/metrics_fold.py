"""The run metrics of :func:`remus_mission.metrics.compute_metrics`, folded over a run taken a
chunk of rows at a time, so that a long bag's metrics never hold its whole columns (issue 13:
``remus-sim metrics`` of a 10-hour bag in bounded memory, ``bench/bench_soak.py``).

Each law is the one in :mod:`remus_mission.metrics` / :mod:`remus_mission.cpa`, called on the
chunk; only the reduction over chunks is here. The result equals ``compute_metrics`` of the
whole columns bit for bit (``tests/core/test_metrics_fold.py``):

* minima, maxima, counts, first times and any-collision fold exactly; a chunk is taken with
  the previous chunk's last row in front, so every step (segment) of the track is seen once;
* the three sums numpy takes pairwise (path length, the RMS cross-track error per leg, the mean
  |psi_oa| while active) keep their terms, 8 bytes a row, and are summed by the same numpy call
  at the end: a different summation order would change the last bits.
"""
from __future__ import annotations

import math
from array import array

import numpy as np
import numpy.typing as npt

from ..cpa import Approach, closest_approaches, collides_moving, with_approaches
from ..metrics import (RUDDER_DEADBAND, RunMetrics, Track, avoidance_episodes, clearance, collides,
                       in_hull, leg_cross_track, rudder_reversals, saturated)

__all__ = ['MetricsFold']

FloatArray = npt.NDArray[np.float64]


def _terms(a: array[float]) -> FloatArray:
    return np.frombuffer(a, dtype=np.float64) if len(a) else np.zeros(0)


class MetricsFold:
    """Feed :meth:`add` the run's rows in order, in chunks of any size; :meth:`result` gives
    the :class:`~remus_mission.metrics.RunMetrics` of all of them."""

    def __init__(self, track: Track) -> None:
        self.track = track
        self.n = 0
        self.t_first: float | None = None
        self.dt = 0.0
        self.t_last = 0.0
        self.last: tuple[float, float, float, float] | None = None  # t, north, east, psi
        self.path = array('d')
        self.clear = [math.inf] * len(track.obstacle_points)
        self.cpa: list[Approach] = []  # the moving obstacles', in obstacle order
        self.collision = False
        origins = (track.start,) + track.waypoints[:-1]
        self.legs = list(zip(origins, track.waypoints))
        self.cte: dict[int, array[float]] = {}  # per leg, in row order
        self.cte_max: dict[int, float] = {}
        self.reversals = [0, 0]
        self.kept: list[float | None] = [None, None]  # the last rudder outside each deadband
        self.n_saturated = 0
        self.psi_oa_max = -math.inf
        self.psi_oa_max_time: float | None = None
        self.psi_oa_last: float | None = None
        self.active = array('d')  # |psi_oa| of the active rows
        self.episodes = 0
        self.first_active: float | None = None

    def add(self, t: FloatArray, north: FloatArray, east: FloatArray, psi: FloatArray,
            rudder: FloatArray, psi_oa: FloatArray, waypoint: FloatArray) -> None:
        """The next rows (shape (k,) each, k >= 1; the first chunk of a run of more than one row
        needs k >= 2, so the static clearance sees segments as the whole run's does)."""
        if len(t) == 0:
            return
        if self.t_first is None:
            self.t_first = float(t[0])
            self.dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
        elif self.n == 1:
            self.dt = float(t[0] - self.t_first)
        pos = np.column_stack([north, east])
        if self.last is None:
            t_ov, pos_ov, psi_ov = t, pos, psi
        else:
            t_ov = np.concatenate([[self.last[0]], t])
            pos_ov = np.vstack([[self.last[1:3]], pos])
            psi_ov = np.concatenate([[self.last[3]], psi])
        self._geometry(t_ov, pos_ov, psi_ov)
        self._cross_track(pos, waypoint.astype(np.intp))
        self._rudder(rudder)
        self._avoidance(t, psi_oa)
        self.n += len(t)
        self.t_last = float(t[-1])
        self.last = (float(t[-1]), float(north[-1]), float(east[-1]), float(psi[-1]))

    def _geometry(self, t: FloatArray, pos: FloatArray, psi: FloatArray) -> None:
        """Path, clearance, CPA and collision of rows that overlap the previous chunk by one."""
        tr = self.track
        steps = np.diff(pos, axis=0)
        self.path.extend(np.hypot(steps[:, 0], steps[:, 1]))
        self.clear = [min(c, clearance(pos, pts)) for c, pts in zip(self.clear, tr.obstacle_points)]
        chunk = closest_approaches(tr, t, pos)
        self.cpa = list(chunk) if not self.cpa else [
            a if a.distance < best.distance else best for a, best in zip(chunk, self.cpa)]
        if not self.collision:
            self.collision = any(
                collides(pos, psi, pts, tr.hull_length, tr.hull_diameter)
                for k, pts in enumerate(tr.obstacle_points)
                if k >= len(tr.motions) or tr.motions[k] is None) or collides_moving(
                tr, t, pos, psi, lambda dn, de, c, s: in_hull(dn, de, c, s, tr.hull_length,
                                                              tr.hull_diameter))

    def _cross_track(self, pos: FloatArray, waypoint: npt.NDArray[np.intp]) -> None:
        for j in np.unique(waypoint):
            if not 0 <= j < len(self.legs):
                continue
            origin, target = self.legs[j]
            cte = leg_cross_track(origin, target, pos[waypoint == j])
            if cte is None:
                continue
            j = int(j)
            peak = float(np.max(np.abs(cte)))
            self.cte_max[j] = peak if j not in self.cte_max else float(np.max([self.cte_max[j], peak]))
            self.cte.setdefault(j, array('d')).extend(cte)

    def _rudder(self, rudder: FloatArray) -> None:
        self.n_saturated += int(np.count_nonzero(saturated(rudder, self.track.rudder_limit)))
        for i, band in enumerate((0.0, RUDDER_DEADBAND)):
            carry = self.kept[i]
            series = rudder if carry is None else np.concatenate([[carry], rudder])
            self.reversals[i] += rudder_reversals(series, band)
            kept = rudder[np.abs(rudder) > band]
            if len(kept):
                self.kept[i] = float(kept[-1])

    def _avoidance(self, t: FloatArray, psi_oa: FloatArray) -> None:
        mag = np.abs(psi_oa)
        k = int(np.argmax(mag))
        if self.n == 0 or _greater(float(mag[k]), self.psi_oa_max):
            self.psi_oa_max = float(mag[k])
            self.psi_oa_max_time = float(t[k]) if psi_oa[k] != 0.0 else None
        active = psi_oa != 0.0
        self.active.extend(mag[active])
        if self.psi_oa_last is None:
            self.episodes += avoidance_episodes(psi_oa)
        else:
            self.episodes += avoidance_episodes(np.concatenate([[self.psi_oa_last], psi_oa])) - int(
                self.psi_oa_last != 0.0)
        if self.first_active is None and np.any(active):
            self.first_active = float(t[np.argmax(active)])
        self.psi_oa_last = float(psi_oa[-1])

    def result(self, reached: tuple[tuple[int, float], ...], completed: bool) -> RunMetrics:
        """The metrics of every row added, as ``compute_metrics`` gives them for the run."""
        tr = self.track
        cpa = tuple(self.cpa)
        clear = with_approaches(tr, tuple(self.clear), cpa)
        cmax = tuple(self.cte_max.get(j) for j in range(len(self.legs)))
        crms = tuple(float(np.sqrt(np.mean(_terms(self.cte[j]) ** 2))) if j in self.cte else None
                     for j in range(len(self.legs)))
        n = max(self.n, 1)
        active = _terms(self.active)
        return RunMetrics(
            completed=completed,
            mission_time=float(reached[-1][1]) if completed and reached else None,
            duration=self.t_last - self.t_first if self.t_first is not None else 0.0,
            waypoints=tuple((int(i), float(tt)) for i, tt in reached),
            waypoint_count=len(tr.waypoints),
            path_length=float(_terms(self.path).sum()),
            obstacles=tr.obstacle_names,
            clearance=clear,
            min_clearance=min(clear) if clear else None,
            collision=self.collision,
            cte_max=cmax, cte_rms=crms,
            rudder_reversals=self.reversals[0],
            rudder_reversals_deadband=self.reversals[1],
            saturated_fraction=self.n_saturated / n if self.n else 0.0,
            psi_oa_max=self.psi_oa_max if self.n else 0.0,
            psi_oa_max_time=self.psi_oa_max_time,
            psi_oa_active_fraction=len(active) / n if self.n else 0.0,
            saturated_time=float(self.n_saturated) * self.dt,
            psi_oa_mean=float(np.mean(active)) if len(active) else None,
            psi_oa_active_time=float(len(active)) * self.dt,
            psi_oa_episodes=self.episodes,
            psi_oa_first_time=self.first_active,
            nearest_obstacle=tr.obstacle_names[int(np.argmin(clear))] if clear else None,
            cpa=cpa,
        )


def _greater(value: float, best: float) -> bool:
    """``np.argmax``'s order over chunks: the first NaN wins, then the first strict maximum."""
    if math.isnan(best):
        return False
    return math.isnan(value) or value > best
