"""Seeded random draws keyed on what they are for, never on the order they are made in: the
suite's one random rule, at the bottom floor so the sonar, the dynamics and the runner draw from
the same function (a lockstep run equals ``local`` only if they do).

A realistic sonar draws per ping: whether each obstacle point is detected, its range and bearing
noise, how many clutter returns there are and where. If those draws came from one generator
stream, a consumer that asked for fewer points (the runner's shorter reach, the batch core's
fleet, a node that pinged once more) would shift every later draw, and a lockstep run through
the nodes could no longer equal ``remus-sim local``. So every draw is a pure function of
``(seed, step, purpose, index)``: the scenario's seed, the simulation step of the ping, what
the draw decides (:class:`Purpose`) and which point or clutter return it is for.

The function is a counter-based generator: the four integers are combined into one 64-bit
counter and passed through SplitMix64's finaliser (Steele, Lea and Flood 2014, "Fast splittable
pseudorandom number generators", OOPSLA; the mixer of ``java.util.SplittableRandom``), whose
output passes BigCrush. It is vectorised over ``index``, so a ping's draws are a few numpy
passes, and the batch core can draw for a whole fleet in the same passes.
"""
from __future__ import annotations

import enum

import numpy as np
import numpy.typing as npt

__all__ = ['Purpose', 'box_muller', 'normal', 'normal_seeds', 'uniform', 'uniform_scalar',
           'seed_keys', 'uniform_keyed', 'uniform_seeds', 'uniform_seeds_multi']

FloatArray = npt.NDArray[np.float64]

_GOLDEN_K = 0x9E3779B97F4A7C15
_M1_K = 0xBF58476D1CE4E5B9
_M2_K = 0x94D049BB133111EB
_GOLDEN, _M1, _M2 = np.uint64(_GOLDEN_K), np.uint64(_M1_K), np.uint64(_M2_K)
_SMALL = 8
_STEP_K = 0xD1B54A32D192ED03  # odd multipliers spreading each key over all 64 bits
_PURPOSE_K = 0xAEF17502108EF2D9
_SEED_K = 0xDB4F0B9175AE2165
_MASK = 0xFFFFFFFFFFFFFFFF
_TWO_53 = 1.0 / 9007199254740992.0


class Purpose(enum.IntEnum):
    """What a draw decides; each its own stream, so adding one never moves another."""

    DETECT = 1
    RANGE_NOISE_A = 2
    RANGE_NOISE_B = 3
    BEARING_NOISE_A = 4
    BEARING_NOISE_B = 5
    CLUTTER_COUNT = 6
    CLUTTER_RANGE = 7
    CLUTTER_BEARING = 8
    PING_DROPOUT = 9
    """Whether a due ping is lost (``sonar:dropout=P``, :mod:`remus_sonar.faults`)."""
    RUDDER_JITTER = 10
    """A step's extra command delay (``rudder:jitter=S``, :mod:`remus_dynamics.faults`)."""
    STATE_DROP = 11
    """Whether a published state is lost (``state:drop=P``, :mod:`remus_dynamics.faults`)."""
    NAV_SPEED_A = 12
    """The navigation estimate's surge noise (:mod:`remus_dynamics.navigation`), with ``_B``."""
    NAV_SPEED_B = 13
    NAV_HEADING_A = 14
    """The navigation estimate's heading noise, with ``_B``."""
    NAV_HEADING_B = 15
    NAV_FIX_A = 16
    """A position fix's error (index 0 north, 1 east), with ``_B``."""
    NAV_FIX_B = 17


