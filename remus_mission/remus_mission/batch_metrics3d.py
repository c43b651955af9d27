"""The 3-D metrics of :mod:`.metrics3d`, accumulated step by step for many runs at once.

The batch twin of :func:`.metrics3d.compute_metrics3d` beside :mod:`.batch_metrics` (which keeps
the planar ones: legs, rudder, psi_oa, path): a running value per run, shape (n,) (per leg
(n, legs)), updated with the row just produced and counted as the scalar counts it from a log.
The hull clearance is :func:`.metrics3d.hull_distance` (by components) at the states, as the
scalar takes it, for the points within the batch core's cull; points never within it are
farther than the sonar reach at every step and enter through the CG's distance sampled at the
culls (an upper bound).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from remus_sonar.world import FlatSeabed, Seabed

from .metrics import RUDDER_DEADBAND, saturated

__all__ = ['RunningMetrics3D', 'accumulate3d', 'body_axis', 'pair_hull_clearance',
           'sample_clearance3d']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


class RunningMetrics3D(NamedTuple):
    """Per-run running 3-D metrics, shape (n,) unless said.

    ``clear`` the hull clearance [m] (inf: no point yet); ``seabed`` the seabed clearance [m]
    (inf: none met); ``alt_min``/``alt_time`` the minimum altitude [m] and its time [s] (NaN:
    never known); ``pitch_max``/``pitch_time`` max |theta| [rad] and its time; ``z_min``/``z_max``
    [m]; the stern plane's last signs and reversals (plain, with the rudder's deadband) and
    saturated rows; the over / around / guarded rows; per leg (n, legs) the depth error's max
    |e| [m], sum of squares [m^2] and row count of the legs left behind, and (n,) those of the
    current ``leg`` (stored at its column when the run moves on: :meth:`leg_errors`).
    """

    clear: FloatArray
    seabed: FloatArray
    alt_min: FloatArray
    alt_time: FloatArray
    pitch_max: FloatArray
    pitch_time: FloatArray
    z_min: FloatArray
    z_max: FloatArray
    last_sign: FloatArray
    reversals: IntArray
    last_sign_db: FloatArray
    reversals_db: IntArray
    stern_saturated: IntArray
    over: IntArray
    around: IntArray
    guarded: IntArray
    err_max: FloatArray
    err_sq: FloatArray
    err_rows: IntArray
    leg: npt.NDArray[np.intp]
    leg_max: FloatArray
    leg_sq: FloatArray
    leg_rows: IntArray

    @staticmethod
    def start(n: int, legs: int) -> 'RunningMetrics3D':
        """Metrics of n runs of at most ``legs`` legs before their first row."""
        def ints() -> IntArray:
            return np.zeros(n, dtype=np.int64)
        return RunningMetrics3D(
            np.full(n, np.inf), np.full(n, np.inf), np.full(n, np.inf), np.full(n, np.nan),
            np.full(n, -1.0), np.zeros(n), np.full(n, np.inf), np.full(n, -np.inf),
            np.zeros(n), ints(), np.zeros(n), ints(), ints(), ints(), ints(), ints(),
            np.zeros((n, legs)), np.zeros((n, legs)), np.zeros((n, legs), dtype=np.int64),
            np.zeros(n, dtype=np.intp), np.zeros(n), np.zeros(n), ints())

    def take(self, idx: npt.NDArray[np.intp]) -> 'RunningMetrics3D':
        """The metrics of the runs at positions ``idx`` only."""
        return RunningMetrics3D._make(a[idx] for a in self)

    def leg_errors(self, idx: npt.NDArray[np.intp]) -> tuple[FloatArray, FloatArray, IntArray]:
        """Per leg (len(idx), legs) the depth error's max |e|, sum of squares and row count of
        the runs at positions ``idx``, their current legs included."""
        rows = np.arange(idx.size)
        out = (self.err_max[idx], self.err_sq[idx], self.err_rows[idx])
        for per_leg, current in zip(out, (self.leg_max, self.leg_sq, self.leg_rows)):
            per_leg[rows, self.leg[idx]] = current[idx]
        return out


def body_axis(psi: FloatArray, theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The body x axis in NED per run (as :mod:`.metrics3d`): nose up points to smaller depth."""
    if not theta.any():  # all level: cos 0 = 1 and -sin(+-0) = -(+-0), to the bit
        return np.cos(psi), np.sin(psi), -theta
    ct = np.cos(theta)
    return ct * np.cos(psi), ct * np.sin(psi), -np.sin(theta)


