"""The 2-D forward-look sonar of Chapter IV.B as a pure, vectorised function.

A ping sees every obstacle point inside the scan (cookie-cutter: probability of detection one
inside, zero outside) and reports each as a contact with a range and a bearing relative to the
bow. Bearings follow the thesis: radians, positive to starboard (clockwise seen from above).

Obstacles are a point set, shape (n, 2) of NED ``[north, east]`` in metres: the thesis models
a w x l obstacle as points 1 m apart. One ping over 100 000 points costs a few vectorised numpy
passes; the arctangent is only taken for the points already known to be in range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import numpy.typing as npt

from remus_msgs_py.params import build, load_yaml, merge

from .grid import PointGrid

__all__ = ['Contacts', 'QuietZone', 'Sonar', 'SonarParams', 'default_sonar_data', 'load_sonar', 'ping',
           'sonar_from_mapping']

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SonarParams:
    """Sonar settings as written in YAML (degrees at this edge only)."""

    max_range: float
    field_of_view_deg: float
    bearing_resolution_deg: float = 0.0
    range_resolution: float = 0.0
    apply_field_of_view: bool = True
    wrap_bearing: bool = True
    ping_period: float = 0.0

    def __post_init__(self) -> None:
        if self.max_range <= 0.0:
            raise ValueError(f'max_range must be > 0 m, got {self.max_range}')
        if not 0.0 < self.field_of_view_deg <= 360.0:
            raise ValueError(f'field_of_view_deg must be in (0, 360], got {self.field_of_view_deg}')
        for name in ('bearing_resolution_deg', 'range_resolution', 'ping_period'):
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')


@dataclass(frozen=True)
class Contacts:
    """The returns of one ping, in obstacle-point order; ``len()`` is the number of contacts.

    ``range`` [m] and ``bearing`` [rad, positive to starboard] have shape (k,); ``point`` holds
    the index of each contact's obstacle point (shape (k,), int).
    """

    range: FloatArray
    bearing: FloatArray
    point: npt.NDArray[np.intp]

    @staticmethod
    def empty() -> 'Contacts':
        """A ping that saw nothing."""
        return Contacts(np.empty(0), np.empty(0), np.empty(0, dtype=np.intp))

    def __len__(self) -> int:
        return int(self.range.shape[0])


@dataclass(frozen=True)
class Sonar:
    """Sonar settings in SI radians plus the obstacle points it can see."""

    max_range: float
    half_fov: float
    bearing_resolution: float
    range_resolution: float
    apply_field_of_view: bool
    wrap_bearing: bool
    ping_period: float
    grid: PointGrid
    quiet: 'QuietZone' = field(default_factory=lambda: QuietZone(), init=False, compare=False,
                               repr=False)
    """What the last empty ping proved about the next one (each Sonar has its own)."""

    @staticmethod
    def from_params(params: SonarParams, points: FloatArray, cell: float | None = None) -> 'Sonar':
        """Compile ``params`` with obstacle ``points`` (shape (n, 2), NED [m]).

        The points are indexed in a grid of ``cell`` [m] squares: a quarter of the range the
        pings will ask for works well (default: a quarter of the sonar's range).
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        grid = PointGrid(np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1]),
                         cell if cell is not None else params.max_range / 4.0)
        return Sonar(params.max_range, math.radians(params.field_of_view_deg) / 2.0,
                     math.radians(params.bearing_resolution_deg), params.range_resolution,
                     params.apply_field_of_view, params.wrap_bearing, params.ping_period, grid)

    @property
    def points(self) -> FloatArray:
        """The obstacle points, shape (n, 2) NED [m]."""
        return np.column_stack([self.grid.north, self.grid.east])


def ping(sonar: Sonar, north: float, east: float, psi: float,
         max_range: float | None = None) -> Contacts:
    """Detect the obstacle points seen from ``(north, east)`` [m] at heading ``psi`` [rad].

    ``max_range`` [m] optionally narrows the scan further (a consumer that ignores contacts
    beyond some range asks for less work); it never widens it.
    """
    reach = sonar.max_range if max_range is None else min(max_range, sonar.max_range)
    if sonar.quiet.holds(north, east, psi, reach):
        return _NOTHING
    near = sonar.grid.near(north, east, reach)
    nearest = near.box_distance(north, east)
    if nearest > reach:
        sonar.quiet.note_out_of_range(sonar, north, east, psi, reach, nearest)
        return _NOTHING
    d_north = near.north - north
    d_east = near.east - east
    dist2 = d_north * d_north + d_east * d_east
    in_range = dist2 <= reach * reach
    keep = in_range.nonzero()[0]  # np.flatnonzero's wrapper costs more than the work here
    if keep.size == 0:
        sonar.quiet.note_out_of_range(sonar, north, east, psi, reach, math.sqrt(float(dist2.min())))
        return _NOTHING
    brg = np.arctan2(d_east[keep], d_north[keep]) - psi  # Appendix A: atan2(..) - psi
    if sonar.wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    if sonar.apply_field_of_view:
        outside = np.abs(brg) - sonar.half_fov  # > 0 outside the fan, by that many radians
        in_fan = (outside <= 0.0).nonzero()[0]
        if in_fan.size == 0:  # all abeam or astern: common right after passing an obstacle
            sonar.quiet.note_abeam(sonar, north, east, psi, reach, dist2, in_range, outside)
            return _NOTHING
        keep, brg = keep[in_fan], brg[in_fan]
    idx = near.point[keep]
    rng = np.sqrt(dist2[keep])
    if sonar.range_resolution > 0.0:
        rng = _quantise(rng, sonar.range_resolution)
    if sonar.bearing_resolution > 0.0:
        brg = _quantise(brg, sonar.bearing_resolution)
    return Contacts(rng, brg, idx)


