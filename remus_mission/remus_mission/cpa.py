"""Closest point of approach (CPA) of the vehicle to each moving obstacle (issue 12, item 7).

For a moving obstacle the static clearance (track polyline to fixed points, :mod:`.metrics`)
means nothing: what a navigator reads is the CPA, the least distance between the vehicle and
the obstacle at the same instant, and when it happens. Between two logged states both the
vehicle (the logged polyline, as the static clearance takes it) and the obstacle (its motion
sampled at the two times, :mod:`remus_sonar.motion`) are taken to move linearly, so the
distance of every obstacle point to the vehicle is minimised in closed form over each step:
exact for straight motions, within the step's curvature otherwise. A track's corner falls
between two steps' samples and is cut like the vehicle's own path.

Collision with a moving obstacle is the hull test of :func:`.metrics.in_hull` at every logged
state, with the obstacle where it is then (passed in as ``inside``, so imports go one way).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterator, Protocol

import numpy as np
import numpy.typing as npt

from remus_sonar.motion import Motion

__all__ = ['Approach', 'Obstacles', 'closest_approach', 'closest_approaches', 'collides_moving',
           'with_approaches']

FloatArray = npt.NDArray[np.float64]
Inside = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], npt.NDArray[np.bool_]]
"""The hull test: offsets ``d_north``, ``d_east`` (k, m) [m] and the heading's cos, sin (k, 1)."""


class Obstacles(Protocol):
    """What the CPA needs of the metrics' :class:`~.metrics.Track` (one entry per obstacle;
    ``motions`` may be shorter: the rest stand)."""

    @property
    def obstacle_names(self) -> tuple[str, ...]: ...

    @property
    def obstacle_points(self) -> tuple[FloatArray, ...]: ...

    @property
    def motions(self) -> tuple[Motion | None, ...]: ...


@dataclass(frozen=True)
class Approach:
    """The CPA to obstacle ``name``: ``distance`` [m] at ``time`` [s] (the run's clock)."""

    name: str
    distance: float
    time: float


def _offsets(points: FloatArray, motion: Motion, t: FloatArray, north: FloatArray,
             east: FloatArray, chunk: int) -> Iterator[tuple[slice, FloatArray, FloatArray]]:
    """Obstacle-point minus vehicle offsets, ``(rows, d_north, d_east)`` with shape (k, m) for
    the logged rows ``rows`` (chunks of at most ``chunk`` rows: memory stays bounded)."""
    for start in range(0, len(t), chunk):
        rows = slice(start, min(start + chunk, len(t)))
        d = motion.displacements(t[rows])
        yield (rows, points[None, :, 0] + d[:, 0:1] - north[rows, None],
               points[None, :, 1] + d[:, 1:2] - east[rows, None])


def closest_approach(points: FloatArray, motion: Motion, t: FloatArray, north: FloatArray,
                     east: FloatArray, chunk: int = 4096) -> tuple[float, float]:
    """``(distance [m], time [s])`` of the CPA of the vehicle logged at ``t``, ``north``,
    ``east`` (shape (n,) each) to the obstacle of ``points`` (shape (m, 2), NED [m] at t = 0)
    moving by ``motion`` (see the module docstring); ``(inf, nan)`` without points or rows."""
    if len(points) == 0 or len(t) == 0:
        return math.inf, math.nan
    best, when = math.inf, math.nan
    prev: tuple[FloatArray, FloatArray, float] | None = None
    for rows, dn, de in _offsets(np.asarray(points, dtype=np.float64).reshape(-1, 2), motion,
                                 t, north, east, chunk):
        tt = t[rows]
        if prev is not None:  # the step between chunks
            dn, de = np.vstack([prev[0], dn]), np.vstack([prev[1], de])
            tt = np.concatenate([[prev[2]], tt])
        if len(tt) == 1:
            dist = np.hypot(dn[0], de[0])
            k = int(np.argmin(dist))
            if dist[k] < best:
                best, when = float(dist[k]), float(tt[0])
        else:
            sn, se = np.diff(dn, axis=0), np.diff(de, axis=0)
            s2 = sn * sn + se * se
            with np.errstate(invalid='ignore', divide='ignore'):
                u = np.where(s2 > 0.0, np.clip(-(dn[:-1] * sn + de[:-1] * se) / s2, 0.0, 1.0), 0.0)
            dist = np.hypot(dn[:-1] + u * sn, de[:-1] + u * se)
            i, j = np.unravel_index(int(np.argmin(dist)), dist.shape)
            if dist[i, j] < best:
                best = float(dist[i, j])
                when = float(tt[i] + u[i, j] * (tt[i + 1] - tt[i]))
        prev = (dn[-1:], de[-1:], float(tt[-1]))
    return best, when


def closest_approaches(track: Obstacles, t: FloatArray, pos: FloatArray) -> tuple[Approach, ...]:
    """The CPA to each moving obstacle of ``track`` (obstacle order; () when none moves), the
    vehicle logged at ``t`` (n,) and ``pos`` (n, 2) NED [m]."""
    return tuple(Approach(name, *closest_approach(pts, m, t, pos[:, 0], pos[:, 1]))
                 for name, pts, m in zip(track.obstacle_names, track.obstacle_points, track.motions)
                 if m is not None)


def with_approaches(track: Obstacles, clear: tuple[float, ...],
                    cpa: tuple[Approach, ...]) -> tuple[float, ...]:
    """The clearance of each obstacle [m], a moving one's replaced by its CPA distance."""
    if not cpa:
        return clear
    distances = iter(a.distance for a in cpa)
    return tuple(c if k >= len(track.motions) or track.motions[k] is None else next(distances)
                 for k, c in enumerate(clear))


def collides_moving(track: Obstacles, t: FloatArray, pos: FloatArray, psi: FloatArray,
                    inside: Inside, chunk: int = 4096) -> bool:
    """True when a moving obstacle's point is ``inside`` the hull at any logged state."""
    for pts, m in zip(track.obstacle_points, track.motions):
        if m is None or len(pts) == 0:
            continue
        for rows, dn, de in _offsets(np.asarray(pts, dtype=np.float64).reshape(-1, 2), m, t,
                                     pos[:, 0], pos[:, 1], chunk):
            if np.any(inside(dn, de, np.cos(psi[rows])[:, None], np.sin(psi[rows])[:, None])):
                return True
    return False
