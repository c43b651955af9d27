"""The autopilot's laws for many vehicles at once: arrays of shape (n,) or per contact (k,).

Batch twins of :mod:`.guidance` (Thesis eq. 42-45), :mod:`.sliding_mode` (Thesis eq. 40-41),
:mod:`.avoidance` (Thesis eq. 46-50), :mod:`.depth_control` (Healey and Lienard 1993) and
:mod:`.vertical_avoidance`, in the scalar forms' operation order. Where a scalar takes None
(altitude unknown, no previous command), the batch form takes NaN. The scalar forms use
``math.atan2``/``tanh``/``exp`` (several times cheaper than numpy for one value, and the same
bits on every CPU); numpy's SIMD versions may differ in the last bit, so a batch run follows the
scalar one to round-off, not bit for bit.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ['BatchAvoidance', 'BatchController', 'BatchDepth', 'BatchVertical', 'DECISIONS',
           'batch_avoidance_speed', 'batch_avoidance_term', 'batch_depth_command',
           'batch_guard_depth', 'batch_heading_error', 'batch_level_elevation',
           'batch_line_of_sight',
           'batch_over_or_around', 'batch_resolve_avoidance', 'batch_rudder', 'batch_stern_plane',
           'batch_vertical_avoidance_term', 'batch_waypoint_reached', 'bearing_weights',
           'increase_weight_flags', 'range_weights']

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


def batch_line_of_sight(north: FloatArray, east: FloatArray, wp_north: FloatArray,
                        wp_east: FloatArray, leg_north: FloatArray, leg_east: FloatArray,
                        length: FloatArray, leg_angle: FloatArray, *, cross_track: str
                        ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(to_go, distance, cte)`` [m] on each run's leg, as :func:`.guidance.line_of_sight`.

    ``leg_angle`` is ``math.atan2`` of the leg (Appendix A's cross-track), taken once per leg.
    """
    err_n = wp_north - north
    err_e = wp_east - east
    to_go = (err_n * leg_north + err_e * leg_east) / length
    distance = np.sqrt(err_n ** 2 + err_e ** 2)
    if cross_track == 'appendix':
        dp = leg_angle - np.arctan2(err_e, err_n)
        dp = np.where(dp > math.pi, dp - 2.0 * math.pi, dp)
        cte = to_go * np.sin(dp)  # Appendix A: s * sin(dp)
    else:
        cte = (err_n * leg_east - err_e * leg_north) / length
    return to_go, distance, cte


def batch_heading_error(psi_track: FloatArray, psi: FloatArray, cte: FloatArray,
                        look_ahead: FloatArray, psi_oa: FloatArray, *, wrap: str) -> FloatArray:
    """psi_tilde_LOS per run (Thesis eq. 44, 51), as :func:`.guidance.heading_error`.

    ``'principal'`` wraps as ``frames.wrap_angle`` does for a float (fmod), element-wise; not
    as ``frames.wrap_to_pi`` (np.mod), which can differ in the last bit.
    """
    if wrap == 'appendix':
        psi_cont = psi
        while True:
            over = np.abs(psi_cont) > 2.0 * math.pi
            if not np.any(over):
                break
            psi_cont = np.where(over, psi_cont - np.copysign(2.0 * math.pi, psi_cont), psi_cont)
        err = psi_track - psi_cont - np.arctan2(cte, look_ahead) + psi_oa
        with np.errstate(invalid='ignore', divide='ignore'):
            return np.where(np.abs(err) > math.pi, err - 2.0 * math.pi * err / np.abs(err), err)
    raw = psi_track - psi - np.arctan2(cte, look_ahead) + psi_oa
    wrapped = np.fmod(raw + math.pi, 2.0 * math.pi)
    wrapped = np.where(wrapped <= 0.0, wrapped + 2.0 * math.pi, wrapped) - math.pi
    return np.where((raw > -math.pi) & (raw <= math.pi), raw, wrapped)


def batch_waypoint_reached(distance: FloatArray, to_go: FloatArray, watch_radius: FloatArray,
                           look_ahead: FloatArray) -> BoolArray:
    """Thesis eq. 45 per run, as :func:`.guidance.waypoint_reached`."""
    return (distance <= watch_radius) | (to_go < 0.0) | (distance < look_ahead)  # Thesis eq. 45