def accumulate3d(m: RunningMetrics3D, t: float, north: FloatArray, east: FloatArray,
                 z: FloatArray, axis: tuple[FloatArray, FloatArray, FloatArray],
                 altitude: FloatArray, theta: FloatArray, stern: FloatArray, leg: npt.NDArray[np.intp],
                 depth_command: FloatArray, decision: npt.NDArray[np.intp],
                 guarded: npt.NDArray[np.bool_], stern_limit: FloatArray,
                 hull_length: FloatArray, hull_diameter: FloatArray, seabed: Seabed | None
                 ) -> RunningMetrics3D:
    """Add the row just logged at time ``t`` [s] (NED position [m], ``altitude`` NaN unknown,
    pitch, commanded ``stern`` [rad], active ``leg``, guarded ``depth_command`` [m], decision
    codes 0 none / 1 around / 2 over). The per-leg arrays of ``m`` are updated in place (and
    returned in the new value): pass each accumulator once, as the batch core does."""
    alt_min, alt_time = m.alt_min, m.alt_time
    lower = altitude < alt_min  # False for NaN: the first minimum wins, as argmin
    if lower.any():
        alt_min, alt_time = np.where(lower, altitude, alt_min), np.where(lower, t, alt_time)
    pitch_max, pitch_time = m.pitch_max, m.pitch_time
    pitch = np.abs(theta)
    higher = pitch > pitch_max
    if higher.any():
        pitch_max, pitch_time = np.where(higher, pitch, pitch_max), np.where(higher, t, pitch_time)
    sign = np.sign(stern)
    last, reversals = _reversals(m.last_sign, m.reversals, sign)
    last_db, reversals_db = _reversals(m.last_sign_db, m.reversals_db,
                                       np.where(np.abs(stern) > RUDDER_DEADBAND, sign, 0.0))
    over, around = m.over, m.around
    if decision.any():
        over, around = over + (decision == 2), around + (decision == 1)
    # the depth error of each run's current leg, its values kept in place (the accumulator is
    # the caller's own); a run on a new leg first stores the last one's (legs only move on)
    moved = leg != m.leg
    if moved.any():
        _store_leg(m, moved.nonzero()[0], leg)
    e = z - depth_command
    np.maximum(m.leg_max, np.abs(e), out=m.leg_max)
    np.add(m.leg_sq, e * e, out=m.leg_sq)
    np.add(m.leg_rows, 1, out=m.leg_rows)
    floor = m.seabed
    if seabed is not None:
        floor = _seabed_clearance(floor, seabed, north, east, z, axis, hull_length, hull_diameter)
    return RunningMetrics3D(
        m.clear, floor, alt_min, alt_time, pitch_max, pitch_time, np.minimum(m.z_min, z),
        np.maximum(m.z_max, z), last, reversals, last_db, reversals_db,
        m.stern_saturated + saturated(stern, stern_limit), over, around, m.guarded + guarded,
        m.err_max, m.err_sq, m.err_rows, m.leg, m.leg_max, m.leg_sq, m.leg_rows)


def _store_leg(m: RunningMetrics3D, runs: npt.NDArray[np.intp], leg: npt.NDArray[np.intp]) -> None:
    """Store the current-leg depth errors of ``runs`` at their leg's column and start ``leg``."""
    old = m.leg[runs]
    for per_leg, current in ((m.err_max, m.leg_max), (m.err_sq, m.leg_sq),
                             (m.err_rows, m.leg_rows)):
        per_leg[runs, old] = current[runs]
        current[runs] = 0
    m.leg[runs] = leg[runs]


def _reversals(last: FloatArray, count: IntArray, sign: FloatArray) -> tuple[FloatArray, IntArray]:
    """The last nonzero sign and the reversal count after a row of ``sign`` (zeros skipped, as
    :func:`.metrics.rudder_reversals`)."""
    nonzero = sign != 0.0
    flip = nonzero & (last != 0.0) & (sign != last)
    return np.where(nonzero, sign, last), count + flip


