"""Many compiled runs packed into numpy arrays of shape (n_runs,), for the batch core.

:func:`pack` reads every number a run needs from its :class:`~remus_mission.runner.Simulation`
(the same compiled objects :func:`runner.run` uses, so nothing is re-derived here) and lays
them out one value per run. Choices that change the *code path* rather than a number (the
integrator, the thesis-mode switches, ``dt`` and the step count) form the :class:`Structure`;
a :class:`Fleet` holds runs that share one. Per-run obstacle point sets of different sizes are
padded to equal length with ``inf`` coordinates, which are never in range and never nearest.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

from remus_dynamics.batch import pack_zoh
from remus_dynamics.integrators import ExactStepper
from remus_sonar.batch_realism import BatchRealism, RealismSwitches, realism_numbers, switches_of
from remus_sonar.latency import latency_steps

from ..runner import Simulation

__all__ = ['Fleet', 'Structure', 'pack', 'structure_of']

FloatArray = npt.NDArray[np.float64]


class Structure(NamedTuple):
    """What must be equal across a fleet: the code path and the time grid."""

    dt: float
    steps: int
    integrator: str
    substeps: int
    cross_track: str
    heading_wrap: str
    apply_field_of_view: bool
    wrap_bearing: bool
    quantise_range: bool
    quantise_bearing: bool
    ping_period: float
    threshold_inclusive: bool
    appendix_increase_weight: bool
    realism: RealismSwitches | None = None
    """The realistic sonar's blocks (:mod:`remus_sonar.batch_realism`); None: the ideal one."""
    latency_steps: int = 0
    """The sonar's latency in whole steps (:func:`remus_sonar.latency.latency_steps`); 0: none."""


def structure_of(sim: Simulation) -> Structure:
    """The :class:`Structure` of one compiled run."""
    ap, sonar, dyn = sim.autopilot, sim.sonar, sim.scenario.dynamics
    return Structure(sim.dt, sim.steps, dyn.integrator, dyn.substeps, ap.guidance.cross_track,
                     ap.heading_wrap, sonar.apply_field_of_view, sonar.wrap_bearing,
                     sonar.range_resolution > 0.0, sonar.bearing_resolution > 0.0,
                     sonar.ping_period, ap.avoidance.inclusive,
                     ap.avoidance.appendix_increase_weight, switches_of(sonar.realism),
                     latency_steps(sim.scenario.sonar.latency, sim.dt))


@dataclass(frozen=True)
class Fleet:
    """``n`` runs sharing one :class:`Structure`.

    ``values`` maps a parameter name to an array of shape (n,); ``track`` maps a leg quantity
    (``north``, ``east``, ``origin_north``, ``origin_east``, ``length``, ``psi_track``,
    ``leg_angle``, ``watch_radius``) to shape (n, w_max), ``legs`` (n,) the waypoint count;
    ``points_north``/``points_east`` are (n, p_max) NED [m], ``inf`` where padded. Picklable,
    so it can be sent to a worker process.
    """

    structure: Structure
    values: Mapping[str, FloatArray]
    track: Mapping[str, FloatArray]
    legs: npt.NDArray[np.intp]
    points_north: FloatArray
    points_east: FloatArray
    seeds: npt.NDArray[np.int64] | None = None
    """With the realistic sonar: each run's seed (its scenario's ``seed``), shape (n,)."""
    target_strength: FloatArray | None = None
    """With the realistic sonar: each point's target strength [dB], shape (n, p_max)."""

    def __len__(self) -> int:
        return int(self.legs.shape[0])


_SCALARS = {
    'north0': lambda s: s.scenario.start.north,
    'east0': lambda s: s.scenario.start.east,
    'psi0': lambda s: s.scenario.psi0,
    'v0': lambda s: s.scenario.start.v,
    'r0': lambda s: s.scenario.start.r,
    'a11': lambda s: s.model.a11, 'a12': lambda s: s.model.a12,
    'a21': lambda s: s.model.a21, 'a22': lambda s: s.model.a22,
    'b1': lambda s: s.model.b1, 'b2': lambda s: s.model.b2, 'speed': lambda s: s.model.speed,
    'current_north': lambda s: s.current.north, 'current_east': lambda s: s.current.east,
    'half_fov': lambda s: s.sonar.half_fov,
    'bearing_resolution': lambda s: s.sonar.bearing_resolution,
    'range_resolution': lambda s: s.sonar.range_resolution,
    'reach': lambda s: s.sonar_reach,
    'look_ahead': lambda s: s.autopilot.guidance.look_ahead,
    'k_r': lambda s: s.autopilot.controller.k[1],
    's_r': lambda s: s.autopilot.controller.s[1],
    's_psi': lambda s: s.autopilot.controller.s[2],
    'eta': lambda s: s.autopilot.controller.eta,
    'phi': lambda s: s.autopilot.controller.phi,
    'rudder_limit': lambda s: s.autopilot.controller.rudder_limit,
    'r_com': lambda s: s.autopilot.controller.r_com,
    'enabled': lambda s: float(s.autopilot.avoidance.enabled),
    'center_deg': lambda s: s.autopilot.avoidance.center_deg,
    'shape_deg': lambda s: s.autopilot.avoidance.shape_deg,
    'a': lambda s: s.autopilot.avoidance.a,
    'b': lambda s: s.autopilot.avoidance.b,
    'threshold': lambda s: s.autopilot.avoidance.threshold,
    'max_heading': lambda s: s.autopilot.avoidance.max_heading,
    'cluster_distance': lambda s: s.autopilot.avoidance.cluster_distance,
    'hull_length': lambda s: s.scenario.vehicle.length,
    'hull_diameter': lambda s: s.scenario.vehicle.diameter,
    'saturation_limit': lambda s: math.radians(s.scenario.autopilot.heading.rudder_limit_deg),
}
"""Per-run numbers and where each comes from in a compiled :class:`Simulation`."""