_NOTHING = Contacts.empty()
_SLACK = 1e-6
"""[m] or [rad] taken off every quiet zone, far above the round-off of what bounds it."""


class QuietZone:
    """Poses from which a ping is known to find nothing, learnt from the last empty ping.

    A ping at pose P0 that saw nothing knows how far its points were. A later ping of the same
    reach from P within ``radius`` of P0 and, where bearings matter, with a heading within
    ``psi_tolerance`` of P0's, can see nothing either:

    * out of range: every point is at least D from P0 (D from the candidates and the edge of
      the grid block), so from P at least D - radius > reach away (triangle inequality);
    * abeam: every point in range is outside the fan by at least m radians and at least d from
      P0. Moving by delta < d turns a point's bearing by at most asin(delta / d), so with
      radius = d sin(m / 2) and psi_tolerance = m / 2 it stays outside. Only with wrapped
      bearings: Appendix A's unwrapped ones jump by 2 pi at the arctangent's branch cut.

    Open water costs one distance test per ping this way. Purely an optimisation: it never
    changes what a ping returns (tested against pings without it).
    """

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self.zone = (math.nan, math.nan, math.nan, math.nan, -1.0, 0.0)

    def holds(self, north: float, east: float, psi: float, reach: float) -> bool:
        """True when a ping of ``reach`` from this pose is known to be empty."""
        q_north, q_east, q_psi, q_reach, radius2, psi_tolerance = self.zone
        dn, de = north - q_north, east - q_east
        return (reach == q_reach and dn * dn + de * de < radius2
                and abs(psi - q_psi) < psi_tolerance)

    def note_out_of_range(self, sonar: Sonar, north: float, east: float, psi: float,
                          reach: float, nearest: float) -> None:
        """Every candidate is at least ``nearest`` [m] away and beyond ``reach``."""
        far = min(nearest, sonar.grid.edge_distance(north, east, reach))
        self._set(north, east, psi, reach, far - reach, math.inf)

    def note_abeam(self, sonar: Sonar, north: float, east: float, psi: float, reach: float,
                   dist2: FloatArray, in_range: npt.NDArray[np.bool_], outside: FloatArray) -> None:
        """Points in range (``in_range`` of the candidates' ``dist2``) are all ``outside`` the fan."""
        if not sonar.wrap_bearing:
            return
        beyond = dist2[~in_range]
        far = min(math.sqrt(float(beyond.min())) if beyond.size else math.inf,
                  sonar.grid.edge_distance(north, east, reach))
        closest = math.sqrt(float(dist2[in_range].min()))
        margin = float(outside.min())
        self._set(north, east, psi, reach, min(far - reach, closest * math.sin(margin / 2.0)),
                  margin / 2.0)

    def _set(self, north: float, east: float, psi: float, reach: float, radius: float,
             psi_tolerance: float) -> None:
        if not self.enabled:
            return
        radius -= _SLACK
        self.zone = (north, east, psi, reach, radius * radius if radius > 0.0 else -1.0,
                     psi_tolerance - _SLACK)


def _quantise(values: FloatArray, step: float) -> FloatArray:
    """Round to the nearest multiple of ``step`` (halves away from zero, as a display would)."""
    scaled = values / step
    return np.trunc(scaled + np.copysign(0.5, scaled)) * step  # = sign(s) floor(|s| + 1/2)


def default_sonar_data() -> dict[str, Any]:
    """The shipped sonar defaults (``data/sonar.yaml``) as a mapping."""
    ref = resources.files('remus_sonar').joinpath('data', 'sonar.yaml')
    with resources.as_file(ref) as path:
        return load_yaml(path)


def sonar_from_mapping(data: Mapping[str, Any], source: str,
                       overrides: Mapping[str, Any] | None = None) -> SonarParams:
    """Build :class:`SonarParams` from ``data`` updated by ``overrides``; errors name ``source``."""
    return build(SonarParams, merge(data, overrides or {}), source)


def load_sonar(path: Path | str | None = None,
               overrides: Mapping[str, Any] | None = None) -> SonarParams:
    """Load sonar settings from ``path`` (the shipped defaults when None)."""
    if path is None:
        return sonar_from_mapping(default_sonar_data(), 'sonar.yaml', overrides)
    return sonar_from_mapping(load_yaml(path), str(path), overrides)
