"""What a real forward-looking sonar does to the ideal ping: shadows, misses, noise and clutter.

The thesis's sonar (Chapter IV.B, :mod:`.sonar`) sees every obstacle point in its fan exactly.
A real 900 kHz-class imaging sonar does not, and an autopilot that only ever met the ideal one
cannot be told from a lucky one. This module turns one ideal ping (exact ranges and bearings,
:class:`.sonar.Contacts`) into what such a sonar reports, in this order:

1. **Occlusion** (:class:`OcclusionParams`): a return lies in the acoustic shadow of a nearer
   one less than half a beam width away in bearing and more than ``shadow_gap`` nearer, so a
   cluster is seen by its near face. Applied to the true geometry, before detection: a target
   blocks sound whether it is detected or not.
2. **Detection** (:class:`DetectionParams`): each remaining return is kept with probability
   Pd, from the active sonar equation (Urick 1983, *Principles of Underwater Sound*, 3rd ed.,
   ch. 2 and 12)::

       SE = SL - 2 TL + TS - (NL - DI) - DT,   TL = 20 log10(r) + alpha r   [dB]
       Pd = Phi(SE / sigma)   (the signal excess is normal with sigma dB of fluctuation)

   or from a user's Pd(range) table. TS is per obstacle (a scenario obstacle's
   ``target_strength``) or the block's default.
3. **Measurement** (:class:`MeasurementParams`): Gaussian range and bearing noise; the sonar's
   ``range_resolution`` and ``bearing_resolution`` then quantise, as they do in the ideal case
   (range bins and beams: the thesis's 1 m / 1 deg is that ideal case without noise).
4. **Clutter** (:class:`ClutterParams`): a Poisson number of false returns per ping, uniform
   over the fan's area, appended after the obstacle returns with point index -1.

Every block is off by default: with all four off :func:`sense` is never called and every
existing scenario gives the same bits. Every draw is keyed on (seed, step, purpose, point)
(:mod:`.draws`), so the result does not depend on who pings or how far they ask to see.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from remus_msgs_py.draws import Purpose, normal, uniform, uniform_scalar

__all__ = ['ClutterParams', 'DetectionParams', 'MeasurementParams', 'OcclusionParams',
           'RealismParams', 'clutter', 'detection_probability', 'noise_reach', 'occluded', 'sense']

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class DetectionParams:
    """Probability of detection per return (sonar equation, or a Pd(range) table), in dB.

    ``pd_table`` is ``[[range m, Pd], ...]`` with ranges increasing and Pd in [0, 1] not
    increasing with range; linear in between, its end values beyond its ends. When it is given
    the sonar equation's terms are not used.
    """

    enabled: bool = False
    source_level: float = 210.0        # SL [dB re 1 uPa at 1 m]
    absorption: float = 0.25           # alpha [dB/m], one way
    target_strength: float = -15.0     # TS [dB] of a point whose obstacle gives none
    noise_level: float = 87.0          # NL [dB re 1 uPa] in the receiver band
    directivity_index: float = 33.0    # DI [dB]
    detection_threshold: float = 10.0  # DT [dB]
    fluctuation: float = 5.0           # sigma [dB] of the signal excess
    pd_table: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        if self.absorption < 0.0:
            raise ValueError(f'absorption must be >= 0 dB/m, got {self.absorption}')
        if not self.fluctuation > 0.0:
            raise ValueError(f'fluctuation must be > 0 dB, got {self.fluctuation}')
        for i, (r, pd) in enumerate(self.pd_table):
            if not 0.0 <= pd <= 1.0:
                raise ValueError(f'pd_table[{i}]: Pd must be in [0, 1], got {pd}')
            if r < 0.0:
                raise ValueError(f'pd_table[{i}]: range must be >= 0 m, got {r}')
            if i and r <= self.pd_table[i - 1][0]:
                raise ValueError(f'pd_table[{i}]: ranges must increase, got {r} after '
                                 f'{self.pd_table[i - 1][0]}')
            if i and pd > self.pd_table[i - 1][1]:
                raise ValueError(f'pd_table[{i}]: Pd must not increase with range, got {pd} '
                                 f'after {self.pd_table[i - 1][1]}')


@dataclass(frozen=True)
class MeasurementParams:
    """Gaussian noise on each return's range [m] and bearing [deg] (one sigma)."""

    enabled: bool = False
    range_sigma: float = 0.05
    bearing_sigma_deg: float = 0.5

    def __post_init__(self) -> None:
        for name in ('range_sigma', 'bearing_sigma_deg'):
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')


