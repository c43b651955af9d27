"""The batch twin of :func:`remus_mission.runner.run`: many vehicles stepped at once.

Every law is the scalar core's, applied to arrays of shape (n_runs,) in the same operation
order, so a run here follows the same trajectory as ``runner.run`` of the same Simulation:

* sonar window (Chapter IV.B) as :func:`remus_sonar.sonar.ping`: range mask first, then the
  bearing, the wrap, the field of view and the quantisation, only for points in range;
* avoidance (Thesis eq. 46-50) with array twins of the scalar weights
  :func:`~remus_autopilot.avoidance.range_weight` and
  :func:`~remus_autopilot.avoidance.bearing_weight` (same operation order; a test holds them
  to the scalar ones); the per-run sum is a sequential ``bincount``, the same order as the
  scalar loop's running sum;
* guidance (Thesis eq. 42-45), the sliding-mode law (eq. 40-41) and both modes' switches;
* the integrators ``exact`` (ZOH matrices read from the compiled scalar stepper),
  ``appendix`` (lagged Euler), ``euler`` and ``rk4`` of remus_dynamics.

The scalar guidance, controller and avoidance call ``math.atan2``, ``math.tanh`` and
``math.exp``; numpy's SIMD versions of these may differ in the last bit, so trajectories agree to round-off (about 1e-12 m),
not bit for bit. Everything else is the same IEEE operation sequence.

Cost. Obstacle points are culled per run to a candidate list of (run, point) pairs within
``reach + margin`` of where the run was at the last cull, and re-culled as soon as any run has
moved ``margin`` from there, so the per-step sonar work is proportional to the nearby points
only. Finished runs are dropped from the arrays once a quarter of them are done.

Per-run outcome metrics (:class:`BatchResult`) follow :mod:`remus_mission.metrics` except the
clearance, which is taken at the logged states (vertices), not along the segments between them:
it is lower by at most (step length)^2 / (8 d) at clearance d (about 1 mm at 1 m). It is exact
for points within the sonar reach; farther away it is sampled at the culls.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
import numpy.typing as npt


from ..metrics import RUDDER_DEADBAND
from ..runner import COLUMNS
from .fleet import Fleet, Structure

__all__ = ['BatchResult', 'bearing_weights', 'range_weights', 'simulate_fleet']

FloatArray = npt.NDArray[np.float64]
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class BatchResult:
    """Outcome of each run of a fleet, arrays of shape (n,) in fleet order.

    ``mission_time`` [s] is NaN for a run that did not complete; ``duration`` [s] is the time of
    the last logged row; ``steps`` the number of logged rows; ``clearance`` [m] the vertex
    clearance to the nearest obstacle point (inf without obstacles); ``psi_oa_max`` [rad]; the reversals as :mod:`remus_mission.metrics` counts them,
    plain and with its deadband.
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
    tracks = {k: v.copy() for k, v in fleet.track.items()}
    legs = fleet.legs.copy()
    pts_n, pts_e = fleet.points_north.copy(), fleet.points_east.copy()
    deriv = _integrator(st)
    pairs: _Pairs | None = None
    next_ping = 0.0
    rows: list[tuple[npt.NDArray[np.intp], FloatArray]] = []
    margin2 = margin * margin
    for i in range(st.steps + 1):
        t = i * st.dt
        moved2 = (x['north'] - x['cull_north']) ** 2 + (x['east'] - x['cull_east']) ** 2
        if pairs is None or bool(np.any(moved2 > margin2)):
            pairs = _cull(x, p, pts_n, pts_e, margin)
        dn, de, dist2 = pairs.distances(x)
        _track_clearance(x, p, pairs, dn, de, dist2)
        if t >= next_ping:
            x['psi_oa'], x['in_window'] = _avoidance(st, x, p, pairs, dn, de, dist2)
            next_ping = t + st.ping_period
        cte, err, rudder, reached = _autopilot(st, x, p)
        running = x['running']
        last = reached & (x['j'] == legs - 1)
        x['complete_now'] = last
        _accumulate(x, p, rudder, reached)
        if record:
            block = np.column_stack([np.full(len(rudder), t), x['north'], x['east'], x['psi'],
                                     x['v'], x['r'], rudder, x['psi_oa'], x['j'], cte, err,
                                     x['in_window']])
            rows.append((x['ids'][running], block[running]))
        done = running & (last | (i == st.steps))
        if np.any(done):
            out.finish(x, np.flatnonzero(done), t, i + 1)
            running = x['running'] = running & ~done
            if not np.any(running):
                break
        if i == st.steps:
            break
        advance = reached & ~last & running
        if np.any(advance):
            _next_leg(x, tracks, advance)
        x['prev_north'], x['prev_east'] = x['north'], x['east']
        deriv(x, p, rudder, st.dt)
        alive = int(np.count_nonzero(running))
        if alive < compact_below * len(running):
            keep = np.flatnonzero(running)
            x, p, tracks, legs, pts_n, pts_e = _compact(keep, x, p, tracks, legs, pts_n, pts_e)
            pairs = None
    return out.result(_assemble(rows, n) if record else None)


