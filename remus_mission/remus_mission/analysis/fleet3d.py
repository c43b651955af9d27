"""Many compiled 3-D runs packed into numpy arrays of shape (n_runs,), for the 3-D batch core.

The vertical twin of :mod:`.fleet`: :func:`pack3d` reads every number a run needs from its
:class:`~remus_mission.runner3d.Simulation3D` (the objects :func:`runner3d.run3d` uses, nothing
re-derived) one value per run, per leg (n, legs) for the track and the depth law of each leg.
What changes the code path or is shared by the vectorised ping (integrator, thesis-mode
switches, the time grid, the fins, the sonar's settings, reach and seabed) forms the
:class:`Structure3D`; obstacle points may differ run by run and are stacked into one
:class:`~remus_sonar.fan3d.Sonar3D`, each run owning a contiguous slice (``first``, ``count``).
The vehicles are kept compiled (:class:`~remus_dynamics.plant3d.Vehicle3D`, one per distinct
vehicle) for the speed schedule's per-step models.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Callable, Mapping, NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

from remus_dynamics.params import FinsParams
from remus_dynamics.plant3d import Vehicle3D
from remus_sonar.fan3d import Sonar3D
from remus_sonar.sonar import SonarParams

from ..runner3d import Simulation3D

__all__ = ['Fleet3D', 'Structure3D', 'pack3d', 'structure3d_of']

FloatArray = npt.NDArray[np.float64]


class Structure3D(NamedTuple):
    """What must be equal across a 3-D fleet: the code path, the time grid and the shared sonar
    (its settings, reach and seabed; ``seabed`` is the scenario's resolved seabed spec)."""

    dt: float
    steps: int
    integrator: str
    substeps: int
    cross_track: str
    heading_wrap: str
    threshold_inclusive: bool
    appendix_increase_weight: bool
    vertical_inclusive: bool
    fins: FinsParams
    sonar: SonarParams
    reach: float
    seabed: str


def structure3d_of(sim: Simulation3D) -> Structure3D:
    """The :class:`Structure3D` of one compiled 3-D run."""
    ap, s = sim.autopilot, sim.scenario
    return Structure3D(sim.dt, sim.steps, s.dynamics.integrator, s.dynamics.substeps,
                       ap.planar.guidance.cross_track, ap.planar.heading_wrap,
                       ap.planar.avoidance.inclusive, ap.planar.avoidance.appendix_increase_weight,
                       ap.vertical.inclusive, s.vehicle.fins, s.sonar, sim.sonar_reach,
                       repr(sorted((s.seabed_spec or {}).items())))


@dataclass(frozen=True)
class Fleet3D:
    """``n`` 3-D runs sharing one :class:`Structure3D`.

    ``values`` maps a per-run parameter to shape (n,); ``track`` a per-leg one to (n, legs_max)
    (the planar track, the depth law's numbers, the leg's depth, altitude and speed commands);
    ``legs`` (n,) the waypoint counts; ``sonar``/``open_water`` the shared fan over every run's
    points stacked (run k owns points ``first[k]:first[k] + count[k]``); ``vehicles`` the
    distinct compiled vehicles and ``vehicle`` (n,) each run's index into them.
    """

    structure: Structure3D
    values: Mapping[str, FloatArray]
    track: Mapping[str, FloatArray]
    legs: npt.NDArray[np.intp]
    sonar: Sonar3D
    open_water: Sonar3D
    first: npt.NDArray[np.intp]
    count: npt.NDArray[np.intp]
    vehicles: tuple[Vehicle3D, ...]
    vehicle: npt.NDArray[np.intp]

    def __len__(self) -> int:
        return int(self.legs.shape[0])


def _speed(s: Simulation3D, field: str, off: float) -> float:
    sp = s.autopilot.speed
    return float(getattr(sp, field)) if sp is not None else off


_SCALARS: dict[str, Callable[[Simulation3D], float]] = {
    'north0': lambda s: s.scenario.start.north,
    'east0': lambda s: s.scenario.start.east,
    'psi0': lambda s: s.scenario.psi0,
    'v0': lambda s: s.scenario.start.v,
    'r0': lambda s: s.scenario.start.r,
    'z0': lambda s: s.scenario.start.depth,
    'look_ahead': lambda s: s.autopilot.planar.guidance.look_ahead,
    'k_r': lambda s: s.autopilot.planar.controller.k[1],
    's_r': lambda s: s.autopilot.planar.controller.s[1],
    's_psi': lambda s: s.autopilot.planar.controller.s[2],
    'eta': lambda s: s.autopilot.planar.controller.eta,
    'phi': lambda s: s.autopilot.planar.controller.phi,
    'rudder_limit': lambda s: s.autopilot.planar.controller.rudder_limit,
    'r_com': lambda s: s.autopilot.planar.controller.r_com,
    'enabled': lambda s: float(s.autopilot.planar.avoidance.enabled),
    'center_deg': lambda s: s.autopilot.planar.avoidance.center_deg,
    'shape_deg': lambda s: s.autopilot.planar.avoidance.shape_deg,
    'a': lambda s: s.autopilot.planar.avoidance.a,
    'b': lambda s: s.autopilot.planar.avoidance.b,
    'threshold': lambda s: s.autopilot.planar.avoidance.threshold,
    'max_heading': lambda s: s.autopilot.planar.avoidance.max_heading,
    'cluster_distance': lambda s: s.autopilot.planar.avoidance.cluster_distance,
    'v_enabled': lambda s: float(s.autopilot.vertical.enabled),
    'v_elevation_center_deg': lambda s: s.autopilot.vertical.elevation_center_deg,
    'v_elevation_shape_deg': lambda s: s.autopilot.vertical.elevation_shape_deg,
    'v_bearing_shape_deg': lambda s: s.autopilot.vertical.bearing_shape_deg,
    'v_a': lambda s: s.autopilot.vertical.a,
    'v_b': lambda s: s.autopilot.vertical.b,
    'v_threshold': lambda s: s.autopilot.vertical.threshold,
    'v_max_depth_offset': lambda s: s.autopilot.vertical.max_depth_offset,
    'v_seabed_band': lambda s: s.autopilot.vertical.seabed_band,
    'v_margin': lambda s: s.autopilot.vertical.margin,
    'v_hysteresis': lambda s: s.autopilot.vertical.hysteresis,
    'v_tan_climb': lambda s: s.autopilot.vertical.tan_climb,
    'v_min_depth': lambda s: s.autopilot.vertical.min_depth,
    'speed_enabled': lambda s: float(s.autopilot.speed is not None and s.autopilot.speed.enabled),
    'slow_fraction': lambda s: _speed(s, 'slow_fraction', 1.0),
    'full_psi_oa': lambda s: math.radians(_speed(s, 'full_psi_oa_deg', 1.0)),
    'full_z_oa': lambda s: _speed(s, 'full_z_oa', 1.0),
    'surge_c': lambda s: -_surge(s).X_uu,
    'surge_mass': lambda s: s.scenario.vehicle.mass - _surge(s).X_udot,
    'hull_length': lambda s: s.scenario.vehicle.length,
    'hull_diameter': lambda s: s.scenario.vehicle.diameter,
    'saturation_limit': lambda s: math.radians(s.scenario.autopilot.heading.rudder_limit_deg),
    'stern_limit': lambda s: math.radians(_depth_params(s).delta_s_limit_deg),
}
"""Per-run numbers and where each comes from in a compiled :class:`Simulation3D`."""


def _surge(s: Simulation3D) -> Any:
    if s.scenario.vehicle.surge is None:
        raise ValueError(f'{s.scenario.source}: the vehicle has no surge block')
    return s.scenario.vehicle.surge


def _depth_params(s: Simulation3D) -> Any:
    if s.scenario.autopilot.depth is None:
        raise ValueError(f'{s.scenario.source}: no depth block')
    return s.scenario.autopilot.depth


_DESIGN = ('k_w', 'k_q', 'k_theta', 's_w', 's_q', 's_theta', 's_z', 'eta', 'phi', 'delta_s_limit',
           'error_limit', 'min_depth', 'min_altitude')
"""The per-leg depth-law numbers, as :class:`remus_autopilot.batch.BatchDepth` names them."""
_PLANAR = ('north', 'east', 'origin_north', 'origin_east', 'length', 'psi_track', 'watch_radius')


def _leg_rows(s: Simulation3D) -> dict[str, list[float]]:
    """Per-leg numbers of one run: the planar track, the depth law, and the leg's depth command
    (NaN: altitude mode), altitude command and cruise speed, resolved as
    :func:`remus_autopilot.depth_control.depth_command` resolves them."""
    ap = s.autopilot
    t = ap.planar.track
    rows: dict[str, list[float]] = {k: list(getattr(t, k)) for k in _PLANAR}
    # Appendix A's atan2 of the leg, taken with math.atan2 as guidance.line_of_sight does.
    rows['leg_angle'] = [math.atan2(e - oe, n - on) for n, e, on, oe in
                         zip(t.north, t.east, t.origin_north, t.origin_east)]
    for k in _DESIGN:
        rows[k] = []
    rows.update(depth=[], altitude=[], speed=[])
    for j, d in enumerate(ap.designs):
        for k, v in zip(_DESIGN, (*d.k[:3], *d.s, d.eta, d.phi, d.delta_s_limit, d.error_limit,
                                  d.min_depth, d.min_altitude)):
            rows[k].append(v)
        depth, alt = ap.depths[j], ap.altitudes[j]
        if depth is None and alt is None:
            if d.mode == 'depth':
                depth = d.depth
            else:
                alt = d.altitude
        rows['depth'].append(math.nan if depth is None else depth)
        rows['altitude'].append(math.nan if alt is None else alt)
        rows['speed'].append(ap.speeds[j])
    return rows


def pack3d(sims: Sequence[Simulation3D]) -> Fleet3D:
    """Pack compiled 3-D runs sharing one :class:`Structure3D`; raises ValueError otherwise."""
    if not sims:
        raise ValueError('pack3d needs at least one run')
    structure = structure3d_of(sims[0])
    for i, sim in enumerate(sims):
        if structure3d_of(sim) != structure:
            raise ValueError(f'run {i} differs in structure from run 0 '
                             f'({structure3d_of(sim)} != {structure}); pack them separately')
    values = {k: np.array([get(s) for s in sims], dtype=np.float64) for k, get in _SCALARS.items()}
    legs = np.array([len(s.autopilot.planar.track) for s in sims], dtype=np.intp)
    rows = [_leg_rows(s) for s in sims]
    track = {k: np.zeros((len(sims), int(legs.max()))) for k in rows[0]}
    for i, r in enumerate(rows):
        for k, v in r.items():
            track[k][i, :len(v)] = v
    points = [np.column_stack([s.fan.sonar.planar.grid.north, s.fan.sonar.planar.grid.east,
                               s.fan.sonar.depth]) for s in sims]
    count = np.array([len(p) for p in points], dtype=np.intp)
    first = np.concatenate([[0], np.cumsum(count)[:-1]]).astype(np.intp)
    s0 = sims[0]
    seabed = s0.fan.sonar.seabed
    sonar = Sonar3D.from_params(s0.scenario.sonar, np.vstack(points).reshape(-1, 3), seabed=seabed,
                                cell=s0.sonar_reach / 4.0)
    vehicles: list[Vehicle3D] = []
    vehicle = np.zeros(len(sims), dtype=np.intp)
    for i, s in enumerate(sims):
        for known, compiled in enumerate(vehicles):
            if compiled is s.vehicle or (compiled.params == s.vehicle.params
                                         and compiled.current == s.vehicle.current):
                vehicle[i] = known
                break
        else:
            vehicle[i] = len(vehicles)
            vehicles.append(s.vehicle)
    return Fleet3D(structure, values, track, legs, sonar, replace(sonar, seabed=None), first,
                   count, tuple(vehicles), vehicle)
