"""The 2-D forward-look sonar of Chapter IV.B as a pure, vectorised function.

A ping sees every obstacle point inside the scan (cookie-cutter: probability of detection one
inside, zero outside) and reports each as a contact with a range and a bearing relative to the
bow. Bearings follow the thesis: radians, positive to starboard (clockwise seen from above).

Obstacles are a point set, shape (n, 2) of NED ``[north, east]`` in metres: the thesis models
a w x l obstacle as points 1 m apart. One ping over 100 000 points costs a few vectorised numpy
passes; the arctangent is only taken for the points already known to be in range.

Moving obstacles (issue 12, item 7; :mod:`.motion`): their points are pinged where they are at
the ping's time by :func:`ping_moving`, beside the stationary ones, which keep the grid and the
quiet zones; a sonar without moving points never takes that path.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, NamedTuple

import numpy as np
import numpy.typing as npt

from remus_msgs_py.params import build, load_yaml, merge

from .grid import PointGrid
from .motion import MovingPoints
from .realism import (ClutterParams, DetectionParams, MeasurementParams, OcclusionParams,
                      RealismParams, sense)

__all__ = ['Contacts', 'NO_QUIET_ZONE', 'QuietZone', 'Sonar', 'Sonar3DParams', 'SonarParams',
           'default_sonar_data', 'load_sonar', 'ping', 'ping_moving', 'ping_quiet', 'ping_real',
           'quantise',
           'sonar_from_mapping']

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Sonar3DParams:
    """The 3-D fan (:mod:`.fan3d`), off by default, as written in YAML (degrees).

    The vertical aperture runs from ``elevation_up_deg`` above the sonar's horizontal plane to
    ``elevation_down_deg`` below it (Thesis Ch. VI.B: "from ten degrees above the horizontal to
    thirty degrees below"), in the pitched vehicle frame when a pitch is given. The seabed is met
    by beams ``beam_bearing_step_deg`` x ``beam_elevation_step_deg`` apart, marched in
    ``march_step`` [m] steps over a gridded seabed. ``enabled`` is read by the callers (runner,
    node), which ping in 3-D only when it is true.
    """

    enabled: bool = False
    elevation_up_deg: float = 10.0
    elevation_down_deg: float = 30.0
    elevation_resolution_deg: float = 1.0
    beam_bearing_step_deg: float = 1.0
    beam_elevation_step_deg: float = 1.0
    march_step: float = 0.5

    def __post_init__(self) -> None:
        for name in ('elevation_up_deg', 'elevation_down_deg'):
            if not -90.0 <= getattr(self, name) <= 90.0:
                raise ValueError(f'{name} must be in [-90, 90], got {getattr(self, name)}')
        if not self.elevation_up_deg + self.elevation_down_deg > 0.0:
            raise ValueError(f'elevation_up_deg ({self.elevation_up_deg}) must be above '
                             f'-elevation_down_deg ({-self.elevation_down_deg})')
        if self.elevation_resolution_deg < 0.0:
            raise ValueError(f'elevation_resolution_deg must be >= 0, got {self.elevation_resolution_deg}')
        for name in ('beam_bearing_step_deg', 'beam_elevation_step_deg', 'march_step'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')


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
    latency: float = 0.0
    fan3d: Sonar3DParams = Sonar3DParams()
    detection: DetectionParams = DetectionParams()
    measurement: MeasurementParams = MeasurementParams()
    clutter: ClutterParams = ClutterParams()
    occlusion: OcclusionParams = OcclusionParams()

    @property
    def realism(self) -> RealismParams:
        """The realistic-sonar blocks (:mod:`.realism`) together."""
        return RealismParams(self.detection, self.measurement, self.clutter, self.occlusion)

    def __post_init__(self) -> None:
        if self.max_range <= 0.0:
            raise ValueError(f'max_range must be > 0 m, got {self.max_range}')
        if not 0.0 < self.field_of_view_deg <= 360.0:
            raise ValueError(f'field_of_view_deg must be in (0, 360], got {self.field_of_view_deg}')
        for name in ('bearing_resolution_deg', 'range_resolution', 'ping_period', 'latency'):
            if not getattr(self, name) >= 0.0 or not math.isfinite(getattr(self, name)):
                raise ValueError(f'{name} must be a finite number >= 0, got {getattr(self, name)}')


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
    """Sonar settings in SI radians plus the obstacle points it can see.

    ``quiet_zones`` False makes :func:`ping_quiet` learn nothing (every ping does the work, as a
    straight port of Appendix A would; the benchmarks' baseline). ``realism`` and the per-point
    ``target_strength`` [dB] (NaN: the detection block's default) serve :func:`ping_real`.
    ``moving`` holds the moving obstacles' points (None: none moves); the ``grid`` then holds
    the others, ``stationary`` (their indices among all points) numbering them.
    """

    max_range: float
    half_fov: float
    bearing_resolution: float
    range_resolution: float
    apply_field_of_view: bool
    wrap_bearing: bool
    ping_period: float
    grid: PointGrid
    quiet_zones: bool = True
    realism: RealismParams = RealismParams()
    target_strength: FloatArray | None = None
    moving: MovingPoints | None = None
    stationary: npt.NDArray[np.intp] | None = None

    @staticmethod
    def from_params(params: SonarParams, points: FloatArray, cell: float | None = None,
                    target_strength: FloatArray | None = None,
                    moving: MovingPoints | None = None) -> 'Sonar':
        """Compile ``params`` with obstacle ``points`` (shape (n, 2), NED [m]) and optionally
        each point's ``target_strength`` [dB] (NaN or None: the detection block's default) and
        the ``moving`` ones among them (:func:`.motion.moving_points`; pinged by
        :func:`ping_moving` only).

        The stationary points are indexed in a grid of ``cell`` [m] squares: a quarter of the
        range the pings will ask for works well (default: a quarter of the sonar's range).
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        stationary = None
        if moving is not None:
            stationary = np.setdiff1d(np.arange(len(pts), dtype=np.intp), moving.point)
            pts = pts[stationary]
        grid = PointGrid(np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1]),
                         cell if cell is not None else params.max_range / 4.0)
        ts = np.full(len(pts) + (0 if moving is None else len(moving.point)),
                     params.detection.target_strength)
        if target_strength is not None:
            given = np.asarray(target_strength, dtype=np.float64).reshape(-1)
            if given.shape != ts.shape:
                raise ValueError(f'target_strength: expected one per point ({len(pts)}), got {given.shape[0]}')
            ts = np.where(np.isnan(given), ts, given)
        return Sonar(params.max_range, math.radians(params.field_of_view_deg) / 2.0,
                     math.radians(params.bearing_resolution_deg), params.range_resolution,
                     params.apply_field_of_view, params.wrap_bearing, params.ping_period, grid,
                     realism=params.realism, target_strength=ts, moving=moving,
                     stationary=stationary)

    @property
    def points(self) -> FloatArray:
        """The obstacle points of the grid (the stationary ones), shape (n, 2) NED [m]."""
        return np.column_stack([self.grid.north, self.grid.east])


def ping(sonar: Sonar, north: float, east: float, psi: float,
         max_range: float | None = None) -> Contacts:
    """Detect the obstacle points seen from ``(north, east)`` [m] at heading ``psi`` [rad].

    ``max_range`` [m] optionally narrows the scan further (a consumer that ignores contacts
    beyond some range asks for less work); it never widens it. Remembers nothing: a caller
    pinging along a path saves work with :func:`ping_quiet`.
    """
    return ping_quiet(sonar, NO_QUIET_ZONE, north, east, psi, max_range)[0]


def ping_real(sonar: Sonar, quiet: 'QuietZone', north: float, east: float, psi: float,
              seed: int, step: int, max_range: float | None = None, *,
              t: float | None = None) -> tuple[Contacts, 'QuietZone']:
    """The realistic sonar's ping at simulation ``step`` of a run seeded ``seed``: the ideal
    ping's exact returns, through :func:`.realism.sense` (shadows, Pd, noise, clutter), then
    wrapped and quantised as :func:`ping` does. Clutter returns carry point index -1.

    Every draw depends on (seed, step, point) only (:mod:`.draws`), and a return is shadowed
    only by nearer ones, so a caller that asks for ``max_range`` [m] gets exactly the returns
    of the full ping whose true range is within it (clutter always spans the whole fan): the
    runner asks for the avoidance law's relevance range plus :func:`.realism.noise_reach`.
    With moving obstacles the ping's time ``t`` [s] places them (:func:`ping_moving`)."""
    if sonar.moving is None:
        exact, quiet = ping_quiet(sonar, quiet, north, east, psi, max_range, exact=True)
    else:
        if t is None:
            raise ValueError('ping_real: a sonar with moving obstacles needs the ping time t')
        exact, quiet = ping_moving(sonar, quiet, north, east, psi, t, max_range, exact=True)
    ts = sonar.target_strength
    point_ts = ts[exact.point] if ts is not None else np.full(len(exact), sonar.realism.detection.target_strength)
    rng, brg, point = sense(sonar.realism, seed, step, exact.range, exact.bearing, exact.point,
                            point_ts, sonar.max_range, sonar.half_fov)
    if sonar.wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    if sonar.range_resolution > 0.0:
        rng = quantise(rng, sonar.range_resolution)
    if sonar.bearing_resolution > 0.0:
        brg = quantise(brg, sonar.bearing_resolution)
    return Contacts(rng, brg, point), quiet


def ping_quiet(sonar: Sonar, quiet: 'QuietZone', north: float, east: float, psi: float,
               max_range: float | None = None, *, exact: bool = False) -> tuple[Contacts, 'QuietZone']:
    """:func:`ping`, skipped when ``quiet`` (what an earlier empty ping proved) holds here; returns
    the contacts and the quiet zone for the next ping (the caller keeps it: one per path pinged).
    ``exact`` leaves ranges and bearings unquantised (:func:`ping_real` quantises after noise).

    Bit-identical to :func:`ping` for any ``quiet`` this function returned for the same sonar.
    """
    reach = sonar.max_range if max_range is None else min(max_range, sonar.max_range)
    if quiet.holds(north, east, psi, reach):
        return _NOTHING, quiet
    near = sonar.grid.near(north, east, reach)
    nearest = near.box_distance(north, east)
    if nearest > reach:
        return _NOTHING, _out_of_range(sonar, quiet, north, east, psi, reach, nearest)
    d_north = near.north - north
    d_east = near.east - east
    dist2 = d_north * d_north + d_east * d_east
    in_range = dist2 <= reach * reach
    keep = in_range.nonzero()[0]  # np.flatnonzero's wrapper costs more than the work here
    if keep.size == 0:
        return _NOTHING, _out_of_range(sonar, quiet, north, east, psi, reach,
                                       math.sqrt(float(dist2.min())))
    brg = np.arctan2(d_east[keep], d_north[keep]) - psi  # Appendix A: atan2(..) - psi
    if sonar.wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    if sonar.apply_field_of_view:
        outside = np.abs(brg) - sonar.half_fov  # > 0 outside the fan, by that many radians
        in_fan = (outside <= 0.0).nonzero()[0]
        if in_fan.size == 0:  # all abeam or astern: common right after passing an obstacle
            return _NOTHING, _abeam(sonar, quiet, north, east, psi, reach, dist2, in_range, outside)
        keep, brg = keep[in_fan], brg[in_fan]
    idx = near.point[keep]
    rng = np.sqrt(dist2[keep])
    if exact:
        return Contacts(rng, brg, idx), quiet
    if sonar.range_resolution > 0.0:
        rng = quantise(rng, sonar.range_resolution)
    if sonar.bearing_resolution > 0.0:
        brg = quantise(brg, sonar.bearing_resolution)
    return Contacts(rng, brg, idx), quiet


def ping_moving(sonar: Sonar, quiet: 'QuietZone', north: float, east: float, psi: float,
                t: float, max_range: float | None = None, *,
                exact: bool = False) -> tuple[Contacts, 'QuietZone']:
    """:func:`ping_quiet` of a sonar with moving obstacles at the ping's time ``t`` [s].

    The stationary points go through :func:`ping_quiet` (grid, quiet zone) unquantised, the
    moving ones, placed at ``t`` (:meth:`.motion.MovingPoints.at`), through the same steps in
    the same order (range, Appendix A's bearing, wrap, field of view); the contacts are merged
    in ascending point order, as one grid would give them, then quantised. So a moving
    obstacle with zero velocity gives the stationary ping's contacts bit for bit (tested).
    """
    assert sonar.moving is not None and sonar.stationary is not None
    fixed, quiet = ping_quiet(sonar, quiet, north, east, psi, max_range, exact=True)
    reach = sonar.max_range if max_range is None else min(max_range, sonar.max_range)
    if not sonar.moving.near(t, north, east, reach):  # open water: the stationary ones only
        return _quantised(sonar, fixed.range, fixed.bearing, sonar.stationary[fixed.point],
                          exact), quiet
    p_north, p_east = sonar.moving.at(t)
    d_north = p_north - north
    d_east = p_east - east
    dist2 = d_north * d_north + d_east * d_east
    keep = (dist2 <= reach * reach).nonzero()[0]
    brg = np.arctan2(d_east[keep], d_north[keep]) - psi  # Appendix A: atan2(..) - psi
    if sonar.wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    if sonar.apply_field_of_view:
        in_fan = (np.abs(brg) - sonar.half_fov <= 0.0).nonzero()[0]
        keep, brg = keep[in_fan], brg[in_fan]
    point = np.concatenate([sonar.stationary[fixed.point], sonar.moving.point[keep]])
    order = np.argsort(point, kind='stable')
    rng = np.concatenate([fixed.range, np.sqrt(dist2[keep])])[order]
    brg = np.concatenate([fixed.bearing, brg])[order]
    return _quantised(sonar, rng, brg, point[order], exact), quiet


def _quantised(sonar: Sonar, rng: FloatArray, brg: FloatArray, point: npt.NDArray[np.intp],
               exact: bool) -> Contacts:
    """The contacts, quantised as :func:`ping_quiet` does unless ``exact``."""
    if exact or rng.shape[0] == 0:
        return Contacts(rng, brg, point)
    if sonar.range_resolution > 0.0:
        rng = quantise(rng, sonar.range_resolution)
    if sonar.bearing_resolution > 0.0:
        brg = quantise(brg, sonar.bearing_resolution)
    return Contacts(rng, brg, point)


_NOTHING = Contacts.empty()
_SLACK = 1e-6
"""[m] or [rad] taken off every quiet zone, far above the round-off of what bounds it."""


class QuietZone(NamedTuple):
    """Poses from which a ping is known to find nothing, learnt from the last empty ping.

    A ping of the same ``reach`` [m] from within sqrt(``radius2``) [m] of P0 = (``north``,
    ``east``) [m] and, where bearings matter, within ``psi_tolerance`` [rad] of its ``psi`` sees
    nothing either: every point was out of range by more than the radius, or abeam outside the fan
    by more than the bearing can turn (wrapped bearings only; the triangle-inequality proof is in
    docs/performance.md, "In-process core"). ``radius2`` < 0: holds nowhere. Purely an
    optimisation, one distance test per ping in open water; it never changes what a ping returns
    (tested against pings without it). A value: :func:`ping_quiet` returns the next one.
    """

    north: float = math.nan
    east: float = math.nan
    psi: float = math.nan
    reach: float = math.nan
    radius2: float = -1.0
    psi_tolerance: float = 0.0

    def holds(self, north: float, east: float, psi: float, reach: float) -> bool:
        """True when a ping of ``reach`` from this pose is known to be empty."""
        q_north, q_east, q_psi, q_reach, radius2, psi_tolerance = self
        dn, de = north - q_north, east - q_east
        return (reach == q_reach and dn * dn + de * de < radius2
                and abs(psi - q_psi) < psi_tolerance)


NO_QUIET_ZONE = QuietZone()
"""Nothing known yet: the quiet zone to start a path with."""


def _out_of_range(sonar: Sonar, quiet: QuietZone, north: float, east: float, psi: float,
                  reach: float, nearest: float) -> QuietZone:
    """Every candidate is at least ``nearest`` [m] away and beyond ``reach``."""
    far = min(nearest, sonar.grid.edge_distance(north, east, reach))
    return _zone(sonar, quiet, north, east, psi, reach, far - reach, math.inf)


def _abeam(sonar: Sonar, quiet: QuietZone, north: float, east: float, psi: float, reach: float,
           dist2: FloatArray, in_range: npt.NDArray[np.bool_], outside: FloatArray) -> QuietZone:
    """Points in range (``in_range`` of the candidates' ``dist2``) are all ``outside`` the fan."""
    if not sonar.wrap_bearing:
        return quiet
    beyond = dist2[~in_range]
    far = min(math.sqrt(float(beyond.min())) if beyond.size else math.inf,
              sonar.grid.edge_distance(north, east, reach))
    closest = math.sqrt(float(dist2[in_range].min()))
    margin = float(outside.min())
    return _zone(sonar, quiet, north, east, psi, reach,
                 min(far - reach, closest * math.sin(margin / 2.0)), margin / 2.0)


def _zone(sonar: Sonar, quiet: QuietZone, north: float, east: float, psi: float, reach: float,
          radius: float, psi_tolerance: float) -> QuietZone:
    """The zone around this pose, ``_SLACK`` smaller (``quiet`` unchanged without quiet zones)."""
    if not sonar.quiet_zones:
        return quiet
    radius -= _SLACK
    return QuietZone(north, east, psi, reach, radius * radius if radius > 0.0 else -1.0,
                     psi_tolerance - _SLACK)


def quantise(values: FloatArray, step: float | FloatArray) -> FloatArray:
    """Round to the nearest multiple of ``step`` (halves away from zero, as a display would).

    ``step`` is one value or one per element (the batch sonar's per-contact resolutions).
    """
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