def _initial(fleet: Fleet, p: dict[str, FloatArray]) -> dict[str, FloatArray]:
    n = len(fleet)
    tr = fleet.track
    x: dict[str, FloatArray] = {
        'north': p['north0'].copy(), 'east': p['east0'].copy(), 'psi': p['psi0'].copy(),
        'v': p['v0'].copy(), 'r': p['r0'].copy(),
        'lag_psi': np.zeros(n), 'lag_v': np.zeros(n), 'lag_r': np.zeros(n),
        'j': np.zeros(n, dtype=np.intp),
        'psi_oa': np.zeros(n), 'in_window': np.zeros(n),
        'cull_north': np.full(n, np.inf), 'cull_east': np.full(n, np.inf),
        'last_rev': np.zeros(n), 'acc_rev': np.zeros(n, dtype=np.int64),
        'last_rev_db': np.zeros(n), 'acc_rev_db': np.zeros(n, dtype=np.int64),
        'acc_sat': np.zeros(n, dtype=np.int64), 'acc_active': np.zeros(n, dtype=np.int64),
        'acc_path': np.zeros(n), 'acc_psi_oa': np.zeros(n), 'acc_clear2': np.full(n, np.inf),
        'acc_reached': np.zeros(n, dtype=np.int64), 'acc_collision': np.zeros(n, dtype=bool),
        'ids': np.arange(n, dtype=np.intp), 'running': np.ones(n, dtype=bool),
    }
    for name, key in (('wn', 'north'), ('we', 'east'), ('on', 'origin_north'),
                      ('oe', 'origin_east'), ('length', 'length'), ('psi_track', 'psi_track'),
                      ('leg_angle', 'leg_angle'), ('wr', 'watch_radius')):
        x[name] = tr[key][:, 0].copy()
    x['leg_n'] = x['wn'] - x['on']
    x['leg_e'] = x['we'] - x['oe']
    x['prev_north'], x['prev_east'] = x['north'], x['east']
    return x


def _next_leg(x: dict[str, FloatArray], tracks: dict[str, FloatArray],
              advance: npt.NDArray[np.bool_]) -> None:
    """Switch the runs in ``advance`` to their next waypoint (Thesis eq. 45 took effect)."""
    idx = np.flatnonzero(advance)
    j = x['j'][idx] + 1
    x['j'] = x['j'].copy()
    x['j'][idx] = j
    for name, key in (('wn', 'north'), ('we', 'east'), ('on', 'origin_north'),
                      ('oe', 'origin_east'), ('length', 'length'), ('psi_track', 'psi_track'),
                      ('leg_angle', 'leg_angle'), ('wr', 'watch_radius')):
        x[name] = x[name].copy()
        x[name][idx] = tracks[key][idx, j]
    x['leg_n'] = x['wn'] - x['on']
    x['leg_e'] = x['we'] - x['oe']


class _Pairs:
    """Candidate (run, point) pairs within cull range, sorted by run then point order."""

    def __init__(self, run: npt.NDArray[np.intp], north: FloatArray, east: FloatArray) -> None:
        self.run = run
        self.north = north
        self.east = east

    def distances(self, x: dict[str, FloatArray]) -> tuple[FloatArray, FloatArray, FloatArray]:
        dn = self.north - x['north'][self.run]
        de = self.east - x['east'][self.run]
        return dn, de, dn * dn + de * de