def _seabed_clearance(best: FloatArray, seabed: Seabed, north: FloatArray, east: FloatArray,
                      z: FloatArray, axis: tuple[FloatArray, FloatArray, FloatArray],
                      length: FloatArray, diameter: FloatArray) -> FloatArray:
    """:func:`.metrics3d.seabed_clearance` at one row: the seabed depth under the nose, CG and
    tail less the hull's underside there; off the grid (NaN) not counted."""
    if isinstance(seabed, FlatSeabed):
        # one floor under all three: the deepest of z, z -+ (L/2) axis_z gives the smallest gap
        # (rounding is monotone, so this is the three gaps' minimum to the bit)
        lowest = z + np.abs(0.5 * length * axis[2])
        gap = seabed.depth - (lowest + diameter / 2.0)
        return np.where(gap < best, gap, best)
    for f in (-0.5, 0.0, 0.5):
        s = f * length
        pn, pe, pz = north + s * axis[0], east + s * axis[1], z + s * axis[2]
        floor = np.asarray(seabed.depth_at(pn, pe), dtype=np.float64)
        gap = floor - (pz + diameter / 2.0)
        best = np.where(gap < best, gap, best)  # NaN never lowers it
    return best


def pair_hull_clearance(m: RunningMetrics3D, run: npt.NDArray[np.intp], d_north: FloatArray,
                        d_east: FloatArray, d_depth: FloatArray,
                        axis: tuple[FloatArray, FloatArray, FloatArray],
                        hull_length: FloatArray, hull_diameter: FloatArray, *,
                        dist2: FloatArray | None = None, hull_reach: FloatArray | None = None
                        ) -> RunningMetrics3D:
    """Lower each run's hull clearance with its (run, point) pairs: offsets point minus CG [m],
    shape (k,); ``axis`` and the hull [m] per run, shape (n,). ``dist2`` [m^2] (k,) the
    offsets' squared length and ``hull_reach`` [m] (n,) |(L/2, D/2)|, if the caller has them.
    ``m.clear`` is lowered in place (and ``m`` returned)."""
    if run.size == 0:
        return m
    if dist2 is None:
        dist2 = d_north * d_north + d_east * d_east + d_depth * d_depth
    if hull_reach is None:
        hull_reach = np.hypot(0.5 * hull_length, 0.5 * hull_diameter)
    # the hull lies within R = |(L/2, D/2)| of the CG, so a point farther than the run's best
    # clearance plus R cannot lower it: only the others are measured (the minimum is the same)
    reach = hull_reach[run] + m.clear[run]
    near = (dist2 <= reach * reach).nonzero()[0]
    if near.size == 0:
        return m
    run = run[near]
    dist = _hull_distance(d_north[near], d_east[near], d_depth[near], dist2[near],
                          axis[0][run], axis[1][run], axis[2][run], hull_length[run],
                          hull_diameter[run])
    np.minimum.at(m.clear, run, dist)  # in place, as accumulate3d's per-leg values
    return m


def _hull_distance(dn: FloatArray, de: FloatArray, dd: FloatArray, dist2: FloatArray,
                   an: FloatArray, ae: FloatArray, ad: FloatArray, length: FloatArray,
                   diameter: FloatArray) -> FloatArray:
    """:func:`.metrics3d.hull_distance` by components (k,): offsets ``dn, de, dd`` [m] of
    squared length ``dist2``, the unit axis ``an, ae, ad``; the same sums in the same order."""
    along = dn * an + de * ae + dd * ad
    radial = np.sqrt(np.maximum(dist2 - along * along, 0.0))
    return np.hypot(np.maximum(np.abs(along) - length / 2.0, 0.0),
                    np.maximum(radial - diameter / 2.0, 0.0))


def sample_clearance3d(m: RunningMetrics3D, dist2: FloatArray) -> RunningMetrics3D:
    """Lower the clearance with the CG's squared distances [m^2] to each run's points, (n, p)."""
    if dist2.shape[1] == 0:
        return m
    return m._replace(clear=np.minimum(m.clear, np.sqrt(dist2.min(axis=1))))
