"""The 3-D ping of a vertical run, :mod:`.gated3d`, for many vehicles at once.

:func:`batch_gated_ping` is :func:`.gated3d.gated_ping` per run (pose arrays of shape (n,)):
each run pings level when its pitch is exactly 0 and pitched otherwise (:func:`.gated3d.ping_pitch`),
and marches the seabed only when a beam can reach it (the gate's bound, with ``math``'s sine as
the scalar gate); obstacle points come from candidate (run, point) pairs, the batch core's
cull, in place of the quiet circle. Each group is :func:`.batch.batch_ping_3d`, so a run's
contacts are its scalar ping's (to round-off, with numpy's trigonometry). :func:`batch_seabed_depth`
is :func:`.gated3d.seabed_depth_function` for arrays.
"""
from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .batch import PairContacts3D, batch_ping_3d
from .fan3d import Sonar3D
from .world import FlatSeabed, PlaneSeabed, Seabed

__all__ = ['batch_gated_ping', 'batch_reaches_seabed', 'batch_seabed_depth']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


def batch_seabed_depth(seabed: Seabed | None, north: FloatArray, east: FloatArray) -> FloatArray:
    """The seabed depth [m] under each (north, east) [m], shape (n,); NaN without a seabed or off
    the grid (the altitude is this less the vehicle's depth)."""
    if seabed is None:
        return np.full(len(north), np.nan)
    if isinstance(seabed, FlatSeabed):
        return np.full(len(north), seabed.depth)
    if isinstance(seabed, PlaneSeabed):
        return seabed.depth0 + seabed.slope_north * north + seabed.slope_east * east
    return np.asarray(seabed.depth_at(north, east), dtype=np.float64)


def batch_reaches_seabed(sonar: Sonar3D, reach: float, north: FloatArray, east: FloatArray,
                         z: FloatArray, theta: FloatArray) -> npt.NDArray[np.bool_]:
    """Whether a beam of each run's ping can reach the seabed, as :func:`.gated3d.gated_ping`
    decides it (:func:`.gated3d.shallowest_within` against reach sin(down + |pitch|))."""
    seabed = sonar.seabed
    if seabed is None:
        return np.zeros(len(north), dtype=bool)
    if isinstance(seabed, FlatSeabed):
        shallowest = np.full(len(north), seabed.depth)
    elif isinstance(seabed, PlaneSeabed):
        shallowest = (np.asarray(seabed.depth_at(north, east), dtype=np.float64)
                      - math.hypot(seabed.slope_north, seabed.slope_east) * reach)
    else:
        shallowest = np.full(len(north), float(np.min(seabed.depth)))
    # the bound reach sin(down + |pitch|), taken a relative 1e-12 wider than the scalar gate's
    # so that numpy's sine never skips a ping the scalar takes (a wider gate changes nothing)
    down = reach * np.sin(np.minimum(sonar.down + np.abs(theta), math.pi / 2)) * (1.0 + 1e-12)
    return np.asarray(shallowest - z <= down)


def batch_gated_ping(sonar: Sonar3D, open_water: Sonar3D, reach: float, north: FloatArray,
                     east: FloatArray, z: FloatArray, psi: FloatArray, theta: FloatArray,
                     pairs: tuple[IntArray, IntArray]) -> PairContacts3D:
    """The contacts of every run's 3-D ping (obstacles, then seabed, run by run), cut to
    ``reach`` [m]; ``pairs`` ``(run, point)`` sorted by run then point index the candidate
    points of ``sonar`` (``open_water`` is the same fan without the seabed)."""
    n = len(north)
    seabed = batch_reaches_seabed(sonar, reach, north, east, z, theta)
    level = theta == 0.0
    candidates = np.zeros(n, dtype=bool)
    candidates[pairs[0]] = True
    parts = []
    for fan, on_seabed in ((sonar, True), (open_water, False)):
        for is_level in (True, False):
            # without the seabed, a run with no candidate point sees nothing: not pinged
            group = (seabed == on_seabed) & (level == is_level) & (candidates | on_seabed)
            idx = np.flatnonzero(group)
            if idx.size == 0:
                continue
            local = np.full(n, -1, dtype=np.intp)
            local[idx] = np.arange(idx.size, dtype=np.intp)
            mine = local[pairs[0]] >= 0
            seen = batch_ping_3d(fan, north[idx], east[idx], z[idx], psi[idx],
                                 pitch=None if is_level else theta[idx],
                                 max_range=np.full(idx.size, reach),
                                 pairs=(local[pairs[0][mine]], pairs[1][mine]))
            parts.append(seen._replace(run=idx[seen.run]))
    if not parts:
        none = np.empty(0, dtype=np.intp)
        return PairContacts3D(none, np.empty(0), np.empty(0), np.empty(0), none, none)
    if len(parts) == 1:
        return parts[0]
    run = np.concatenate([c.run for c in parts])
    order = np.argsort(run, kind='stable')
    return PairContacts3D(run[order], np.concatenate([c.range for c in parts])[order],
                          np.concatenate([c.bearing for c in parts])[order],
                          np.concatenate([c.elevation for c in parts])[order],
                          np.concatenate([c.point for c in parts])[order],
                          np.concatenate([c.beam for c in parts])[order])