@dataclass(frozen=True)
class ClutterParams:
    """False returns: ``rate`` per ping on average (Poisson), uniform over the fan's area."""

    enabled: bool = False
    rate: float = 2.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.rate <= 1000.0:
            raise ValueError(f'rate must be in [0, 1000] returns per ping, got {self.rate}')


@dataclass(frozen=True)
class OcclusionParams:
    """Shadows: a return within ``beam_width_deg`` / 2 in bearing of one more than
    ``shadow_gap`` [m] nearer is not seen."""

    enabled: bool = False
    beam_width_deg: float = 1.0
    shadow_gap: float = 0.5

    def __post_init__(self) -> None:
        if not self.beam_width_deg > 0.0:
            raise ValueError(f'beam_width_deg must be > 0, got {self.beam_width_deg}')
        if self.shadow_gap < 0.0:
            raise ValueError(f'shadow_gap must be >= 0 m, got {self.shadow_gap}')


@dataclass(frozen=True)
class RealismParams:
    """The four effects together (each block's ``enabled`` switches it)."""

    detection: DetectionParams = DetectionParams()
    measurement: MeasurementParams = MeasurementParams()
    clutter: ClutterParams = ClutterParams()
    occlusion: OcclusionParams = OcclusionParams()

    @property
    def enabled(self) -> bool:
        """True when any effect is on (the callers then ping exactly and call :func:`sense`)."""
        return (self.detection.enabled or self.measurement.enabled or self.clutter.enabled
                or self.occlusion.enabled)


_NORMAL_BOUND = 8.58
"""The largest |z| :func:`.draws.normal` can return: sqrt(-2 ln 2**-53) = 8.573 (its uniforms
are multiples of 2**-53 below 1)."""


def noise_reach(params: RealismParams, range_resolution: float) -> float:
    """How far [m] a return's reported range can lie below its true one: the range noise's
    largest draw plus a whole range bin. A consumer that ignores returns beyond R loses nothing
    by pinging to R + this."""
    m = params.measurement
    sigma = m.range_sigma if m.enabled else 0.0
    return _NORMAL_BOUND * sigma + range_resolution


def occluded(rng: FloatArray, brg: FloatArray, params: OcclusionParams) -> npt.NDArray[np.bool_]:
    """Which returns lie in the shadow of a nearer one (exact ``rng`` [m], ``brg`` [rad])."""
    n = rng.shape[0]
    shadow = np.zeros(n, dtype=bool)
    if n < 2:
        return shadow
    half = math.radians(params.beam_width_deg) / 2.0
    order = np.argsort(brg, kind='stable')
    b, r = brg[order], rng[order]
    # Only pairs closer than half a beam in bearing can shadow: walk the sorted bearings by
    # offset k, so the work is n times the largest number of returns inside one beam.
    for k in range(1, n):
        near = b[k:] - b[:-k] < half
        if not near.any():
            break
        i, j = np.nonzero(near)[0], np.nonzero(near)[0] + k
        shadow[order[j[r[i] < r[j] - params.shadow_gap]]] = True
        shadow[order[i[r[j] < r[i] - params.shadow_gap]]] = True
    return shadow


