"""Moving obstacles (issue 12, item 7): where a rigid obstacle is at simulation time ``t``.

The thesis's obstacles stand still; Chapter VI.B names moving ones as the next step. Here an
obstacle moves as a rigid body, without turning: at ``t`` [s] every one of its points is
displaced by the same ``(d_north, d_east)`` [m] from where the scenario writes it (its place at
``t = 0``). Two laws:

* :class:`ConstantVelocity` ``(north, east)`` [m/s]: ``d = v t``, for ever (t < 0 too);
* :class:`WaypointTrack` ``speed`` [m/s] along ``waypoints`` [m]: the point ``speed * t`` metres
  along the polyline, minus its first waypoint (so the obstacle stands as written at ``t = 0``
  whatever the first waypoint is; write it at the obstacle's corner and the waypoints are where
  the corner goes). **End of track: it stops at the last waypoint and stays there**; before
  ``t = 0`` it is at the first one.

Each law has a scalar form (:meth:`displacement`, one ping) and a batch form
(:meth:`displacements`, many times at once, for the metrics and the plots) giving the same
floats: both are the one ``numpy.interp`` / product. The sonar (:func:`.sonar.ping_moving`)
pings :class:`MovingPoints` at the ping's time. Stationary obstacles never come here.
"""
from __future__ import annotations

import bisect
import json
import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Sequence, Union

import numpy as np
import numpy.typing as npt

__all__ = ['ConstantVelocity', 'Motion', 'MovingPoints', 'WaypointTrack', 'motion_json',
           'moving_from_json', 'moving_points']

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class ConstantVelocity:
    """A constant velocity ``north``, ``east`` [m/s] (NED)."""

    north: float
    east: float

    def __post_init__(self) -> None:
        for name in ('north', 'east'):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f'velocity: expected a pair of finite numbers [vn, ve] m/s, '
                                 f'got {getattr(self, name)} for {name}')

    def displacement(self, t: float) -> tuple[float, float]:
        """``(d_north, d_east)`` [m] at ``t`` [s]: ``v t``."""
        return self.north * t, self.east * t

    def displacements(self, t: FloatArray) -> FloatArray:
        """:meth:`displacement` at each of ``t`` (shape (k,)), shape (k, 2)."""
        t = np.asarray(t, dtype=np.float64)
        return np.column_stack([self.north * t, self.east * t])

    def rough_displacement(self, t: float) -> tuple[float, float]:
        """:meth:`displacement` (exactly, here), for :meth:`MovingPoints.near`."""
        return self.north * t, self.east * t


