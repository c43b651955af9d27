"""The batch twin of :func:`remus_mission.runner3d.run3d`: many 3-D vehicles stepped at once.

Orchestration only, as :mod:`.batch_core` is for the planar runner: per-run arrays of shape
(n_runs,), the obstacle points culled per run, finished runs dropped. Every law is called from
its home, the batch form beside the scalar one, in runner3d's step order:

1. the altimeter and the gated 3-D ping (:mod:`remus_sonar.batch_gated3d`);
2. the 3-D autopilot step (:func:`remus_autopilot.autopilot3d.step3d`) from
   :mod:`remus_autopilot.batch`: line of sight, depth command, vertical term on the held
   contacts levelled at the current pitch, over or around, resolve, heading error and rudder
   (with psi_oa dropped when the choice is over, as step3d's second planar step), guard, stern
   plane, speed command;
3. the fins and the plant (:mod:`remus_dynamics.batch_plant3d`: the speed schedule's models from
   each run's own compiled vehicle);
4. the metrics (:mod:`remus_mission.batch_metrics` for the planar ones,
   :mod:`remus_mission.batch_metrics3d` for the 3-D ones).

A run follows ``run3d`` of the same Simulation3D to round-off (numpy's SIMD transcendental
functions may differ from ``math``'s in the last bit), and never depends on its fleet mates.
Work that cannot change a number is skipped: the pairs' offsets are taken once a step for the
hull clearance and the ping (which drops the pairs out of reach first), the vertical term and
the slow-down when off in every run, the depth laws rebuilt only when a leg changes, the speed
schedule only when the surge changes. Cost: docs/performance.md, "3-D batch".
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from remus_autopilot.batch import (BatchAvoidance, BatchController, BatchDepth, BatchVertical,
                                   batch_avoidance_speed, batch_avoidance_term,
                                   batch_depth_command, batch_guard_depth, batch_heading_error,
                                   batch_level_elevation, batch_line_of_sight,
                                   batch_over_or_around, batch_resolve_avoidance, batch_rudder,
                                   batch_stern_plane, batch_vertical_avoidance_term,
                                   batch_waypoint_reached)
from remus_dynamics.batch import BatchState, make_batch_stepper
from remus_dynamics.batch_diving import BatchDivingState, BatchSurge, make_batch_diving_stepper
from remus_dynamics.batch_plant3d import (ScheduleTable, SurgeMemo, batch_advance3d,
                                          batch_fin_angles)
from remus_sonar.batch import PairContacts3D
from remus_sonar.batch_gated3d import batch_gated_ping, batch_seabed_depth

from ..batch_metrics import RunningMetrics, accumulate
from ..batch_metrics3d import (RunningMetrics3D, accumulate3d, body_axis, pair_hull_clearance,
                               sample_clearance3d)
from ..runner3d import COLUMNS3D
from .batch_core import BatchResult, _assemble
from .fleet3d import Fleet3D, Structure3D

__all__ = ['BatchResult3D', 'simulate_fleet3d']

FloatArray = npt.NDArray[np.float64]
_Arrays = dict[str, npt.NDArray[Any]]
_STATE = BatchState._fields
_LAG = tuple(f'lag_{k}' for k in _STATE)
_DIVE = BatchDivingState._fields
_MEMO = tuple(f'surged_{k}' for k in SurgeMemo._fields)
_NO_CONTACTS = PairContacts3D(np.empty(0, dtype=np.intp), np.empty(0), np.empty(0), np.empty(0),
                              np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp))


@dataclass(frozen=True)
class BatchResult3D:
    """Outcome of each 3-D run, arrays of shape (n,) in fleet order.

    ``planar`` as :class:`~.batch_core.BatchResult`, its ``clearance`` [m] the hull's 3-D
    clearance (:mod:`remus_mission.metrics3d`) and ``collision`` the 3-D one (a point in the
    hull or the hull below the seabed); per leg (n, legs) the depth error's max |e| and RMS [m]
    (NaN: leg never active); the minimum altitude [m] and its time (NaN: never known); the
    seabed clearance [m] (NaN: no seabed); max |pitch| [rad] and its time; the depth range [m];
    stern-plane reversals (deadband) and time at its limit [s]; time over / around / guarded [s].
    """

    planar: BatchResult
    depth_error_max: FloatArray
    depth_error_rms: FloatArray
    min_altitude: FloatArray
    min_altitude_time: FloatArray
    seabed_clearance: FloatArray
    max_pitch: FloatArray
    max_pitch_time: FloatArray
    min_depth: FloatArray
    max_depth: FloatArray
    stern_plane_reversals: npt.NDArray[np.int64]
    stern_plane_reversals_deadband: npt.NDArray[np.int64]
    stern_plane_saturated_time: FloatArray
    over_time: FloatArray
    around_time: FloatArray
    guarded_time: FloatArray


def _laws(p: dict[str, FloatArray]) -> tuple[BatchController, BatchAvoidance, BatchVertical, BatchSurge]:
    return (BatchController(*(p[k] for k in BatchController._fields)),
            BatchAvoidance(*(p[k] for k in BatchAvoidance._fields)),
            BatchVertical(*(p['v_' + k] for k in BatchVertical._fields)),
            BatchSurge(p['surge_c'], p['surge_mass']))


def simulate_fleet3d(fleet: Fleet3D, *, margin: float = 5.0, record: bool = False,
                     compact_below: float = 0.75) -> BatchResult3D:
    """Run every vehicle of ``fleet`` to its last waypoint or the duration.

    ``margin`` [m] is the cull slack (speed only, never the result); ``record`` keeps each run's
    full log with :data:`~remus_mission.runner3d.COLUMNS3D` in ``planar.logs`` (memory grows
    with n x steps); finished runs are dropped once fewer than ``compact_below`` are running.
    """
    st = fleet.structure
    n = len(fleet)
    p = {k: v.copy() for k, v in fleet.values.items()}
    tracks = {k: v.copy() for k, v in fleet.track.items()}
    legs = fleet.legs.copy()
    last_leg = legs - 1
    pts = _points(fleet)
    x = _initial(fleet, p, tracks)
    met = RunningMetrics.start(n)
    met3 = RunningMetrics3D.start(n, int(legs.max()))
    controller, avoidance, vertical, surge = _laws(p)
    flags = _Flags.of(p)
    leg_laws = _LegLaws.of(x)
    table = ScheduleTable(fleet.vehicles, fleet.vehicle, st.integrator)
    schedule = table.schedule()
    steer = make_batch_stepper(st.integrator, st.dt, substeps=st.substeps)
    dive = make_batch_diving_stepper('euler' if st.integrator == 'appendix' else st.integrator,
                                     st.dt, substeps=st.substeps)
    sonar, open_water, seabed, reach = fleet.sonar, fleet.open_water, fleet.sonar.seabed, st.reach
    out = _Outputs(n, int(legs.max()), st.dt, seabed is not None)
    pairs: _Pairs | None = None
    held = _NO_CONTACTS
    u_scheduled: FloatArray | None = None  # the surge array the schedule was last updated with
    kinematics: tuple[FloatArray, FloatArray] | None = None  # exact steering's, end of last step
    next_ping = 0.0
    rows: list[tuple[npt.NDArray[np.intp], FloatArray]] = []
    margin2 = margin * margin
    for i in range(st.steps + 1):
        t = i * st.dt
        north, east, z = x['north'], x['east'], x['z']
        moved2 = (north - x['cull_north']) ** 2 + (east - x['cull_east']) ** 2
        if pairs is None or (moved2 > margin2).any():
            pairs, met3 = _cull(x, pts, reach + margin, met3)
        run = pairs.run
        dn, de, dd, dist2 = pairs.offsets(north, east, z)
        axis = body_axis(x['psi'], x['theta'])
        met3 = pair_hull_clearance(met3, run, dn, de, dd, axis, p['hull_length'],
                                   p['hull_diameter'], dist2=dist2, hull_reach=flags.hull_reach)
        floor = batch_seabed_depth(seabed, north, east)
        altitude = floor - z  # NaN: unknown
        if t >= next_ping:
            held = batch_gated_ping(sonar, open_water, reach, north, east, z, x['psi'],
                                    x['theta'], (run, pairs.point), dist2=dist2)
            seen = _obstacle_contacts(held)
            x['psi_oa_raw'], x['in_window_raw'] = batch_avoidance_term(
                avoidance, len(north), seen.run, seen.range, seen.bearing,
                inclusive=st.threshold_inclusive,
                appendix_increase_weight=st.appendix_increase_weight)
            next_ping = t + st.sonar.ping_period
        step = _autopilot3d(st, x, p, controller, vertical, leg_laws, flags, held, altitude)
        rudder, stern, reached = step['rudder'], step['stern_plane'], step['reached']
        rudder_applied, stern_applied = batch_fin_angles(st.fins, st.dt, x['rudder_applied'],
                                                         x['stern_applied'], rudder, stern)
        running = x['running']
        last = reached & (x['j'] == last_leg)
        x['complete_now'] = last
        met = accumulate(met, rudder, step['psi_oa'], north, east, x['prev_north'],
                         x['prev_east'], reached, p['saturation_limit'])
        met3 = accumulate3d(met3, t, north, east, z, axis, altitude, x['theta'], stern, x['j'],
                            step['depth_command'], step['decision'], step['guarded'],
                            p['stern_limit'], p['hull_length'], p['hull_diameter'], seabed)
        if record:
            block = np.column_stack([
                np.full(len(north), t), north, east, x['psi'], x['v'], x['r'], rudder,
                step['psi_oa'], x['j'], step['cte'], step['heading_error'], step['in_window'],
                z, x['theta'], x['w'], x['q'], x['u'], altitude, floor, step['depth_command'],
                step['z_oa'], stern, stern_applied, rudder_applied, step['speed_command'],
                step['decision'], step['guarded'], step['sigma']])
            rows.append((x['ids'][running], block[running]))
        done = running if i == st.steps else running & last
        shrink = False
        if done.any():
            out.finish(x, met, met3, done.nonzero()[0], t, i + 1)
            running = x['running'] = running & ~done
            alive = np.count_nonzero(running)
            if alive == 0:
                break
            shrink = bool(alive < compact_below * len(running))
        if i == st.steps:
            break
        advance = reached & ~last & running
        if advance.any():
            _next_leg(x, tracks, advance)
            leg_laws = _LegLaws.of(x)
        x['decision'], x['z_prev'] = step['decision'], step['z_command']
        x['prev_north'], x['prev_east'] = north, east
        if x['u'] is not u_scheduled:  # the surge step hands back its last array when it holds
            u_scheduled = x['u']
            if table.update(u_scheduled):
                schedule = table.schedule()
        state, lag, xd, x['u'], memo, kinematics = batch_advance3d(
            steer, dive, st.dt, BatchState(*(x[k] for k in _STATE)),
            BatchState(*(x[k] for k in _LAG)), BatchDivingState(*(x[k] for k in _DIVE)),
            x['u'], rudder_applied, stern_applied, step['speed_command'], schedule, surge,
            substeps=st.substeps, start_speed=x['kinematics_speed'],
            memo=SurgeMemo(*(x[k] for k in _MEMO)), kinematics=kinematics)
        x.update(zip(_MEMO, memo))
        x['kinematics_speed'] = schedule.steering.speed
        x.update(zip(_STATE, state))
        x.update(zip(_LAG, lag))
        x.update(zip(_DIVE, xd))
        x['rudder_applied'], x['stern_applied'] = rudder_applied, stern_applied
        if shrink:
            keep = running.nonzero()[0]
            x = {k: v[keep] for k, v in x.items()}
            p = {k: v[keep] for k, v in p.items()}
            tracks = {k: v[keep] for k, v in tracks.items()}
            legs, pts = legs[keep], {k: v[keep] for k, v in pts.items()}
            last_leg = legs - 1
            met, met3, table = met.take(keep), met3.take(keep), table.take(keep)
            schedule = table.schedule()
            controller, avoidance, vertical, surge = _laws(p)
            flags = _Flags.of(p)
            leg_laws = _LegLaws.of(x)
            held = _keep_contacts(held, keep, len(running))
            kinematics = None if kinematics is None else (kinematics[0][keep], kinematics[1][keep])
            pairs = None
    return out.result(_assemble(rows, n, len(COLUMNS3D)) if record else None)


def _autopilot3d(st: Structure3D, x: _Arrays, p: dict[str, FloatArray], controller: BatchController,
                 vertical: BatchVertical, legs: '_LegLaws', flags: '_Flags', held: PairContacts3D,
                 altitude: FloatArray) -> dict[str, npt.NDArray[Any]]:
    """step3d for every run (module docstring, item 2), from the held contacts of the last ping;
    ``legs`` the current legs' depth laws."""
    z, theta = x['z'], x['theta']
    to_go, distance, cte = batch_line_of_sight(
        x['north'], x['east'], x['wn'], x['we'], x['leg_n'], x['leg_e'], x['length'],
        x['leg_angle'], cross_track=st.cross_track)
    reached = batch_waypoint_reached(distance, to_go, x['wr'], p['look_ahead'])
    z_cmd = (x['depth'] if legs.depth_mode  # every leg holds a depth: that depth is z_com
             else batch_depth_command(z, altitude, x['depth'], x['altitude'], x['z_prev']))
    depth = legs.depth
    if flags.vertical:
        elevation = batch_level_elevation(held.elevation, held.bearing, theta[held.run])
        z_oa, count, z_top, shortfall = batch_vertical_avoidance_term(
            vertical, len(z), held.run, held.range, held.bearing, elevation, z, altitude,
            inclusive=st.vertical_inclusive)
        decision = batch_over_or_around(vertical, count, z_top, shortfall, x['decision'])
        psi_oa, z_oa = batch_resolve_avoidance(vertical, decision, x['psi_oa_raw'], z_oa, z_top,
                                               z_cmd)
    else:  # the term off in every run: nothing in its window, so no decision (as step3d)
        decision = np.zeros(len(z), dtype=np.intp)
        psi_oa, z_oa = x['psi_oa_raw'], np.zeros(len(z))
    stepped_again = psi_oa != x['psi_oa_raw']  # over dropped a turn: the planar step without contacts
    in_window = np.where(stepped_again, 0.0, x['in_window_raw'])
    err = batch_heading_error(x['psi_track'], x['psi'], cte, p['look_ahead'], psi_oa,
                              wrap=st.heading_wrap)
    rudder = batch_rudder(controller, x['r'], err)
    z_com, guarded = batch_guard_depth(depth, z_cmd + z_oa, z, altitude)
    stern, sigma = batch_stern_plane(depth, x['w'], x['q'], theta, z, z_com)
    speed = (batch_avoidance_speed(x['speed'], psi_oa, z_oa, p['speed_enabled'],
                                   p['slow_fraction'], p['full_psi_oa'], p['full_z_oa'])
             if flags.speed else x['speed'])  # off in every run: the leg's cruise speed
    return {'rudder': rudder, 'psi_oa': psi_oa, 'heading_error': err, 'cte': cte,
            'in_window': in_window, 'reached': reached, 'z_command': z_cmd, 'z_oa': z_oa,
            'depth_command': z_com, 'guarded': guarded, 'stern_plane': stern, 'sigma': sigma,
            'decision': decision, 'speed_command': speed}