def detection_probability(rng: FloatArray, ts: FloatArray, params: DetectionParams) -> FloatArray:
    """Pd of each return at range ``rng`` [m] with target strength ``ts`` [dB]."""
    if params.pd_table:
        table = np.asarray(params.pd_table, dtype=np.float64)
        out: FloatArray = np.interp(rng, table[:, 0], table[:, 1])
        return out
    r = np.maximum(rng, 1.0)  # TL is referred to 1 m
    loss = 20.0 * np.log10(r) + params.absorption * r
    excess = (params.source_level - 2.0 * loss + ts
              - (params.noise_level - params.directivity_index) - params.detection_threshold)
    z = -excess / (params.fluctuation * math.sqrt(2.0))
    # Pd is 1 (0) to double precision beyond z = -6 (+27): only the returns in between need erfc
    pd = np.where(z < 0.0, 1.0, 0.0)
    mid = ((z > -6.0) & (z < 27.0)).nonzero()[0]
    pd[mid] = [0.5 * math.erfc(float(v)) for v in z[mid]]
    return pd


def clutter(seed: int, step: int, params: ClutterParams, max_range: float,
            half_fov: float) -> tuple[FloatArray, FloatArray]:
    """This ping's false returns: exact ranges [m] and bearings [rad], uniform over the fan."""
    count = _poisson(params.rate, uniform_scalar(seed, step, Purpose.CLUTTER_COUNT))
    if count == 0:
        return np.empty(0), np.empty(0)
    k = np.arange(count)
    rng = max_range * np.sqrt(uniform(seed, step, Purpose.CLUTTER_RANGE, k))
    brg = (2.0 * uniform(seed, step, Purpose.CLUTTER_BEARING, k) - 1.0) * half_fov
    return rng, brg


def _poisson(mean: float, u: float) -> int:
    """The Poisson(``mean``) count whose CDF first reaches ``u`` (inversion)."""
    if mean <= 0.0:
        return 0
    k, pmf = 0, math.exp(-mean)
    cdf = pmf
    while cdf <= u and k < 10 * mean + 100:
        k += 1
        pmf *= mean / k
        cdf += pmf
    return k


def sense(params: RealismParams, seed: int, step: int, rng: FloatArray, brg: FloatArray,
          point: npt.NDArray[np.intp], ts: FloatArray, max_range: float,
          half_fov: float) -> tuple[FloatArray, FloatArray, npt.NDArray[np.intp]]:
    """One ideal ping (exact ``rng`` [m], ``brg`` [rad], obstacle ``point`` indices and their
    target strengths ``ts`` [dB]) as the realistic sonar reports it, before quantisation:
    (range, bearing, point), clutter last with point -1. Draws are keyed on each return's
    obstacle point (:mod:`.draws`), so a point's fate does not depend on the others'."""
    if rng.shape[0]:
        rng, brg, point = _returns(params, seed, step, rng, brg, point, ts)
    if params.clutter.enabled:
        c_rng, c_brg = clutter(seed, step, params.clutter, max_range, half_fov)
        if c_rng.shape[0]:
            rng, brg = np.concatenate([rng, c_rng]), np.concatenate([brg, c_brg])
            point = np.concatenate([point, np.full(c_rng.shape[0], -1, dtype=np.intp)])
    return rng, brg, point


def _returns(params: RealismParams, seed: int, step: int, rng: FloatArray, brg: FloatArray,
             point: npt.NDArray[np.intp], ts: FloatArray
             ) -> tuple[FloatArray, FloatArray, npt.NDArray[np.intp]]:
    """Occlusion, detection and noise of a ping's obstacle returns (:func:`sense`)."""
    keep = np.ones(rng.shape[0], dtype=bool)
    if params.occlusion.enabled:
        keep &= ~occluded(rng, brg, params.occlusion)
    if params.detection.enabled:
        pd = detection_probability(rng, ts, params.detection)
        keep &= uniform(seed, step, Purpose.DETECT, point) < pd
    rng, brg, point = rng[keep], brg[keep], point[keep]
    if params.measurement.enabled:
        m = params.measurement
        if m.range_sigma > 0.0:
            rng = np.maximum(rng + m.range_sigma * normal(
                seed, step, (Purpose.RANGE_NOISE_A, Purpose.RANGE_NOISE_B), point), 0.0)
        if m.bearing_sigma_deg > 0.0:
            brg = brg + math.radians(m.bearing_sigma_deg) * normal(
                seed, step, (Purpose.BEARING_NOISE_A, Purpose.BEARING_NOISE_B), point)
    return rng, brg, point