def pack(sims: Sequence[Simulation]) -> Fleet:
    """Pack compiled runs sharing one :class:`Structure`; raises ValueError otherwise."""
    if not sims:
        raise ValueError('pack needs at least one run')
    structure = structure_of(sims[0])
    for i, sim in enumerate(sims):
        if structure_of(sim) != structure:
            raise ValueError(f'run {i} differs in structure from run 0 '
                             f'({structure_of(sim)} != {structure}); pack them separately')
    values = {k: np.array([get(s) for s in sims], dtype=np.float64) for k, get in _SCALARS.items()}
    legs = np.array([len(s.autopilot.track) for s in sims], dtype=np.intp)
    w_max = int(legs.max())
    track = {k: np.zeros((len(sims), w_max)) for k in
             ('north', 'east', 'origin_north', 'origin_east', 'length', 'psi_track',
              'leg_angle', 'watch_radius')}
    for i, s in enumerate(sims):
        t = s.autopilot.track
        n = len(t)
        for name in ('north', 'east', 'origin_north', 'origin_east', 'length', 'psi_track',
                     'watch_radius'):
            track[name][i, :n] = getattr(t, name)
        # Appendix A's atan2 of the leg, taken with math.atan2 as guidance.line_of_sight does.
        track['leg_angle'][i, :n] = [math.atan2(e - oe, nn - on) for nn, e, on, oe in
                                     zip(t.north, t.east, t.origin_north, t.origin_east)]
    if structure.integrator == 'exact':
        values.update(_exact_matrices(sims))
    p_max = max(1, max(len(s.sonar.grid.north) for s in sims))
    pn = np.full((len(sims), p_max), np.inf)
    pe = np.full((len(sims), p_max), np.inf)
    for i, s in enumerate(sims):
        pn[i, :len(s.sonar.grid.north)] = s.sonar.grid.north
        pe[i, :len(s.sonar.grid.east)] = s.sonar.grid.east
    if structure.realism is None:
        return Fleet(structure, values, track, legs, pn, pe)
    values.update(_realism_values(sims))
    seeds = np.array([s.scenario.seed for s in sims], dtype=np.int64)
    ts = np.zeros((len(sims), p_max))
    for i, s in enumerate(sims):
        if s.sonar.target_strength is not None:
            ts[i, :len(s.sonar.target_strength)] = s.sonar.target_strength
    return Fleet(structure, values, track, legs, pn, pe, seeds, ts)


def _realism_values(sims: Sequence[Simulation]) -> dict[str, FloatArray]:
    """The realistic sonar's per-run numbers, ``realism_<field>`` of
    :class:`remus_sonar.batch_realism.BatchRealism`."""
    rows = [realism_numbers(s.sonar.realism, s.sonar.max_range, s.sonar.half_fov) for s in sims]
    return {f'realism_{k}': np.array([r[k] for r in rows], dtype=np.float64)
            for k in BatchRealism._fields}


def _exact_matrices(sims: Sequence[Simulation]) -> dict[str, FloatArray]:
    """The exact stepper's ZOH coefficients per run, from each run's compiled stepper.

    ``full_k``/``half_k`` (k = 0..11): Phi row-major then Gamma over one substep and half of
    one, :attr:`remus_dynamics.integrators.ExactStepper.matrices`, the numbers it multiplies with.
    """
    matrices = []
    for i, s in enumerate(sims):
        if not isinstance(s.step_dynamics, ExactStepper):
            raise ValueError(f"run {i}: integrator 'exact' but its stepper is "
                             f'{type(s.step_dynamics).__name__}, not an ExactStepper')
        matrices.append(s.step_dynamics.matrices)
    zoh = pack_zoh(matrices)
    out = {f'full_{k}': a for k, a in enumerate(zoh.full)}
    out.update({f'half_{k}': a for k, a in enumerate(zoh.half)})
    return out