@dataclass(frozen=True)
class WaypointTrack:
    """Along ``waypoints`` (``[north, east]`` [m], at least two, no leg of zero length) at
    ``speed`` [m/s] > 0, from the first at ``t = 0``; it stops at the last."""

    speed: float
    waypoints: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        if not (math.isfinite(self.speed) and self.speed > 0.0):
            raise ValueError(f'speed: expected a finite number > 0 m/s, got {self.speed} (an '
                             'obstacle that does not move takes no track)')
        if len(self.waypoints) < 2:
            raise ValueError(f'waypoints: expected at least 2 [north, east] points, got '
                             f'{len(self.waypoints)}')
        for i, (a, b) in enumerate(zip(self.waypoints, self.waypoints[1:])):
            if a == b:
                raise ValueError(f'waypoints[{i + 1}]: repeats waypoints[{i}] {list(a)}: a leg '
                                 'needs a length')

    @cached_property
    def _knots(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Arc length [m] at each waypoint, and the waypoints' north and east [m]."""
        wp = np.array(self.waypoints, dtype=np.float64)
        legs = np.hypot(*np.diff(wp, axis=0).T)
        return np.concatenate([[0.0], np.cumsum(legs)]), wp[:, 0].copy(), wp[:, 1].copy()

    @property
    def length(self) -> float:
        """The track's length [m]; it ends at ``length / speed`` [s]."""
        return float(self._knots[0][-1])

    def position(self, t: FloatArray | float) -> FloatArray:
        """Where the track is at ``t`` [s] (a scalar or shape (k,)): shape (2,) or (k, 2)."""
        s, wn, we = self._knots
        along = self.speed * np.asarray(t, dtype=np.float64)  # clamped to [0, length] by interp
        return np.stack([np.interp(along, s, wn), np.interp(along, s, we)], axis=-1)

    def displacement(self, t: float) -> tuple[float, float]:
        """``(d_north, d_east)`` [m] at ``t`` [s]: the position minus the first waypoint."""
        p = self.position(t)
        first = self.waypoints[0]
        return float(p[0]) - first[0], float(p[1]) - first[1]

    def rough_displacement(self, t: float) -> tuple[float, float]:
        """:meth:`displacement` to round-off (pure Python, about 1 us against numpy's 10), for
        the cheap range test of :meth:`MovingPoints.near` only."""
        s, wn, we = self._lists
        along = self.speed * t
        if along <= 0.0:
            return 0.0, 0.0
        j = min(bisect.bisect_right(s, along), len(s) - 1)
        u = min(1.0, (along - s[j - 1]) / (s[j] - s[j - 1]))
        return (wn[j - 1] + u * (wn[j] - wn[j - 1]) - wn[0],
                we[j - 1] + u * (we[j] - we[j - 1]) - we[0])

    @cached_property
    def _lists(self) -> tuple[list[float], list[float], list[float]]:
        s, wn, we = self._knots
        return s.tolist(), wn.tolist(), we.tolist()

    def displacements(self, t: FloatArray) -> FloatArray:
        """:meth:`displacement` at each of ``t`` (shape (k,)), shape (k, 2)."""
        return self.position(np.asarray(t, dtype=np.float64).reshape(-1)) - np.array(
            self.waypoints[0], dtype=np.float64)


_NEAR_SLACK = 1e-3
"""[m] added to the reach by :meth:`MovingPoints.near`."""

Motion = Union[ConstantVelocity, WaypointTrack]
"""How one obstacle moves; None where an obstacle stands still."""


class MovingPoints(NamedTuple):
    """The moving obstacles' points: ``point`` (m,) their indices among all obstacle points
    (ascending), ``north``/``east`` (m,) where they are at t = 0 [m], ``owner`` (m,) the index
    into ``motions`` of each point's motion; ``bounds`` per motion the centre north, east [m] of
    its points' bounding box at t = 0 and a radius [m] holding them all (for :meth:`near`)."""

    point: npt.NDArray[np.intp]
    north: FloatArray
    east: FloatArray
    owner: npt.NDArray[np.intp]
    motions: tuple[Motion, ...]
    bounds: tuple[tuple[float, float, float], ...] = ()

    def at_times(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:meth:`at` for each of ``t`` (shape (k,)) [s], the same floats: ``north``, ``east``
        [m] shape (k, m) (the batch form, for metrics over a logged run)."""
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        d = np.stack([m.displacements(t) for m in self.motions], axis=1)  # (k, motions, 2)
        return self.north + d[:, self.owner, 0], self.east + d[:, self.owner, 1]

    def near(self, t: float, north: float, east: float, reach: float) -> bool:
        """False only when no point can be within ``reach`` [m] of ``(north, east)`` [m] at
        ``t`` [s]: a few float operations per motion, so an open-water ping skips the arrays.
        Conservative by :data:`_NEAR_SLACK` (the rough displacement's round-off is far less)."""
        for m, (c_north, c_east, radius) in zip(self.motions, self.bounds):
            d_north, d_east = m.rough_displacement(t)
            dn, de = c_north + d_north - north, c_east + d_east - east
            if math.sqrt(dn * dn + de * de) - radius <= reach + _NEAR_SLACK:
                return True
        return len(self.bounds) != len(self.motions)  # no bounds given: always look

    def at(self, t: float) -> tuple[FloatArray, FloatArray]:
        """The points' ``north``, ``east`` [m] at ``t`` [s] (shape (m,) each)."""
        d = np.array([m.displacement(t) for m in self.motions], dtype=np.float64).reshape(-1, 2)
        return self.north + d[self.owner, 0], self.east + d[self.owner, 1]


def moving_points(points: FloatArray, point_motion: npt.NDArray[np.intp],
                  motions: Sequence[Motion]) -> MovingPoints | None:
    """Split off the moving points of ``points`` (shape (n, 2) NED [m]): ``point_motion`` (n,)
    is each point's index into ``motions``, -1 for a stationary point. None when none moves."""
    owner = np.asarray(point_motion, dtype=np.intp).reshape(-1)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if owner.shape[0] != pts.shape[0]:
        raise ValueError(f'point_motion: expected one per point ({pts.shape[0]}), got {owner.shape[0]}')
    if np.any(owner >= len(motions)) or np.any(owner < -1):
        raise ValueError(f'point_motion: expected -1 or an index below {len(motions)}')
    moving = np.flatnonzero(owner >= 0)
    if moving.size == 0:
        return None
    bounds = []
    for k in range(len(motions)):
        mine = pts[owner == k]
        if len(mine) == 0:
            bounds.append((0.0, 0.0, -math.inf))
            continue
        centre = (mine.min(axis=0) + mine.max(axis=0)) / 2.0
        bounds.append((float(centre[0]), float(centre[1]),
                       float(np.hypot(*(mine - centre).T).max())))
    return MovingPoints(moving.astype(np.intp), pts[moving, 0].copy(), pts[moving, 1].copy(),
                        owner[moving], tuple(motions), tuple(bounds))


def motion_json(moving: MovingPoints) -> str:
    """``moving``'s motions as JSON for a node parameter (floats by ``repr``: they round-trip
    exactly): ``{"point": [...], "motions": [{"velocity": [vn, ve]} | {"speed": s,
    "waypoints": [[n, e], ...]}, ...], "owner": [...]}``."""
    motions = [{'velocity': [m.north, m.east]} if isinstance(m, ConstantVelocity) else
               {'speed': m.speed, 'waypoints': [list(w) for w in m.waypoints]}
               for m in moving.motions]
    return json.dumps({'point': moving.point.tolist(), 'owner': moving.owner.tolist(),
                       'motions': motions})


def moving_from_json(text: str, points: FloatArray) -> MovingPoints:
    """:func:`motion_json`'s inverse over all obstacle ``points`` (shape (n, 2) NED [m]);
    ValueError naming what is wrong."""
    try:
        data = json.loads(text)
        motions: list[Motion] = [
            ConstantVelocity(*map(float, m['velocity'])) if 'velocity' in m else
            WaypointTrack(float(m['speed']), tuple((float(n), float(e)) for n, e in m['waypoints']))
            for m in data['motions']]
        point = np.asarray(data['point'], dtype=np.intp)
        owner = np.asarray(data['owner'], dtype=np.intp)
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f'expected the JSON of remus_sonar.motion.motion_json ({exc})') from None
    if point.shape != owner.shape or point.ndim != 1:
        raise ValueError(f'point and owner need one entry per moving point, got {point.size} and {owner.size}')
    per_point = np.full(len(np.asarray(points).reshape(-1, 2)), -1, dtype=np.intp)
    if point.size and (point.min() < 0 or point.max() >= per_point.size):
        raise ValueError(f'point: expected indices below {per_point.size}')
    per_point[point] = owner
    out = moving_points(points, per_point, motions)
    if out is None:
        raise ValueError('no moving point')
    return out