def _cull(x: dict[str, FloatArray], p: dict[str, FloatArray], pts_n: FloatArray,
          pts_e: FloatArray, margin: float) -> _Pairs:
    """Rebuild the candidate pairs around the current positions; samples the clearance too."""
    dn = pts_n - x['north'][:, None]
    de = pts_e - x['east'][:, None]
    dist2 = dn * dn + de * de
    x['acc_clear2'] = np.minimum(x['acc_clear2'], dist2.min(axis=1))
    radius = p['reach'] + margin
    hit_run, hit_point = np.nonzero(dist2 <= (radius * radius)[:, None])
    x['cull_north'], x['cull_east'] = x['north'].copy(), x['east'].copy()
    return _Pairs(hit_run.astype(np.intp), pts_n[hit_run, hit_point], pts_e[hit_run, hit_point])


def _track_clearance(x: dict[str, FloatArray], p: dict[str, FloatArray], pairs: _Pairs,
                     dn: FloatArray, de: FloatArray, dist2: FloatArray) -> None:
    """Vertex clearance and the hull-rectangle collision test (as metrics.collides)."""
    if dist2.size == 0:
        return
    np.minimum.at(x['acc_clear2'], pairs.run, dist2)
    half_l = 0.5 * p['hull_length'][pairs.run]
    half_d = 0.5 * p['hull_diameter'][pairs.run]
    near = np.flatnonzero(dist2 <= half_l * half_l + half_d * half_d)
    if near.size == 0:
        return
    run = pairs.run[near]
    c, s = np.cos(x['psi'][run]), np.sin(x['psi'][run])
    along = dn[near] * c + de[near] * s
    across = -dn[near] * s + de[near] * c
    inside = (np.abs(along) <= p['hull_length'][run] / 2) & \
             (np.abs(across) <= p['hull_diameter'][run] / 2)
    if np.any(inside):
        x['acc_collision'] = x['acc_collision'].copy()
        x['acc_collision'][run[inside]] = True


def _avoidance(st: Structure, x: dict[str, FloatArray], p: dict[str, FloatArray],
               pairs: _Pairs, dn: FloatArray, de: FloatArray, dist2: FloatArray
               ) -> tuple[FloatArray, FloatArray]:
    """psi_oa and the window count per run (sonar.ping then avoidance.avoidance_term)."""
    n = len(x['north'])
    reach = p['reach'][pairs.run]
    idx = np.flatnonzero(dist2 <= reach * reach)
    if idx.size == 0:
        return np.zeros(n), np.zeros(n)
    run = pairs.run[idx]
    rng = np.sqrt(dist2[idx])
    brg = np.arctan2(de[idx], dn[idx]) - x['psi'][run]  # Appendix A: atan2(..) - psi
    if st.wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    if st.apply_field_of_view:
        keep = np.abs(brg) <= p['half_fov'][run]
        run, rng, brg = run[keep], rng[keep], brg[keep]
    if st.quantise_range:
        rng = _quantise(rng, p['range_resolution'][run])
    if st.quantise_bearing:
        brg = _quantise(brg, p['bearing_resolution'][run])
    if run.size == 0:
        return np.zeros(n), np.zeros(n)
    w_range = range_weights(rng, p['a'][run], p['b'][run])  # Thesis eq. 47
    w_bearing = bearing_weights(brg * (180.0 / math.pi), p['center_deg'][run],
                               p['shape_deg'][run])  # Thesis eq. 46
    if st.appendix_increase_weight:
        doubled = _appendix_increase_weight(run, rng, brg, p['cluster_distance'][run])
        w_range = np.where(doubled, 2.0 * w_range, w_range)
        w_bearing = np.where(doubled, 2.0 * w_bearing, w_bearing)
    weight = w_range * w_bearing
    thr = p['threshold'][run]
    window = (weight >= thr) if st.threshold_inclusive else (weight > thr)
    window &= p['enabled'][run] != 0.0
    wrun = run[window]
    count = np.bincount(wrun, minlength=n).astype(np.float64)
    signed = np.where(brg[window] > 0.0, -weight[window], weight[window]) * p['max_heading'][wrun]
    total = np.bincount(wrun, weights=signed, minlength=n)  # sequential, as the scalar cumsum
    with np.errstate(invalid='ignore', divide='ignore'):
        psi_oa = np.where(count > 0, total / count, 0.0)  # Thesis eq. 48-50
    return psi_oa, count