class BatchController(NamedTuple):
    """The :class:`.sliding_mode.SlidingModeDesign` numbers the law uses, shape (n,) each."""

    k_r: FloatArray
    s_r: FloatArray
    s_psi: FloatArray
    eta: FloatArray
    phi: FloatArray
    rudder_limit: FloatArray
    r_com: FloatArray


def batch_rudder(c: BatchController, r: FloatArray, psi_error: FloatArray) -> FloatArray:
    """Saturated rudder [rad] per run: ``sigma`` then ``rudder`` of the sliding-mode design."""
    sigma = c.s_r * (c.r_com - r) + c.s_psi * psi_error  # Thesis eq. 40
    delta = -c.k_r * r - c.eta * np.tanh(sigma / c.phi)  # Thesis eq. 41
    return np.where(np.abs(delta) > c.rudder_limit, np.copysign(c.rudder_limit, delta), delta)


class BatchAvoidance(NamedTuple):
    """The :class:`.avoidance.Avoidance` numbers per run, shape (n,); ``enabled`` is 0 or 1."""

    enabled: FloatArray
    center_deg: FloatArray
    shape_deg: FloatArray
    a: FloatArray
    b: FloatArray
    threshold: FloatArray
    max_heading: FloatArray
    cluster_distance: FloatArray