def _mix(z: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
    """SplitMix64's finaliser (wrapping uint64 arithmetic)."""
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


def uniform(seed: int, step: int, purpose: Purpose, index: npt.ArrayLike) -> FloatArray:
    """Uniform draws in [0, 1), one per entry of ``index`` (non-negative integers), each a pure
    function of ``(seed, step, purpose, index)``: 53 random bits, as numpy's ``random()``."""
    key = (seed * _SEED_K + step * _STEP_K + int(purpose) * _PURPOSE_K) & _MASK
    arr = np.asarray(index)
    if arr.size <= _SMALL:  # a ping's few clutter returns: Python ints beat numpy's per-call cost
        flat = [_mix_int((int(i) * _GOLDEN_K + key) & _MASK) for i in arr.reshape(-1)]
        return np.array(flat, dtype=np.float64).reshape(arr.shape)
    idx = arr.astype(np.int64).astype(np.uint64)
    # array arithmetic wraps modulo 2**64 silently (numpy scalars would warn)
    z = _mix(idx * _GOLDEN + np.uint64(key))
    out: FloatArray = (z >> np.uint64(11)).astype(np.float64) * _TWO_53
    return out


def uniform_scalar(seed: int, step: int, purpose: Purpose, index: int = 0) -> float:
    """One :func:`uniform` draw as a float (the same value, computed with Python ints)."""
    key = (seed * _SEED_K + step * _STEP_K + int(purpose) * _PURPOSE_K) & _MASK
    return _mix_int((index * _GOLDEN_K + key) & _MASK)


def _mix_int(z: int) -> float:
    """:func:`_mix` on one Python int, scaled to [0, 1) as :func:`uniform` does."""
    z = ((z ^ (z >> 30)) * _M1_K) & _MASK
    z = ((z ^ (z >> 27)) * _M2_K) & _MASK
    z ^= z >> 31
    return (z >> 11) * _TWO_53


def normal(seed: int, step: int, purposes: tuple[Purpose, Purpose], index: npt.ArrayLike) -> FloatArray:
    """Standard normal draws, one per ``index``: Box-Muller on two :func:`uniform` streams
    (``purposes``), so each value depends on its own key only."""
    u1 = uniform(seed, step, purposes[0], index)
    u2 = uniform(seed, step, purposes[1], index)
    out: FloatArray = np.sqrt(-2.0 * np.log1p(-u1)) * np.cos(2.0 * np.pi * u2)
    return out


def uniform_seeds(seed: npt.ArrayLike, step: int, purpose: Purpose,
                  index: npt.ArrayLike) -> FloatArray:
    """:func:`uniform` of many runs at one step: entry k is ``uniform(seed[k], step, purpose,
    index[k])`` bit for bit (``seed`` and ``index`` non-negative integers, broadcast together),
    so the batch core draws a whole fleet's ping in one pass. The key's sum wraps modulo 2**64
    in uint64 as the scalar one is masked."""
    out: FloatArray = uniform_seeds_multi(seed, step, (purpose,), index)[0]
    return out


def uniform_seeds_multi(seed: npt.ArrayLike, step: int, purposes: tuple[Purpose, ...],
                        index: npt.ArrayLike) -> FloatArray:
    """:func:`uniform_seeds` for several purposes at once, shape ``(len(purposes),) +
    broadcast(seed, index).shape``: one pass of the mixer instead of one per purpose (the
    batch sonar's four noise streams), the same bits."""
    return uniform_keyed(seed_keys(seed), step, purposes, index)


def seed_keys(seed: npt.ArrayLike) -> npt.NDArray[np.uint64]:
    """Each seed's share of the draw's key (``seed`` times its multiplier, modulo 2**64): what
    :func:`uniform_keyed` takes, so a caller drawing every step computes it once."""
    s = np.asarray(seed)
    s = s.astype(np.uint64) if s.dtype != np.uint64 else s  # int64 -> uint64 wraps, as & _MASK
    out: npt.NDArray[np.uint64] = s * np.uint64(_SEED_K)
    return out


def uniform_keyed(keys: npt.NDArray[np.uint64], step: int, purposes: tuple[Purpose, ...],
                  index: npt.ArrayLike | None = None) -> FloatArray:
    """:func:`uniform_seeds_multi` from :func:`seed_keys` (``index`` None: index 0 for all)."""
    base = keys
    if index is not None:
        idx = np.asarray(index)
        idx = idx.astype(np.uint64) if idx.dtype != np.uint64 else idx
        base = idx * _GOLDEN + keys
    rest = np.array([(step * _STEP_K + int(p) * _PURPOSE_K) & _MASK for p in purposes],
                    dtype=np.uint64).reshape((-1,) + (1,) * base.ndim)
    z = _mix(base[None, ...] + rest)
    out: FloatArray = (z >> np.uint64(11)).astype(np.float64) * _TWO_53
    return out


def normal_seeds(seed: npt.ArrayLike, step: int, purposes: tuple[Purpose, Purpose],
                 index: npt.ArrayLike) -> FloatArray:
    """:func:`normal` of many runs at one step (as :func:`uniform_seeds` is :func:`uniform`)."""
    u1, u2 = uniform_seeds_multi(seed, step, purposes, index)
    return box_muller(u1, u2)


def box_muller(u1: FloatArray, u2: FloatArray) -> FloatArray:
    """:func:`normal`'s transform of its two uniform streams (one formula for both forms)."""
    out: FloatArray = np.sqrt(-2.0 * np.log1p(-u1)) * np.cos(2.0 * np.pi * u2)
    return out