def range_weights(rng: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """:func:`remus_autopilot.avoidance.range_weight` over arrays (MATLAB ``zmf``, eq. 47)."""
    mid = (a + b) / 2.0
    span = b - a
    near = 1.0 - 2.0 * ((rng - a) / span) ** 2
    far = 2.0 * ((rng - b) / span) ** 2
    return np.where(rng <= a, 1.0, np.where(rng <= mid, near, np.where(rng < b, far, 0.0)))


def bearing_weights(bearing_deg: FloatArray, center_deg: FloatArray, shape_deg: FloatArray
                    ) -> FloatArray:
    """:func:`remus_autopilot.avoidance.bearing_weight` over arrays (``gaussmf``, eq. 46)."""
    return np.exp(-(bearing_deg - center_deg) ** 2 / (2.0 * shape_deg ** 2))


def _appendix_increase_weight(run: npt.NDArray[np.intp], rng: FloatArray, brg: FloatArray,
                              limit: FloatArray) -> npt.NDArray[np.bool_]:
    """Appendix A's increase-weight flag (avoidance._close_pair, raised for good) per run
    segment (contacts sorted by run)."""
    if rng.size < 2:
        return np.zeros(rng.shape, dtype=bool)
    sep = np.abs(brg[1:] - brg[:-1])
    sq = rng[1:] ** 2 + rng[:-1] ** 2 - 2.0 * rng[1:] * rng[:-1] * np.cos(sep)
    hit = np.concatenate([[False], (sq < limit[1:]) & (run[1:] == run[:-1])])
    counts = np.cumsum(hit)
    first = np.concatenate([[True], run[1:] != run[:-1]])
    start = np.maximum.accumulate(np.where(first, np.arange(rng.size), 0))
    return counts > counts[start]


def _quantise(values: FloatArray, step: FloatArray) -> FloatArray:
    """sonar._quantise with a per-contact step."""
    scaled = values / step
    return np.copysign(np.floor(np.abs(scaled) + 0.5), scaled) * step


def _autopilot(st: Structure, x: dict[str, FloatArray], p: dict[str, FloatArray]
               ) -> tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """autopilot.step for every run: cte, heading error, rudder and the eq. 45 switch test."""
    err_n = x['wn'] - x['north']
    err_e = x['we'] - x['east']
    leg_n, leg_e, length = x['leg_n'], x['leg_e'], x['length']
    to_go = (err_n * leg_n + err_e * leg_e) / length
    distance = np.sqrt(err_n ** 2 + err_e ** 2)
    if st.cross_track == 'appendix':
        dp = x['leg_angle'] - np.arctan2(err_e, err_n)
        dp = np.where(dp > math.pi, dp - 2.0 * math.pi, dp)
        cte = to_go * np.sin(dp)  # Appendix A: s * sin(dp)
    else:
        cte = (err_n * leg_e - err_e * leg_n) / length
    look_ahead = p['look_ahead']
    if st.heading_wrap == 'appendix':
        psi_cont = x['psi']
        while True:
            over = np.abs(psi_cont) > 2.0 * math.pi
            if not np.any(over):
                break
            psi_cont = np.where(over, psi_cont - np.copysign(2.0 * math.pi, psi_cont), psi_cont)
        err = x['psi_track'] - psi_cont - np.arctan2(cte, look_ahead) + x['psi_oa']
        with np.errstate(invalid='ignore', divide='ignore'):
            err = np.where(np.abs(err) > math.pi, err - 2.0 * math.pi * err / np.abs(err), err)
    else:  # Thesis eq. 44, 51, wrapped as frames.wrap_angle does for a float
        raw = x['psi_track'] - x['psi'] - np.arctan2(cte, look_ahead) + x['psi_oa']
        wrapped = np.fmod(raw + math.pi, 2.0 * math.pi)
        wrapped = np.where(wrapped <= 0.0, wrapped + 2.0 * math.pi, wrapped) - math.pi
        err = np.where((raw > -math.pi) & (raw <= math.pi), raw, wrapped)
    sigma = p['s_r'] * (p['r_com'] - x['r']) + p['s_psi'] * err  # Thesis eq. 40
    delta = -p['k_r'] * x['r'] - p['eta'] * np.tanh(sigma / p['phi'])  # Thesis eq. 41
    limit = p['rudder_limit']
    rudder = np.where(np.abs(delta) > limit, np.copysign(limit, delta), delta)
    reached = (distance <= x['wr']) | (to_go < 0.0) | (distance < look_ahead)  # Thesis eq. 45
    return cte, err, rudder, reached


def _accumulate(x: dict[str, FloatArray], p: dict[str, FloatArray], rudder: FloatArray,
                reached: npt.NDArray[np.bool_]) -> None:
    """Per-run metrics of the row just logged (as metrics.compute_metrics counts them)."""
    for key, sign in (('rev', np.sign(rudder)),
                      ('rev_db', np.where(np.abs(rudder) > RUDDER_DEADBAND, np.sign(rudder), 0.0))):
        last = x[f'last_{key}']
        flip = (sign != 0.0) & (last != 0.0) & (sign != last)
        x[f'acc_{key}'] = x[f'acc_{key}'] + flip
        x[f'last_{key}'] = np.where(sign != 0.0, sign, last)
    x['acc_sat'] = x['acc_sat'] + (np.abs(rudder) >= p['saturation_limit'] * (1.0 - 1e-9))
    x['acc_active'] = x['acc_active'] + (x['psi_oa'] != 0.0)
    x['acc_psi_oa'] = np.maximum(x['acc_psi_oa'], np.abs(x['psi_oa']))
    x['acc_path'] = x['acc_path'] + np.hypot(x['north'] - x['prev_north'],
                                             x['east'] - x['prev_east'])
    x['acc_reached'] = x['acc_reached'] + reached


def _kinematics(p: dict[str, FloatArray], psi: FloatArray, v: FloatArray
                ) -> tuple[FloatArray, FloatArray]:
    """model.kinematics (Thesis eq. 17-18), same operation order."""
    c, s = np.cos(psi), np.sin(psi)
    return (p['current_north'] + p['speed'] * c - v * s,
            p['current_east'] + p['speed'] * s + v * c)


def _derivative(x: dict[str, FloatArray], p: dict[str, FloatArray], north: FloatArray,
                east: FloatArray, psi: FloatArray, v: FloatArray, r: FloatArray,
                delta: FloatArray) -> tuple[FloatArray, ...]:
    """model.state_derivative (Thesis eq. 17, 18, 34, 36), same operation order."""
    north_dot, east_dot = _kinematics(p, psi, v)
    return (north_dot, east_dot, r,
            p['a11'] * v + p['a12'] * r + p['b1'] * delta,
            p['a21'] * v + p['a22'] * r + p['b2'] * delta)


Stepper = Callable[[dict[str, FloatArray], dict[str, FloatArray], FloatArray, float], None]


def _integrator(st: Structure) -> Stepper:
    """The batch form of remus_dynamics.integrators.integrator(st.integrator, st.substeps)."""
    keys = ('north', 'east', 'psi', 'v', 'r')
    substeps = st.substeps

    def appendix(x: dict[str, FloatArray], p: dict[str, FloatArray], delta: FloatArray,
                 dt: float) -> None:
        d = _derivative(x, p, *(x[k] for k in keys), delta)
        x['north'] = x['north'] + d[0] * dt
        x['east'] = x['east'] + d[1] * dt
        x['psi'] = x['psi'] + dt * x['lag_psi']
        x['v'] = x['v'] + dt * x['lag_v']
        x['r'] = x['r'] + dt * x['lag_r']
        x['lag_psi'], x['lag_v'], x['lag_r'] = d[2], d[3], d[4]

    def euler(x: dict[str, FloatArray], p: dict[str, FloatArray], delta: FloatArray,
              dt: float) -> None:
        h = dt / substeps
        for _ in range(substeps):
            d = _derivative(x, p, *(x[k] for k in keys), delta)
            x['north'] = x['north'] + d[0] * h
            x['east'] = x['east'] + d[1] * h
            x['psi'] = x['psi'] + h * d[2]
            x['v'] = x['v'] + h * d[3]
            x['r'] = x['r'] + h * d[4]

    def rk4(x: dict[str, FloatArray], p: dict[str, FloatArray], delta: FloatArray,
            dt: float) -> None:
        h = dt / substeps
        for _ in range(substeps):
            s0 = tuple(x[k] for k in keys)
            k1 = _derivative(x, p, *s0, delta)
            k2 = _derivative(x, p, *(xi + 0.5 * h * di for xi, di in zip(s0, k1)), delta)
            k3 = _derivative(x, p, *(xi + 0.5 * h * di for xi, di in zip(s0, k2)), delta)
            k4 = _derivative(x, p, *(xi + h * di for xi, di in zip(s0, k3)), delta)
            for k, xi, a, b, c, d in zip(keys, s0, k1, k2, k3, k4):
                x[k] = xi + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)

    def exact(x: dict[str, FloatArray], p: dict[str, FloatArray], delta: FloatArray,
              dt: float) -> None:
        h = dt / substeps
        full = [p[f'full_{k}'] for k in range(12)]
        half = [p[f'half_{k}'] for k in range(12)]
        north, east, psi, v, r = (x[k] for k in keys)
        for _ in range(substeps):
            v_h, r_h, psi_h = _apply(half, v, r, psi, delta)
            v_1, r_1, psi_1 = _apply(full, v, r, psi, delta)
            n0, e0 = _kinematics(p, psi, v)
            nh, eh = _kinematics(p, psi_h, v_h)
            n1, e1 = _kinematics(p, psi_1, v_1)
            north = north + h / 6.0 * (n0 + 4.0 * nh + n1)
            east = east + h / 6.0 * (e0 + 4.0 * eh + e1)
            v, r, psi = v_1, r_1, psi_1
        x['north'], x['east'], x['psi'], x['v'], x['r'] = north, east, psi, v, r

    steppers = {'appendix': appendix, 'euler': euler, 'rk4': rk4, 'exact': exact}
    if st.integrator not in steppers:
        raise ValueError(f'unknown integrator {st.integrator!r} (expected one of {sorted(steppers)})')
    return steppers[st.integrator]


