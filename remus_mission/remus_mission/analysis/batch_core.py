"""The batch twin of :func:`remus_mission.runner.run`: many vehicles stepped at once.

Orchestration only: it packs the runs' state into arrays of shape (n_runs,), culls the obstacle
points, steps, drops finished runs and gathers the outputs. Every law is called from its home,
the batch form beside the scalar one, in Appendix A's step order: the sonar window
(:func:`remus_sonar.batch.batch_ping`), :mod:`remus_autopilot.batch`, :mod:`remus_dynamics.batch`
(the exact stepper's own matrices) and :mod:`remus_mission.batch_metrics`.

A run follows ``runner.run`` of the same Simulation to round-off (about 1e-12 m), not bit for
bit: numpy's SIMD atan2/tanh/exp/sin/cos may differ from ``math``'s in the last bit; every other
operation is the same. The clearance is exact (at the vertices) for points within the sonar
reach and sampled at the culls farther away. Culling and its cost: docs/performance.md, "Batch".

With the realistic sonar (``Structure.realism``) the ping is
:func:`remus_sonar.batch.batch_ping_real`, each run drawing with its scenario's seed
(docs/sonar-realism.md, "In the batch core"); without it, the code path is the ideal one.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from remus_autopilot.batch import (BatchAvoidance, BatchController, batch_avoidance_term,
                                   batch_heading_error, batch_line_of_sight, batch_rudder,
                                   batch_waypoint_reached)
from remus_dynamics.batch import BatchState, BatchSteering, BatchZoh, make_batch_stepper
from remus_msgs_py.draws import seed_keys
from remus_sonar.batch import PairContacts, batch_ping, batch_ping_real
from remus_sonar.batch_realism import BatchRealism, PoissonTable, poisson_table
from remus_sonar.latency import DelayLine, delivered, sent, take_runs

from ..batch_metrics import RunningMetrics, accumulate, pair_contacts, sample_clearance
from ..runner import COLUMNS
from .fleet import Fleet, Structure

__all__ = ['BatchResult', 'simulate_fleet']

FloatArray = npt.NDArray[np.float64]
_Arrays = dict[str, npt.NDArray[Any]]
"""Per-run arrays by name, shape (n,): float, int (``j``, ``ids``) or bool (``running``)."""
_LEG = (('wn', 'north'), ('we', 'east'), ('on', 'origin_north'), ('oe', 'origin_east'),
        ('length', 'length'), ('psi_track', 'psi_track'), ('leg_angle', 'leg_angle'),
        ('wr', 'watch_radius'))
"""Per-run current-leg arrays in ``x`` and the :class:`Fleet` track key each comes from."""
_STATE = BatchState._fields
_LAG = tuple(f'lag_{k}' for k in _STATE)


@dataclass(frozen=True)
class BatchResult:
    """Outcome of each run of a fleet, arrays of shape (n,) in fleet order.

    ``mission_time`` [s] is NaN for a run that did not complete; ``duration`` [s] is the time of
    the last logged row; ``steps`` the number of logged rows; ``clearance`` [m] the vertex
    clearance to the nearest obstacle point (inf without obstacles); ``psi_oa_max`` [rad]; the
    reversals as :mod:`remus_mission.metrics` counts them, plain and with its deadband.
    ``logs`` holds, when asked for, each run's log with :data:`~remus_mission.runner.COLUMNS`.
    """

    completed: npt.NDArray[np.bool_]
    collision: npt.NDArray[np.bool_]
    mission_time: FloatArray
    duration: FloatArray
    steps: npt.NDArray[np.int64]
    waypoints_reached: npt.NDArray[np.int64]
    path_length: FloatArray
    clearance: FloatArray
    rudder_reversals: npt.NDArray[np.int64]
    rudder_reversals_deadband: npt.NDArray[np.int64]
    saturated_fraction: FloatArray
    psi_oa_max: FloatArray
    psi_oa_active_fraction: FloatArray
    logs: tuple[FloatArray, ...] | None = None


class _Laws(NamedTuple):
    """The per-run law parameters, as each batch law takes them (rebuilt after a compaction)."""

    steering: BatchSteering
    controller: BatchController
    avoidance: BatchAvoidance
    zoh: BatchZoh | None
    realism: BatchRealism | None
    clutter: PoissonTable | None


def _laws(st: Structure, p: dict[str, FloatArray]) -> _Laws:
    zoh = (BatchZoh(tuple(p[f'full_{k}'] for k in range(12)),
                    tuple(p[f'half_{k}'] for k in range(12)))
           if st.integrator == 'exact' else None)
    realism = (BatchRealism(*(p[f'realism_{k}'] for k in BatchRealism._fields))
               if st.realism is not None else None)
    clutter = (poisson_table(p['realism_clutter_rate'])
               if st.realism is not None and st.realism.clutter else None)
    return _Laws(BatchSteering(*(p[k] for k in BatchSteering._fields)),
                 BatchController(*(p[k] for k in BatchController._fields)),
                 BatchAvoidance(*(p[k] for k in BatchAvoidance._fields)), zoh, realism, clutter)


def simulate_fleet(fleet: Fleet, *, margin: float = 5.0, record: bool = False,
                   compact_below: float = 0.75) -> BatchResult:
    """Run every vehicle of ``fleet`` to its last waypoint or the duration.

    ``margin`` [m] is the cull slack (speed only, never the result); ``record`` keeps each run's
    full log (memory grows with n x steps: for tests and small fleets); finished runs are
    dropped once fewer than ``compact_below`` of the arrays are still running.
    """
    st = fleet.structure
    p = {k: v.copy() for k, v in fleet.values.items()}
    n = len(fleet)
    out = _Outputs(n)
    x = _initial(fleet, p)
    met = RunningMetrics.start(n)
    laws = _laws(st, p)
    tracks = {k: v.copy() for k, v in fleet.track.items()}
    legs = fleet.legs.copy()
    pts_n, pts_e = fleet.points_north.copy(), fleet.points_east.copy()
    stepper = make_batch_stepper(st.integrator, st.dt, substeps=st.substeps)
    pairs: _Pairs | None = None
    next_ping = 0.0
    rows: list[tuple[npt.NDArray[np.intp], FloatArray]] = []
    margin2 = margin * margin
    # the sonar's latency: a ping's avoidance output (a function of its contacts alone) reaches
    # the autopilot latency_steps later, as the runner's DelayLine delivers the contacts
    line = DelayLine(st.latency_steps) if st.latency_steps else None
    for i in range(st.steps + 1):
        t = i * st.dt
        moved2 = (x['north'] - x['cull_north']) ** 2 + (x['east'] - x['cull_east']) ** 2
        if pairs is None or bool(np.any(moved2 > margin2)):
            pairs, met = _cull(x, p, pts_n, pts_e, margin, met)
        dn, de, dist2 = pairs.distances(x)
        met = pair_contacts(met, pairs.run, dn, de, dist2, x['psi'], p['hull_length'],
                            p['hull_diameter'])
        if t >= next_ping:
            seen = (batch_ping(pairs.run, dn, de, dist2, x['psi'], p['reach'], p['half_fov'],
                               p['range_resolution'], p['bearing_resolution'],
                               wrap_bearing=st.wrap_bearing,
                               apply_field_of_view=st.apply_field_of_view,
                               quantise_range=st.quantise_range,
                               quantise_bearing=st.quantise_bearing)
                    if laws.realism is None else _ping_real(st, laws, i, x, p, pairs, dn, de,
                                                            dist2))
            avoid = batch_avoidance_term(
                laws.avoidance, len(x['north']), seen.run, seen.range, seen.bearing,
                inclusive=st.threshold_inclusive,
                appendix_increase_weight=st.appendix_increase_weight)
            if line is None:
                x['psi_oa'], x['in_window'] = avoid
            else:
                line = sent(line, i, avoid)
            next_ping = t + st.ping_period
        if line is not None:
            line, (x['psi_oa'], x['in_window']) = delivered(line, i, (x['psi_oa'], x['in_window']))
        cte, err, rudder, reached = _autopilot(st, x, p, laws)
        running = x['running']
        last = reached & (x['j'] == legs - 1)
        x['complete_now'] = last
        met = accumulate(met, rudder, x['psi_oa'], x['north'], x['east'], x['prev_north'],
                         x['prev_east'], reached, p['saturation_limit'])
        if record:
            block = np.column_stack([np.full(len(rudder), t), x['north'], x['east'], x['psi'],
                                     x['v'], x['r'], rudder, x['psi_oa'], x['j'], cte, err,
                                     x['in_window']])
            rows.append((x['ids'][running], block[running]))
        done = running & (last | (i == st.steps))
        if np.any(done):
            out.finish(x, met, np.flatnonzero(done), t, i + 1)
            running = x['running'] = running & ~done
            if not np.any(running):
                break
        if i == st.steps:
            break
        advance = reached & ~last & running
        if np.any(advance):
            _next_leg(x, tracks, advance)
        x['prev_north'], x['prev_east'] = x['north'], x['east']
        state, lag = stepper(BatchState(*(x[k] for k in _STATE)),
                             BatchState(*(x[k] for k in _LAG)), rudder, laws.steering, laws.zoh)
        x.update(zip(_STATE, state))
        x.update(zip(_LAG, lag))
        alive = int(np.count_nonzero(running))
        if alive < compact_below * len(running):
            keep = np.flatnonzero(running)
            x, p, tracks, legs, pts_n, pts_e = _compact(keep, x, p, tracks, legs, pts_n, pts_e)
            met = met.take(keep)
            laws = _laws(st, p)
            pairs = None
            if line is not None:
                line = take_runs(line, keep)
    return out.result(_assemble(rows, n) if record else None)


def _initial(fleet: Fleet, p: dict[str, FloatArray]) -> _Arrays:
    n = len(fleet)
    tr = fleet.track
    x: _Arrays = {
        'north': p['north0'].copy(), 'east': p['east0'].copy(), 'psi': p['psi0'].copy(),
        'v': p['v0'].copy(), 'r': p['r0'].copy(),
        **{k: np.zeros(n) for k in _LAG},  # Appendix A's lagged derivative starts at zero
        'j': np.zeros(n, dtype=np.intp),
        'psi_oa': np.zeros(n), 'in_window': np.zeros(n),
        'cull_north': np.full(n, np.inf), 'cull_east': np.full(n, np.inf),
        'ids': np.arange(n, dtype=np.intp), 'running': np.ones(n, dtype=bool),
    }
    if fleet.seeds is not None and fleet.target_strength is not None:  # the realistic sonar
        x['seed_key'], x['ts'] = seed_keys(fleet.seeds), fleet.target_strength.copy()
    for name, key in _LEG:
        x[name] = tr[key][:, 0].copy()
    x['leg_n'] = x['wn'] - x['on']
    x['leg_e'] = x['we'] - x['oe']
    x['prev_north'], x['prev_east'] = x['north'], x['east']
    return x


def _next_leg(x: _Arrays, tracks: dict[str, FloatArray],
              advance: npt.NDArray[np.bool_]) -> None:
    """Switch the runs in ``advance`` to their next waypoint (Thesis eq. 45 took effect)."""
    idx = np.flatnonzero(advance)
    j = x['j'][idx] + 1
    x['j'] = x['j'].copy()
    x['j'][idx] = j
    for name, key in _LEG:
        x[name] = x[name].copy()
        x[name][idx] = tracks[key][idx, j]
    x['leg_n'] = x['wn'] - x['on']
    x['leg_e'] = x['we'] - x['oe']


class _Pairs:
    """Candidate (run, point) pairs within cull range, sorted by run then point order."""

    def __init__(self, run: npt.NDArray[np.intp], point: npt.NDArray[np.intp], north: FloatArray,
                 east: FloatArray) -> None:
        self.run = run
        self.point = point
        self.north = north
        self.east = east

    def distances(self, x: _Arrays) -> tuple[FloatArray, FloatArray, FloatArray]:
        dn = self.north - x['north'][self.run]
        de = self.east - x['east'][self.run]
        return dn, de, dn * dn + de * de


def _cull(x: _Arrays, p: dict[str, FloatArray], pts_n: FloatArray,
          pts_e: FloatArray, margin: float, met: RunningMetrics
          ) -> tuple[_Pairs, RunningMetrics]:
    """Rebuild the candidate pairs around the current positions; samples the clearance too."""
    dn = pts_n - x['north'][:, None]
    de = pts_e - x['east'][:, None]
    dist2 = dn * dn + de * de
    met = sample_clearance(met, dist2)
    radius = p['reach'] + margin
    hit_run, hit_point = np.nonzero(dist2 <= (radius * radius)[:, None])
    x['cull_north'], x['cull_east'] = x['north'].copy(), x['east'].copy()
    return (_Pairs(hit_run.astype(np.intp), hit_point.astype(np.intp), pts_n[hit_run, hit_point],
                   pts_e[hit_run, hit_point]), met)


def _ping_real(st: Structure, laws: _Laws, i: int, x: _Arrays, p: dict[str, FloatArray],
               pairs: _Pairs, dn: FloatArray, de: FloatArray, dist2: FloatArray) -> PairContacts:
    """The realistic sonar's ping at step ``i`` (:func:`remus_sonar.batch.batch_ping_real`),
    each run drawing with its own seed, as ``runner.run`` calls ``ping_real``. The reach is the
    runner's (widened by the noise's reach), and the cull spans reach + margin. Clutter beyond
    the reach is dropped where a zero-weight contact cannot enter the avoidance window (it is
    beyond the law's relevance range: the runner's own argument for its reach), and kept
    where it can."""
    assert st.realism is not None and laws.realism is not None
    return batch_ping_real(st.realism, laws.realism, x['seed_key'], i, pairs.run, pairs.point,
                           dn, de, dist2, x['psi'], p['reach'], x['ts'], p['range_resolution'],
                           p['bearing_resolution'], wrap_bearing=st.wrap_bearing,
                           apply_field_of_view=st.apply_field_of_view,
                           quantise_range=st.quantise_range, quantise_bearing=st.quantise_bearing,
                           clutter=laws.clutter, clutter_reach=_clutter_reach(st, p))


def _clutter_reach(st: Structure, p: dict[str, FloatArray]) -> FloatArray:
    """Per run: the reach where a contact of zero weight stays out of the window, else inf."""
    thr = p['threshold']
    ignored = thr > 0.0 if st.threshold_inclusive else thr >= 0.0
    out: FloatArray = np.where(ignored, p['reach'], np.inf)
    return out


def _autopilot(st: Structure, x: _Arrays, p: dict[str, FloatArray], laws: _Laws
               ) -> tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """autopilot.step for every run: cte, heading error, rudder and the switch test
    (Thesis eq. 45)."""
    look_ahead = p['look_ahead']
    to_go, distance, cte = batch_line_of_sight(
        x['north'], x['east'], x['wn'], x['we'], x['leg_n'], x['leg_e'], x['length'],
        x['leg_angle'], cross_track=st.cross_track)
    err = batch_heading_error(x['psi_track'], x['psi'], cte, look_ahead, x['psi_oa'],
                              wrap=st.heading_wrap)
    rudder = batch_rudder(laws.controller, x['r'], err)
    reached = batch_waypoint_reached(distance, to_go, x['wr'], look_ahead)
    return cte, err, rudder, reached


def _compact(keep: npt.NDArray[np.intp], x: _Arrays, p: dict[str, FloatArray],
             tracks: dict[str, FloatArray], legs: npt.NDArray[np.intp], pts_n: FloatArray,
             pts_e: FloatArray) -> tuple:
    """Drop the finished runs from every per-run array."""
    return ({k: v[keep] for k, v in x.items()}, {k: v[keep] for k, v in p.items()},
            {k: v[keep] for k, v in tracks.items()}, legs[keep], pts_n[keep], pts_e[keep])


class _Outputs:
    """Per-run results, filled in as runs finish."""

    def __init__(self, n: int) -> None:
        self.completed = np.zeros(n, dtype=bool)
        self.collision = np.zeros(n, dtype=bool)
        self.mission_time = np.full(n, np.nan)
        self.duration = np.zeros(n)
        self.steps = np.zeros(n, dtype=np.int64)
        self.reached = np.zeros(n, dtype=np.int64)
        self.path = np.zeros(n)
        self.clear2 = np.full(n, np.inf)
        self.rev = np.zeros(n, dtype=np.int64)
        self.rev_db = np.zeros(n, dtype=np.int64)
        self.sat = np.zeros(n)
        self.psi_oa = np.zeros(n)
        self.active = np.zeros(n)

    def finish(self, x: _Arrays, met: RunningMetrics, idx: npt.NDArray[np.intp],
               t: float, rows: int) -> None:
        """Store the results of the runs at positions ``idx``, finished at row ``rows - 1``."""
        ids = x['ids'][idx]
        last = x['complete_now'][idx]
        self.completed[ids] = last
        self.collision[ids] = met.collision[idx]
        self.mission_time[ids] = np.where(last, t, np.nan)
        self.duration[ids] = t
        self.steps[ids] = rows
        self.reached[ids] = met.reached[idx]
        self.path[ids] = met.path[idx]
        self.clear2[ids] = met.clear2[idx]
        self.rev[ids] = met.reversals[idx]
        self.rev_db[ids] = met.reversals_db[idx]
        self.sat[ids] = met.saturated[idx] / rows
        self.psi_oa[ids] = met.psi_oa_max[idx]
        self.active[ids] = met.active[idx] / rows

    def result(self, logs: tuple[FloatArray, ...] | None) -> BatchResult:
        return BatchResult(self.completed, self.collision, self.mission_time, self.duration,
                           self.steps, self.reached, self.path, np.sqrt(self.clear2), self.rev,
                           self.rev_db, self.sat, self.psi_oa, self.active, logs)


def _assemble(rows: list[tuple[npt.NDArray[np.intp], FloatArray]], n: int,
              width: int = len(COLUMNS)) -> tuple[FloatArray, ...]:
    """Per-run logs of ``width`` columns from the per-step blocks recorded for the running runs
    (the 3-D core's too: :mod:`.batch_core3d`)."""
    ids = np.concatenate([r[0] for r in rows])
    data = np.vstack([r[1] for r in rows])
    order = np.argsort(ids, kind='stable')
    ids, data = ids[order], data[order]
    bounds = np.searchsorted(ids, np.arange(n + 1))
    return tuple(data[bounds[k]:bounds[k + 1]].reshape(-1, width) for k in range(n))
