"""The realistic sonar of :mod:`.realism` for many runs at one step: the batch core's twin.

:func:`batch_sense` takes the exact returns of a whole fleet's pings as flat (run, point) pairs,
sorted by run then point order (:func:`.batch.batch_window`), and applies the same four effects
in the same order as :func:`.realism.sense` does run by run: occlusion on the true geometry,
detection (sonar equation or Pd table), range and bearing noise, then each run's clutter after
its obstacle returns. Every draw is :func:`remus_msgs_py.draws.uniform_keyed`, the fleet form
of the scalar draw with the same bits (each run's seed key computed once), keyed on (run's seed,
step, purpose, point), so a run's returns equal its scalar ping's: the same elementwise
operations on the same values, the Poisson count by the same inversion (:func:`poisson_table`),
``math.erfc`` where the scalar law uses it.

Switches that change the code path (each block's ``enabled``, the Pd table) are the fleet's
:class:`RealismSwitches`; the numbers are per run (:class:`BatchRealism`), so a sweep over a
detection threshold or a clutter rate is one fleet.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from remus_msgs_py.draws import Purpose, box_muller, uniform_keyed

from .realism import RealismParams

__all__ = ['BatchRealism', 'PoissonTable', 'RealismSwitches', 'batch_clutter',
           'batch_detection_probability', 'batch_occluded', 'batch_poisson', 'batch_sense',
           'poisson_table', 'realism_numbers', 'switches_of']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]
_NOISE = (Purpose.RANGE_NOISE_A, Purpose.RANGE_NOISE_B, Purpose.BEARING_NOISE_A,
          Purpose.BEARING_NOISE_B)
"""The measurement's four streams, drawn in one pass (:func:`.draws.normal`'s pairs)."""
_DETECT = (Purpose.DETECT,)
_DETECT_NOISE = _DETECT + _NOISE


class RealismSwitches(NamedTuple):
    """What must be equal across a fleet with the realistic sonar: which blocks are on and the
    Pd(range) table (``()``: the sonar equation)."""

    detection: bool
    measurement: bool
    clutter: bool
    occlusion: bool
    pd_table: tuple[tuple[float, float], ...]


class BatchRealism(NamedTuple):
    """Per-run numbers of the four blocks, shape (n,) each, derived once as the scalar laws
    derive them (so the elementwise arithmetic is the same): dB, m, rad."""

    source_level: FloatArray
    absorption: FloatArray
    noise_minus_di: FloatArray       # NL - DI [dB]
    detection_threshold: FloatArray
    fluctuation_sqrt2: FloatArray    # sigma sqrt(2) [dB]
    range_sigma: FloatArray          # [m]
    bearing_sigma: FloatArray        # [rad]
    clutter_rate: FloatArray         # mean returns per ping
    beam_half: FloatArray            # half the beam width [rad]
    shadow_gap: FloatArray           # [m]
    max_range: FloatArray            # [m]: the clutter's fan
    half_fov: FloatArray             # [rad]


def switches_of(params: RealismParams) -> RealismSwitches | None:
    """The fleet switches of ``params``; None when every block is off (the ideal sonar)."""
    if not params.enabled:
        return None
    return RealismSwitches(params.detection.enabled, params.measurement.enabled,
                           params.clutter.enabled, params.occlusion.enabled,
                           params.detection.pd_table if params.detection.enabled else ())


def realism_numbers(params: RealismParams, max_range: float, half_fov: float) -> dict[str, float]:
    """One run's :class:`BatchRealism` fields by name (a disabled block's numbers are unused)."""
    d, m, c, o = params.detection, params.measurement, params.clutter, params.occlusion
    return {
        'source_level': d.source_level, 'absorption': d.absorption,
        'noise_minus_di': d.noise_level - d.directivity_index,
        'detection_threshold': d.detection_threshold,
        'fluctuation_sqrt2': d.fluctuation * math.sqrt(2.0),
        'range_sigma': m.range_sigma, 'bearing_sigma': math.radians(m.bearing_sigma_deg),
        'clutter_rate': c.rate,
        'beam_half': math.radians(o.beam_width_deg) / 2.0, 'shadow_gap': o.shadow_gap,
        'max_range': max_range, 'half_fov': half_fov,
    }


def batch_occluded(run: IntArray, rng: FloatArray, brg: FloatArray, beam_half: FloatArray,
                   shadow_gap: FloatArray) -> BoolArray:
    """:func:`.realism.occluded` of every run's returns (pairs of shape (k,), per-run half
    beam [rad] and gap [m] of shape (n,)): only returns of the same run shadow each other."""
    k_all = run.shape[0]
    shadow = np.zeros(k_all, dtype=bool)
    if k_all < 2:
        return shadow
    order = np.lexsort((brg, run))  # by run, then bearing; stable as the scalar argsort
    b, r, ru = brg[order], rng[order], run[order]
    half, gap = beam_half[ru], shadow_gap[ru]
    # the scalar walk by offset k, with a pair counted only inside one run: sorted by run then
    # bearing, a run's pairs at offset k + 1 are no nearer than at k, so the same break holds
    for k in range(1, k_all):
        near = (b[k:] - b[:-k] < half[:-k]) & (ru[k:] == ru[:-k])
        if not near.any():
            break
        i = np.nonzero(near)[0]
        j = i + k
        shadow[order[j[r[i] < r[j] - gap[i]]]] = True
        shadow[order[i[r[j] < r[i] - gap[i]]]] = True
    return shadow


def batch_detection_probability(run: IntArray, rng: FloatArray, ts: FloatArray,
                                rp: BatchRealism, pd_table: tuple[tuple[float, float], ...]
                                ) -> FloatArray:
    """:func:`.realism.detection_probability` of each pair, with its run's numbers."""
    if pd_table:
        table = np.asarray(pd_table, dtype=np.float64)
        out: FloatArray = np.interp(rng, table[:, 0], table[:, 1])
        return out
    r = np.maximum(rng, 1.0)  # TL is referred to 1 m
    loss = 20.0 * np.log10(r) + rp.absorption[run] * r
    excess = (rp.source_level[run] - 2.0 * loss + ts - rp.noise_minus_di[run]
              - rp.detection_threshold[run])
    z = -excess / rp.fluctuation_sqrt2[run]
    pd = np.where(z < 0.0, 1.0, 0.0)
    mid = ((z > -6.0) & (z < 27.0)).nonzero()[0]
    pd[mid] = [0.5 * math.erfc(float(v)) for v in z[mid]]  # math.erfc, as the scalar law
    return pd