_LEG = {'wn': 'north', 'we': 'east', 'on': 'origin_north', 'oe': 'origin_east',
        'length': 'length', 'psi_track': 'psi_track', 'leg_angle': 'leg_angle',
        'wr': 'watch_radius', 'depth': 'depth', 'altitude': 'altitude', 'speed': 'speed',
        **{k: k for k in BatchDepth._fields}}
"""Per-run current-leg arrays in ``x`` and the :class:`Fleet3D` track key each comes from."""


def _initial(fleet: Fleet3D, p: dict[str, FloatArray], tracks: dict[str, FloatArray]) -> _Arrays:
    n = len(fleet)
    u0 = np.array([fleet.vehicles[k].params.speed for k in fleet.vehicle], dtype=np.float64)
    x: _Arrays = {
        'north': p['north0'].copy(), 'east': p['east0'].copy(), 'psi': p['psi0'].copy(),
        'v': p['v0'].copy(), 'r': p['r0'].copy(),
        **{k: np.zeros(n) for k in _LAG},  # Appendix A's lagged derivative starts at zero
        'w': np.zeros(n), 'q': np.zeros(n), 'theta': np.zeros(n), 'z': p['z0'].copy(),
        'u': u0, 'kinematics_speed': u0.copy(),
        **{k: np.full(n, np.nan) for k in _MEMO}, 'rudder_applied': np.zeros(n), 'stern_applied': np.zeros(n),
        'j': np.zeros(n, dtype=np.intp), 'decision': np.zeros(n, dtype=np.intp),
        'z_prev': np.full(n, np.nan), 'psi_oa_raw': np.zeros(n), 'in_window_raw': np.zeros(n),
        'cull_north': np.full(n, np.inf), 'cull_east': np.full(n, np.inf),
        'ids': np.arange(n, dtype=np.intp), 'running': np.ones(n, dtype=bool),
    }
    for name, key in _LEG.items():
        x[name] = tracks[key][:, 0].copy()
    x['leg_n'] = x['wn'] - x['on']
    x['leg_e'] = x['we'] - x['oe']
    x['prev_north'], x['prev_east'] = x['north'], x['east']
    return x