def range_weights(rng: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """:func:`.avoidance.range_weight` element-wise (MATLAB ``zmf``, Thesis eq. 47)."""
    mid = (a + b) / 2.0
    span = b - a
    near = 1.0 - 2.0 * ((rng - a) / span) ** 2
    far = 2.0 * ((rng - b) / span) ** 2
    return np.where(rng <= a, 1.0, np.where(rng <= mid, near, np.where(rng < b, far, 0.0)))


def bearing_weights(bearing_deg: FloatArray, center_deg: FloatArray, shape_deg: FloatArray
                    ) -> FloatArray:
    """:func:`.avoidance.bearing_weight` element-wise (``gaussmf``, Thesis eq. 46)."""
    return np.exp(-(bearing_deg - center_deg) ** 2 / (2.0 * shape_deg ** 2))


def increase_weight_flags(run: IntArray, rng: FloatArray, brg: FloatArray, limit: FloatArray
                          ) -> BoolArray:
    """Appendix A's increase-weight flag per contact (``avoidance._close_pair``, raised for
    the rest of the ping); contacts sorted by run, in point order within a run."""
    if rng.size < 2:
        return np.zeros(rng.shape, dtype=bool)
    sep = np.abs(brg[1:] - brg[:-1])
    sq = rng[1:] ** 2 + rng[:-1] ** 2 - 2.0 * rng[1:] * rng[:-1] * np.cos(sep)
    hit = np.concatenate([[False], (sq < limit[1:]) & (run[1:] == run[:-1])])
    counts = np.cumsum(hit)
    first = np.concatenate([[True], run[1:] != run[:-1]])
    start = np.maximum.accumulate(np.where(first, np.arange(rng.size), 0))
    return np.asarray(counts > counts[start])


def batch_avoidance_term(av: BatchAvoidance, n: int, run: IntArray, rng: FloatArray,
                         brg: FloatArray, *, inclusive: bool, appendix_increase_weight: bool
                         ) -> tuple[FloatArray, FloatArray]:
    """``(psi_oa, in_window)`` of n runs, shape (n,), from their contacts (k,) sorted by run.

    As :func:`.avoidance.avoidance_term` run by run; the per-run sum is a sequential
    ``bincount``, the order of the scalar loop's running sum.
    """
    if run.size == 0:
        return np.zeros(n), np.zeros(n)
    w_range = range_weights(rng, av.a[run], av.b[run])  # Thesis eq. 47
    w_bearing = bearing_weights(brg * (180.0 / math.pi), av.center_deg[run],
                                av.shape_deg[run])  # Thesis eq. 46
    if appendix_increase_weight:
        doubled = increase_weight_flags(run, rng, brg, av.cluster_distance[run])
        w_range = np.where(doubled, 2.0 * w_range, w_range)
        w_bearing = np.where(doubled, 2.0 * w_bearing, w_bearing)
    weight = w_range * w_bearing
    thr = av.threshold[run]
    window = (weight >= thr) if inclusive else (weight > thr)
    window &= av.enabled[run] != 0.0
    wrun = run[window]
    count = np.bincount(wrun, minlength=n).astype(np.float64)
    signed = np.where(brg[window] > 0.0, -weight[window], weight[window]) * av.max_heading[wrun]
    total = np.bincount(wrun, weights=signed, minlength=n)  # Thesis eq. 48, summed in order
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(count > 0, total / count, 0.0), count  # Thesis eq. 49-50


class BatchDepth(NamedTuple):
    """The :class:`.depth_control.DepthDesign` numbers the law and the guard use, shape (n,)."""

    k_w: FloatArray
    k_q: FloatArray
    k_theta: FloatArray
    s_w: FloatArray
    s_q: FloatArray
    s_theta: FloatArray
    s_z: FloatArray
    eta: FloatArray
    phi: FloatArray
    delta_s_limit: FloatArray
    error_limit: FloatArray
    min_depth: FloatArray
    min_altitude: FloatArray


def batch_stern_plane(c: BatchDepth, w: FloatArray, q: FloatArray, theta: FloatArray,
                      z: FloatArray, z_command: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(delta_s, sigma)`` per run, as :func:`.depth_control.stern_plane`."""
    e = z_command - z
    e = np.where(np.abs(e) > c.error_limit, np.copysign(c.error_limit, e), e)
    sigma = c.s_w * (0.0 - w) + c.s_q * (0.0 - q) + c.s_theta * (0.0 - theta) + c.s_z * e
    delta = -c.k_w * w - c.k_q * q - c.k_theta * theta - c.eta * np.tanh(sigma / c.phi)
    return np.where(np.abs(delta) > c.delta_s_limit, np.copysign(c.delta_s_limit, delta),
                    delta), sigma


def batch_depth_command(z: FloatArray, altitude: FloatArray, depth: FloatArray,
                        altitude_command: FloatArray, previous: FloatArray) -> FloatArray:
    """Unguarded z_com per run, as :func:`.depth_control.depth_command` once the waypoint and
    mode are resolved: ``depth`` where finite (depth mode), else altitude mode on
    ``altitude_command``, holding ``previous`` (or z) where ``altitude`` is NaN."""
    hold = np.where(np.isnan(previous), z, previous)
    follow = np.where(np.isnan(altitude), hold, z + altitude - altitude_command)
    return np.where(np.isnan(depth), follow, depth)


def batch_guard_depth(c: BatchDepth, z_command: FloatArray, z: FloatArray, altitude: FloatArray
                      ) -> tuple[FloatArray, BoolArray]:
    """``(z_com, guarded)`` per run, as :func:`.depth_control.guard_depth` (NaN altitude unknown)."""
    z_com = np.where(z_command >= c.min_depth, z_command, c.min_depth)
    floor = z + altitude - c.min_altitude
    guarded = z_com > floor  # False where the altitude is NaN
    return np.where(guarded, floor, z_com), guarded


class BatchVertical(NamedTuple):
    """The :class:`.vertical_avoidance.VerticalAvoidance` numbers per run, shape (n,);
    ``enabled`` is 0 or 1."""

    enabled: FloatArray
    elevation_center_deg: FloatArray
    elevation_shape_deg: FloatArray
    bearing_shape_deg: FloatArray
    a: FloatArray
    b: FloatArray
    threshold: FloatArray
    max_depth_offset: FloatArray
    seabed_band: FloatArray
    margin: FloatArray
    hysteresis: FloatArray
    tan_climb: FloatArray
    min_depth: FloatArray


def batch_vertical_avoidance_term(av: BatchVertical, n: int, run: IntArray, rng: FloatArray,
                                  brg: FloatArray, elev: FloatArray, z: FloatArray,
                                  altitude: FloatArray, *, inclusive: bool
                                  ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(z_oa, in_window, z_top, shortfall)`` of n runs, shape (n,), from their contacts (k,)
    sorted by run, as :func:`.vertical_avoidance.vertical_avoidance_term` run by run."""
    z_top, shortfall = np.full(n, math.inf), np.full(n, -math.inf)
    if run.size == 0:
        return np.zeros(n), np.zeros(n), z_top, shortfall
    to_deg = 180.0 / math.pi
    h = rng * np.sin(elev)
    seabed = np.where(np.isnan(altitude), -math.inf, av.seabed_band - altitude)[run]
    w_range = range_weights(rng, av.a[run], av.b[run])  # as Thesis eq. 47
    weight = w_range * bearing_weights(elev * to_deg, av.elevation_center_deg[run],
                                      av.elevation_shape_deg[run])
    shape_b = av.bearing_shape_deg[run]
    with np.errstate(invalid='ignore', divide='ignore'):
        w_brg = bearing_weights(brg * to_deg, np.zeros_like(shape_b), shape_b)  # as eq. 46
    weight = np.where(shape_b > 0.0, weight * w_brg, weight)
    thr = av.threshold[run]
    window = (weight >= thr) if inclusive else (weight > thr)
    window &= (h > seabed) & (w_range != 0.0) & (av.enabled[run] != 0.0)
    wrun = run[window]
    count = np.bincount(wrun, minlength=n).astype(np.float64)
    total = np.bincount(wrun, weights=weight[window], minlength=n)
    h_top = np.full(n, -math.inf)
    np.maximum.at(h_top, wrun, h[window])
    miss = h[window] - rng[window] * np.cos(elev[window]) * av.tan_climb[wrun]
    np.maximum.at(shortfall, wrun, miss)
    some = count > 0
    with np.errstate(invalid='ignore', divide='ignore'):
        z_oa = np.where(some, -(total / count) * av.max_depth_offset, 0.0)  # as eq. 48-50
    return z_oa, count, np.where(some, z - h_top, math.inf), shortfall


DECISIONS = ('none', 'around', 'over')
"""The codes of :func:`batch_over_or_around`: 0 none, 1 around, 2 over."""


def batch_over_or_around(av: BatchVertical, in_window: FloatArray, z_top: FloatArray,
                         shortfall: FloatArray, previous: IntArray) -> IntArray:
    """Decision codes (:data:`DECISIONS`) per run, as :func:`.vertical_avoidance.over_or_around`."""
    margin = np.where(previous == 2, av.margin - av.hysteresis, av.margin)
    over = (shortfall + margin < 0.0) & (z_top - margin >= av.min_depth)
    return np.where(in_window == 0, 0, np.where(over, 2, 1)).astype(np.intp)


def batch_resolve_avoidance(av: BatchVertical, decision: IntArray, psi_oa: FloatArray,
                            z_oa: FloatArray, z_top: FloatArray, z_command: FloatArray
                            ) -> tuple[FloatArray, FloatArray]:
    """``(psi_oa, z_oa)`` per run, as :func:`.vertical_avoidance.resolve_avoidance`."""
    over = decision == 2
    with np.errstate(invalid='ignore'):
        clear = z_top - av.margin - z_command
    climb = np.where(z_oa < clear, z_oa, clear)
    return np.where(over, 0.0, psi_oa), np.where(over, climb, 0.0)


def batch_avoidance_speed(u_cruise: FloatArray, psi_oa: FloatArray, z_oa: FloatArray,
                          enabled: FloatArray, slow_fraction: FloatArray, full_psi_oa: FloatArray,
                          full_z_oa: FloatArray) -> FloatArray:
    """Speed command per run, as :func:`.vertical_avoidance.avoidance_speed`; ``full_psi_oa`` [rad]."""
    activity = np.maximum(np.abs(psi_oa) / full_psi_oa, np.abs(z_oa) / full_z_oa)
    activity = np.where(activity > 1.0, 1.0, activity)
    return np.where(enabled != 0.0, u_cruise * (1.0 - (1.0 - slow_fraction) * activity), u_cruise)


def batch_level_elevation(elevation: FloatArray, bearing: FloatArray, theta: FloatArray
                          ) -> FloatArray:
    """:func:`.autopilot3d.level_elevation` per contact (k,): ``theta`` [rad] is each contact's
    run's pitch; a contact of a level run (theta == 0) keeps its elevation itself."""
    if elevation.size == 0:
        return elevation
    s = np.sin(theta) * np.cos(elevation) * np.cos(bearing) + np.cos(theta) * np.sin(elevation)
    return np.where(theta == 0.0, elevation, np.arcsin(np.clip(s, -1.0, 1.0)))
