"""A uniform grid over the obstacle points, so a ping only looks at points that can be in range.

Purely an index: it changes which points are examined, never which are detected. Each query
returns the candidate points of the cells overlapping the square around the sonar, in
ascending point order (the order the avoidance law's appendix rules rely on). The last few
answers are memoised because a vehicle stays in the same cells for many pings.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ['Candidates', 'PointGrid']

FloatArray = npt.NDArray[np.float64]
_CACHE_LIMIT = 1024


class Candidates(NamedTuple):
    """Point indices (ascending), their coordinates (shape (k,) each) and their bounding box."""

    point: npt.NDArray[np.intp]
    north: FloatArray
    east: FloatArray
    box: tuple[float, float, float, float]

    def box_distance(self, north: float, east: float) -> float:
        """Distance [m] from ``(north, east)`` to the candidates' bounding box (a lower bound)."""
        lo_n, hi_n, lo_e, hi_e = self.box
        dn = lo_n - north if north < lo_n else (north - hi_n if north > hi_n else 0.0)
        de = lo_e - east if east < lo_e else (east - hi_e if east > hi_e else 0.0)
        return math.sqrt(dn * dn + de * de)


def _candidates(point: npt.NDArray[np.intp], north: FloatArray, east: FloatArray) -> Candidates:
    if len(point) == 0:
        return Candidates(point, north, east, (math.inf, -math.inf, math.inf, -math.inf))
    return Candidates(point, north, east, (float(north.min()), float(north.max()),
                                           float(east.min()), float(east.max())))


class PointGrid:
    """Grid of ``cell`` [m] square cells over points given as NED ``north``/``east`` arrays."""

    def __init__(self, north: FloatArray, east: FloatArray, cell: float) -> None:
        self.north, self.east, self.cell = north, east, cell
        self.all = _candidates(np.arange(len(north), dtype=np.intp), north, east)
        self.empty = _candidates(np.empty(0, np.intp), np.empty(0), np.empty(0))
        self._cache: dict[tuple[int, int, int, int], Candidates] = {}
        self.cells: dict[tuple[int, int], npt.NDArray[np.intp]] = {}
        if len(north) == 0:
            self.bounds = (0, -1, 0, -1)
            return
        ci = np.floor(north / cell).astype(np.int64)
        cj = np.floor(east / cell).astype(np.int64)
        order = np.lexsort((np.arange(len(north)), cj, ci))
        keys = np.stack([ci[order], cj[order]], axis=1)
        starts = np.flatnonzero(np.r_[True, np.any(keys[1:] != keys[:-1], axis=1)])
        for s, e in zip(starts, np.r_[starts[1:], len(order)]):
            self.cells[(int(keys[s, 0]), int(keys[s, 1]))] = order[s:e]
        self.bounds = (int(ci.min()), int(ci.max()), int(cj.min()), int(cj.max()))

    def near(self, north: float, east: float, reach: float) -> Candidates:
        """Points whose cell overlaps the square of half-side ``reach`` [m] around the sonar."""
        lo_i, hi_i, lo_j, hi_j = self.bounds
        i0 = max(lo_i, math.floor((north - reach) / self.cell))
        i1 = min(hi_i, math.floor((north + reach) / self.cell))
        j0 = max(lo_j, math.floor((east - reach) / self.cell))
        j1 = min(hi_j, math.floor((east + reach) / self.cell))
        if i0 > i1 or j0 > j1:
            return self.empty
        key = (i0, i1, j0, j1)
        hit = self._cache.get(key)
        if hit is None:
            hit = self._gather(i0, i1, j0, j1)
            if len(self._cache) >= _CACHE_LIMIT:
                self._cache.clear()
            self._cache[key] = hit
        return hit

    def edge_distance(self, north: float, east: float, reach: float) -> float:
        """Distance [m] from ``(north, east)`` to the nearest point *not* among :meth:`near`'s
        candidates for ``reach``, as a lower bound: the edge of the queried cell block on each
        side that has points beyond it (infinite when no side has)."""
        lo_i, hi_i, lo_j, hi_j = self.bounds
        c = self.cell
        i0, i1 = math.floor((north - reach) / c), math.floor((north + reach) / c)
        j0, j1 = math.floor((east - reach) / c), math.floor((east + reach) / c)
        return min(north - i0 * c if i0 > lo_i else math.inf,
                   (i1 + 1) * c - north if i1 < hi_i else math.inf,
                   east - j0 * c if j0 > lo_j else math.inf,
                   (j1 + 1) * c - east if j1 < hi_j else math.inf)

    def _gather(self, i0: int, i1: int, j0: int, j1: int) -> Candidates:
        if (i1 - i0 + 1) * (j1 - j0 + 1) > len(self.cells):
            parts = [v for (i, j), v in self.cells.items() if i0 <= i <= i1 and j0 <= j <= j1]
        else:
            parts = [self.cells[(i, j)] for i in range(i0, i1 + 1) for j in range(j0, j1 + 1)
                     if (i, j) in self.cells]
        if not parts:
            return self.empty
        idx = np.sort(np.concatenate(parts))
        if len(idx) == len(self.north):
            return self.all
        return _candidates(idx, self.north[idx], self.east[idx])