class PoissonTable(NamedTuple):
    """Each run's clutter-count CDF, built once with :func:`.realism._poisson`'s own sums:
    ``cdf`` (n, K) [inf where padded], ``saturated`` (n,) the entry count after which the CDF
    stops growing (-1: it reached the bound first) and ``bound`` (n,) the inversion's bound."""

    cdf: FloatArray
    saturated: IntArray
    bound: IntArray


def poisson_table(rates: FloatArray) -> PoissonTable:
    """The :class:`PoissonTable` of each run's ``rates`` (mean clutter returns per ping).

    The scalar inversion returns the first k with cdf_k > u, or its bound ceil(10 mean + 100).
    The CDF is the same running sum of the same pmf products; past the mode the pmf only
    shrinks, so once a sum no longer changes it never changes again and the table can stop."""
    rows, sat, bound = [], [], []
    for mean in (float(m) for m in rates):
        cap = 10 * mean + 100
        kc = math.ceil(cap)
        cdfs: list[float] = []
        stop = -1
        if mean > 0.0:
            k, pmf = 0, math.exp(-mean)
            cdf = pmf
            cdfs.append(cdf)
            while k + 1 < kc:
                k += 1
                pmf *= mean / k
                new = cdf + pmf
                if new == cdf and k > mean:
                    stop = len(cdfs)
                    break
                cdf = new
                cdfs.append(cdf)
        rows.append(cdfs)
        sat.append(stop)
        bound.append(kc)
    width = max(1, max(len(r) for r in rows))
    table = np.full((len(rows), width), np.inf)
    for i, r in enumerate(rows):
        table[i, :len(r)] = r
    return PoissonTable(table, np.array(sat, dtype=np.intp), np.array(bound, dtype=np.intp))


def batch_poisson(table: PoissonTable, u: FloatArray) -> IntArray:
    """:func:`.realism._poisson` of each run (its table, its uniform ``u``): the number of CDF
    entries not above ``u``, or the bound where the CDF saturated below ``u``."""
    count = np.count_nonzero(table.cdf <= u[:, None], axis=1).astype(np.intp)
    out: IntArray = np.where(count == table.saturated, table.bound, count)
    return out