def _next_leg(x: _Arrays, tracks: dict[str, FloatArray], advance: npt.NDArray[np.bool_]) -> None:
    """Switch the runs in ``advance`` to their next waypoint (Thesis eq. 45 took effect)."""
    idx = np.flatnonzero(advance)
    j = x['j'][idx] + 1
    x['j'] = x['j'].copy()
    x['j'][idx] = j
    for name, key in _LEG.items():
        x[name] = x[name].copy()
        x[name][idx] = tracks[key][idx, j]
    x['leg_n'] = x['wn'] - x['on']
    x['leg_e'] = x['we'] - x['oe']


def _points(fleet: Fleet3D) -> dict[str, npt.NDArray[Any]]:
    """Each run's points as rows (n, p_max): NED [m] (``inf`` where padded) and the index into
    the fleet's stacked sonar (-1 where padded)."""
    p_max = max(1, int(fleet.count.max()))
    col = np.arange(p_max, dtype=np.intp)
    valid = col[None, :] < fleet.count[:, None]
    index = np.where(valid, fleet.first[:, None] + col[None, :], -1)
    out: dict[str, npt.NDArray[Any]] = {'index': index}
    for name, values in (('north', fleet.sonar.planar.grid.north),
                         ('east', fleet.sonar.planar.grid.east), ('depth', fleet.sonar.depth)):
        out[name] = (np.where(valid, values[np.where(valid, index, 0)], np.inf) if len(values)
                     else np.full(index.shape, np.inf))
    return out


