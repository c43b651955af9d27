"""The 3-D metrics of :mod:`.metrics3d`, accumulated step by step for many runs at once.

The batch twin of :func:`.metrics3d.compute_metrics3d` beside :mod:`.batch_metrics` (which keeps
the planar ones: legs, rudder, psi_oa, path): a running value per run, shape (n,) (per leg
(n, legs)), updated with the row just produced and counted as the scalar counts it from a log.
The hull clearance is :func:`.metrics3d.hull_distance` at the states, as the scalar takes it,
for the points within the batch core's cull; points never within it are farther than the sonar
reach at every step and enter through the CG's distance sampled at the culls (an upper bound).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from remus_sonar.world import Seabed

from .metrics import RUDDER_DEADBAND, saturated
from .metrics3d import hull_distance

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
    |e| [m], sum of squares [m^2] and row count.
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

    @staticmethod
    def start(n: int, legs: int) -> 'RunningMetrics3D':
        """Metrics of n runs of at most ``legs`` legs before their first row."""
        def ints() -> IntArray:
            return np.zeros(n, dtype=np.int64)
        return RunningMetrics3D(
            np.full(n, np.inf), np.full(n, np.inf), np.full(n, np.inf), np.full(n, np.nan),
            np.full(n, -1.0), np.zeros(n), np.full(n, np.inf), np.full(n, -np.inf),
            np.zeros(n), ints(), np.zeros(n), ints(), ints(), ints(), ints(), ints(),
            np.zeros((n, legs)), np.zeros((n, legs)), np.zeros((n, legs), dtype=np.int64))

    def take(self, idx: npt.NDArray[np.intp]) -> 'RunningMetrics3D':
        """The metrics of the runs at positions ``idx`` only."""
        return RunningMetrics3D._make(a[idx] for a in self)


def body_axis(psi: FloatArray, theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The body x axis in NED per run (as :mod:`.metrics3d`): nose up points to smaller depth."""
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
    codes 0 none / 1 around / 2 over)."""
    lower = altitude < m.alt_min  # False for NaN: the first minimum wins, as argmin
    pitch = np.abs(theta)
    higher = pitch > m.pitch_max
    counted = []
    for last, count, sign in (
            (m.last_sign, m.reversals, np.sign(stern)),
            (m.last_sign_db, m.reversals_db,
             np.where(np.abs(stern) > RUDDER_DEADBAND, np.sign(stern), 0.0))):
        flip = (sign != 0.0) & (last != 0.0) & (sign != last)  # zeros skipped, as rudder_reversals
        counted.append((np.where(sign != 0.0, sign, last), count + flip))
    rows = np.arange(len(z))
    e = z - depth_command
    err_max, err_sq, err_rows = m.err_max.copy(), m.err_sq.copy(), m.err_rows.copy()
    err_max[rows, leg] = np.maximum(err_max[rows, leg], np.abs(e))
    err_sq[rows, leg] += e ** 2
    err_rows[rows, leg] += 1
    floor = m.seabed
    if seabed is not None:
        floor = _seabed_clearance(floor, seabed, north, east, z, axis, hull_length, hull_diameter)
    return m._replace(
        seabed=floor,
        alt_min=np.where(lower, altitude, m.alt_min), alt_time=np.where(lower, t, m.alt_time),
        pitch_max=np.where(higher, pitch, m.pitch_max), pitch_time=np.where(higher, t, m.pitch_time),
        z_min=np.minimum(m.z_min, z), z_max=np.maximum(m.z_max, z),
        last_sign=counted[0][0], reversals=counted[0][1],
        last_sign_db=counted[1][0], reversals_db=counted[1][1],
        stern_saturated=m.stern_saturated + saturated(stern, stern_limit),
        over=m.over + (decision == 2), around=m.around + (decision == 1),
        guarded=m.guarded + guarded, err_max=err_max, err_sq=err_sq, err_rows=err_rows)


def _seabed_clearance(best: FloatArray, seabed: Seabed, north: FloatArray, east: FloatArray,
                      z: FloatArray, axis: tuple[FloatArray, FloatArray, FloatArray],
                      length: FloatArray, diameter: FloatArray) -> FloatArray:
    """:func:`.metrics3d.seabed_clearance` at one row: the seabed depth under the nose, CG and
    tail less the hull's underside there; off the grid (NaN) not counted."""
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
                        hull_length: FloatArray, hull_diameter: FloatArray) -> RunningMetrics3D:
    """Lower each run's hull clearance with its (run, point) pairs: offsets point minus CG [m],
    shape (k,); ``axis`` and the hull [m] per run, shape (n,)."""
    if run.size == 0:
        return m
    # the hull lies within R = |(L/2, D/2)| of the CG, so a point farther than the run's best
    # clearance plus R cannot lower it: only the others are measured (the minimum is the same)
    reach = np.hypot(0.5 * hull_length, 0.5 * hull_diameter)[run] + m.clear[run]
    near = np.flatnonzero(d_north * d_north + d_east * d_east + d_depth * d_depth <= reach * reach)
    if near.size == 0:
        return m
    run = run[near]
    d = np.stack([d_north[near], d_east[near], d_depth[near]], axis=-1)
    a = np.stack([axis[0][run], axis[1][run], axis[2][run]], axis=-1)
    dist = hull_distance(d, a, hull_length[run], hull_diameter[run])  # type: ignore[arg-type]  # it broadcasts
    clear = m.clear.copy()
    np.minimum.at(clear, run, dist)
    return m._replace(clear=clear)


def sample_clearance3d(m: RunningMetrics3D, dist2: FloatArray) -> RunningMetrics3D:
    """Lower the clearance with the CG's squared distances [m^2] to each run's points, (n, p)."""
    if dist2.shape[1] == 0:
        return m
    return m._replace(clear=np.minimum(m.clear, np.sqrt(dist2.min(axis=1))))