def _apply(d: list[FloatArray], v: FloatArray, r: FloatArray, psi: FloatArray,
           delta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The exact stepper's x_next = Phi x + Gamma delta for x = [v, r, psi]."""
    return (d[0] * v + d[1] * r + d[2] * psi + d[9] * delta,
            d[3] * v + d[4] * r + d[5] * psi + d[10] * delta,
            d[6] * v + d[7] * r + d[8] * psi + d[11] * delta)


def _compact(keep: npt.NDArray[np.intp], x: dict[str, FloatArray], p: dict[str, FloatArray],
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

    def finish(self, x: dict[str, FloatArray], idx: npt.NDArray[np.intp], t: float,
               rows: int) -> None:
        """Store the results of the runs at positions ``idx``, finished at row ``rows - 1``."""
        ids = x['ids'][idx]
        last = x['complete_now'][idx]
        self.completed[ids] = last
        self.collision[ids] = x['acc_collision'][idx]
        self.mission_time[ids] = np.where(last, t, np.nan)
        self.duration[ids] = t
        self.steps[ids] = rows
        self.reached[ids] = x['acc_reached'][idx]
        self.path[ids] = x['acc_path'][idx]
        self.clear2[ids] = x['acc_clear2'][idx]
        self.rev[ids] = x['acc_rev'][idx]
        self.rev_db[ids] = x['acc_rev_db'][idx]
        self.sat[ids] = x['acc_sat'][idx] / rows
        self.psi_oa[ids] = x['acc_psi_oa'][idx]
        self.active[ids] = x['acc_active'][idx] / rows

    def result(self, logs: tuple[FloatArray, ...] | None) -> BatchResult:
        return BatchResult(self.completed, self.collision, self.mission_time, self.duration,
                           self.steps, self.reached, self.path, np.sqrt(self.clear2), self.rev,
                           self.rev_db, self.sat, self.psi_oa, self.active, logs)


def _assemble(rows: list[tuple[npt.NDArray[np.intp], FloatArray]], n: int
              ) -> tuple[FloatArray, ...]:
    """Per-run logs from the per-step blocks recorded for the running runs."""
    ids = np.concatenate([r[0] for r in rows])
    data = np.vstack([r[1] for r in rows])
    order = np.argsort(ids, kind='stable')
    ids, data = ids[order], data[order]
    bounds = np.searchsorted(ids, np.arange(n + 1))
    return tuple(data[bounds[k]:bounds[k + 1]].reshape(-1, len(COLUMNS)) for k in range(n))