def batch_clutter(rp: BatchRealism, table: PoissonTable, keys: npt.NDArray[np.uint64], step: int
                  ) -> tuple[IntArray, FloatArray, FloatArray]:
    """:func:`.realism.clutter` of every run (``keys``: the runs' :func:`.draws.seed_keys`):
    (run, exact range [m], bearing [rad]) of the false returns, run by run, each run's in the
    scalar order k = 0, 1, ..."""
    n = keys.shape[0]
    count = batch_poisson(table, uniform_keyed(keys, step, (Purpose.CLUTTER_COUNT,))[0])
    run = np.repeat(np.arange(n, dtype=np.intp), count)
    if run.size == 0:
        return run, np.empty(0), np.empty(0)
    k = np.arange(run.size) - np.repeat(np.cumsum(count) - count, count)
    u_rng, u_brg = uniform_keyed(keys[run], step, (Purpose.CLUTTER_RANGE,
                                                   Purpose.CLUTTER_BEARING), k)
    rng = rp.max_range[run] * np.sqrt(u_rng)
    brg = (2.0 * u_brg - 1.0) * rp.half_fov[run]
    return run, rng, brg


def batch_sense(switches: RealismSwitches, rp: BatchRealism, keys: npt.NDArray[np.uint64],
                step: int, run: IntArray, rng: FloatArray, brg: FloatArray, point: IntArray,
                ts: FloatArray, table: PoissonTable | None = None,
                clutter_reach: FloatArray | None = None
                ) -> tuple[IntArray, FloatArray, FloatArray]:
    """:func:`.realism.sense` of every run's ping at ``step``: exact pairs (``run``, ``rng`` [m],
    ``brg`` [rad], obstacle ``point``, its ``ts`` [dB]; shape (k,), sorted by run) and per-run
    ``keys`` (n,), :func:`remus_msgs_py.draws.seed_keys` of the runs' seeds; ``table`` is
    :func:`poisson_table` of the runs' clutter rates (needed with clutter on); ``clutter_reach`` (n,) [m], if given, drops each run's clutter beyond it (the
    consumer's reach: returns it would ignore, as the runner's reach drops obstacle points).
    Returns (run, range, bearing) before quantisation, sorted by run with each run's clutter
    after its obstacle returns, as the scalar ping lists them."""
    if run.shape[0]:
        run, rng, brg = _returns(switches, rp, keys, step, run, rng, brg, point, ts)
    if not switches.clutter:
        return run, rng, brg
    assert table is not None
    c_run, c_rng, c_brg = batch_clutter(rp, table, keys, step)
    if clutter_reach is not None and c_run.shape[0]:
        near = c_rng <= clutter_reach[c_run]
        c_run, c_rng, c_brg = c_run[near], c_rng[near], c_brg[near]
    if c_run.shape[0] == 0:
        return run, rng, brg
    order = np.argsort(np.concatenate([run, c_run]), kind='stable')
    return (np.concatenate([run, c_run])[order], np.concatenate([rng, c_rng])[order],
            np.concatenate([brg, c_brg])[order])


def _returns(sw: RealismSwitches, rp: BatchRealism, keys: npt.NDArray[np.uint64], step: int,
             run: IntArray, rng: FloatArray, brg: FloatArray, point: IntArray, ts: FloatArray
             ) -> tuple[IntArray, FloatArray, FloatArray]:
    """Occlusion, detection and noise of the obstacle returns (:func:`.realism._returns`).

    With detection and noise both on, the five streams are drawn in one pass over all the
    returns (a draw depends on its key only, so drawing for a return that is then lost changes
    nothing)."""
    keep = np.ones(run.shape[0], dtype=bool)
    if sw.occlusion:
        keep &= ~batch_occluded(run, rng, brg, rp.beam_half, rp.shadow_gap)
    noise = None
    if sw.detection:
        pd = batch_detection_probability(run, rng, ts, rp, sw.pd_table)
        draws = uniform_keyed(keys[run], step, _DETECT_NOISE if sw.measurement else _DETECT,
                              point)
        keep &= draws[0] < pd
        noise = draws[1:, keep] if sw.measurement else None
    run, rng, brg, point = run[keep], rng[keep], brg[keep], point[keep]
    if sw.measurement and run.shape[0]:
        r1, r2, b1, b2 = uniform_keyed(keys[run], step, _NOISE, point) if noise is None else noise
        # a run whose sigma is 0 skips the noise as the scalar law does (no -0.0 can appear)
        r_sigma, b_sigma = rp.range_sigma[run], rp.bearing_sigma[run]
        rng = np.where(r_sigma > 0.0, np.maximum(rng + r_sigma * box_muller(r1, r2), 0.0), rng)
        brg = np.where(b_sigma > 0.0, brg + b_sigma * box_muller(b1, b2), brg)
    return run, rng, brg