class _LegLaws(NamedTuple):
    """The current legs' depth laws and whether every run's leg is in depth mode (a finite
    depth command); rebuilt when a run changes leg and after a compaction."""

    depth: BatchDepth
    depth_mode: bool

    @staticmethod
    def of(x: _Arrays) -> '_LegLaws':
        return _LegLaws(BatchDepth(*(x[k] for k in BatchDepth._fields)),
                        not np.isnan(x['depth']).any())


class _Flags(NamedTuple):
    """Per-fleet facts of the per-run parameters, rebuilt with them after a compaction:
    whether any run has vertical avoidance or the avoidance slow-down on, and each run's
    hull reach |(L/2, D/2)| [m]."""

    vertical: bool
    speed: bool
    hull_reach: FloatArray

    @staticmethod
    def of(p: dict[str, FloatArray]) -> '_Flags':
        return _Flags(bool(np.any(p['v_enabled'] != 0.0)), bool(np.any(p['speed_enabled'] != 0.0)),
                      np.hypot(0.5 * p['hull_length'], 0.5 * p['hull_diameter']))


class _Pairs(NamedTuple):
    """The candidate (run, point) pairs of a cull, sorted by run then point, with the points'
    NED coordinates [m] gathered once per cull."""

    run: npt.NDArray[np.intp]
    point: npt.NDArray[np.intp]
    north: FloatArray
    east: FloatArray
    depth: FloatArray

    def offsets(self, north: FloatArray, east: FloatArray, z: FloatArray
                ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Point minus vehicle (north, east, depth) [m] and the squared 3-D distance [m^2], as
        the 3-D ping takes them."""
        dn = self.north - north[self.run]
        de = self.east - east[self.run]
        dd = self.depth - z[self.run]
        return dn, de, dd, (dn * dn + de * de) + dd * dd


def _cull(x: _Arrays, pts: dict[str, npt.NDArray[Any]], radius: float, met3: RunningMetrics3D
          ) -> tuple[_Pairs, RunningMetrics3D]:
    """The (run, point) pairs within horizontal ``radius`` [m] of the current positions, sorted
    by run then point; samples the clearance of every point too."""
    dn = pts['north'] - x['north'][:, None]
    de = pts['east'] - x['east'][:, None]
    hyp2 = dn * dn + de * de
    with np.errstate(invalid='ignore'):
        dd = pts['depth'] - x['z'][:, None]
        met3 = sample_clearance3d(met3, np.where(np.isfinite(hyp2), hyp2 + dd * dd, np.inf))
    hit_run, hit_col = np.nonzero(hyp2 <= radius * radius)
    x['cull_north'], x['cull_east'] = x['north'].copy(), x['east'].copy()
    return (_Pairs(hit_run.astype(np.intp), pts['index'][hit_run, hit_col].astype(np.intp),
                   *(pts[k][hit_run, hit_col] for k in ('north', 'east', 'depth'))), met3)


def _obstacle_contacts(held: PairContacts3D) -> PairContacts3D:
    """The obstacle contacts of a ping (seabed returns dropped)."""
    obstacle = held.point >= 0
    if obstacle.all():
        return held
    return PairContacts3D._make(a[obstacle] for a in held)


def _keep_contacts(held: PairContacts3D, keep: npt.NDArray[np.intp], n: int) -> PairContacts3D:
    """The held contacts of the runs at positions ``keep``, renumbered to their new positions."""
    where = np.full(n, -1, dtype=np.intp)
    where[keep] = np.arange(keep.size, dtype=np.intp)
    run = where[held.run]
    mine = run >= 0
    return PairContacts3D(run[mine], held.range[mine], held.bearing[mine], held.elevation[mine],
                          held.point[mine], held.beam[mine])


class _Outputs:
    """Per-run results, filled in as runs finish."""

    def __init__(self, n: int, legs: int, dt: float, has_seabed: bool) -> None:
        self.n, self.dt, self.has_seabed = n, dt, has_seabed
        self.ints = {k: np.zeros(n, dtype=np.int64) for k in
                     ('steps', 'reached', 'rev', 'rev_db', 's_rev', 's_rev_db')}
        self.floats = {k: np.full(n, np.nan) for k in
                       ('mission_time', 'duration', 'path', 'clear', 'sat', 'psi_oa', 'active',
                        'alt', 'alt_t', 'seabed', 'pitch', 'pitch_t', 'z_min', 'z_max',
                        's_sat', 'over', 'around', 'guarded')}
        self.bools = {k: np.zeros(n, dtype=bool) for k in ('completed', 'collision')}
        self.err_max = np.full((n, legs), np.nan)
        self.err_rms = np.full((n, legs), np.nan)

    def finish(self, x: _Arrays, met: RunningMetrics, m3: RunningMetrics3D,
               idx: npt.NDArray[np.intp], t: float, rows: int) -> None:
        """Store the results of the runs at positions ``idx``, finished at row ``rows - 1``."""
        ids = x['ids'][idx]
        last = x['complete_now'][idx]
        f, i, dt = self.floats, self.ints, self.dt
        seabed = m3.seabed[idx]
        self.bools['completed'][ids] = last
        self.bools['collision'][ids] = (m3.clear[idx] <= 0.0) | (seabed < 0.0)
        f['mission_time'][ids] = np.where(last, t, np.nan)
        f['duration'][ids] = t
        i['steps'][ids] = rows
        i['reached'][ids] = met.reached[idx]
        f['path'][ids] = met.path[idx]
        f['clear'][ids] = m3.clear[idx]
        i['rev'][ids], i['rev_db'][ids] = met.reversals[idx], met.reversals_db[idx]
        f['sat'][ids] = met.saturated[idx] / rows
        f['psi_oa'][ids] = met.psi_oa_max[idx]
        f['active'][ids] = met.active[idx] / rows
        known = np.isfinite(m3.alt_min[idx])
        f['alt'][ids] = np.where(known, m3.alt_min[idx], np.nan)
        f['alt_t'][ids] = m3.alt_time[idx]
        f['seabed'][ids] = seabed if self.has_seabed else np.nan
        f['pitch'][ids], f['pitch_t'][ids] = m3.pitch_max[idx], m3.pitch_time[idx]
        f['z_min'][ids], f['z_max'][ids] = m3.z_min[idx], m3.z_max[idx]
        i['s_rev'][ids], i['s_rev_db'][ids] = m3.reversals[idx], m3.reversals_db[idx]
        f['s_sat'][ids] = m3.stern_saturated[idx] * dt
        f['over'][ids], f['around'][ids] = m3.over[idx] * dt, m3.around[idx] * dt
        f['guarded'][ids] = m3.guarded[idx] * dt
        err_max, err_sq, err_rows = m3.leg_errors(idx)
        seen = err_rows > 0
        legs = self.err_max.shape[1]
        self.err_max[ids] = np.where(seen, err_max[:, :legs], np.nan)
        with np.errstate(invalid='ignore', divide='ignore'):
            self.err_rms[ids] = np.where(seen, np.sqrt(err_sq[:, :legs] / err_rows[:, :legs]),
                                         np.nan)

    def result(self, logs: tuple[FloatArray, ...] | None) -> BatchResult3D:
        f, i, b = self.floats, self.ints, self.bools
        planar = BatchResult(b['completed'], b['collision'], f['mission_time'], f['duration'],
                             i['steps'], i['reached'], f['path'], f['clear'], i['rev'],
                             i['rev_db'], f['sat'], f['psi_oa'], f['active'], logs)
        return BatchResult3D(planar, self.err_max, self.err_rms, f['alt'], f['alt_t'],
                             f['seabed'], f['pitch'], f['pitch_t'], f['z_min'], f['z_max'],
                             i['s_rev'], i['s_rev_db'], f['s_sat'], f['over'], f['around'],
                             f['guarded'])


