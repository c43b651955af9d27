"""The 3-D ping of a vertical run, :mod:`.gated3d`, for many vehicles at once.

:func:`batch_gated_ping` is :func:`.gated3d.gated_ping` per run (pose arrays of shape (n,)):
each run pings level when its pitch is exactly 0 and pitched otherwise (:func:`.gated3d.ping_pitch`),
and marches the seabed only when a beam can reach it (the gate's bound, with ``math``'s sine as
the scalar gate); obstacle points come from candidate (run, point) pairs, the batch core's
cull, in place of the quiet circle, and a run with no candidate point and no reachable seabed
is not pinged. Each group is :func:`.batch.batch_ping_3d`, so a run's
contacts are its scalar ping's (to round-off, with numpy's trigonometry). :func:`batch_seabed_depth`
is :func:`.gated3d.seabed_depth_function` for arrays.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from .batch import PairContacts3D, batch_ping_3d
from .fan3d import Sonar3D
from .world import FlatSeabed, PlaneSeabed, Seabed

__all__ = ['batch_gated_ping', 'batch_reaches_seabed', 'batch_seabed_depth']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
_NONE = PairContacts3D(np.empty(0, dtype=np.intp), np.empty(0), np.empty(0), np.empty(0),
                       np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp))
"""No contact (read-only, shared)."""
for _a in _NONE:
    _a.flags.writeable = False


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
        shallowest: Any = seabed.depth
    elif isinstance(seabed, PlaneSeabed):
        shallowest = (np.asarray(seabed.depth_at(north, east), dtype=np.float64)
                      - math.hypot(seabed.slope_north, seabed.slope_east) * reach)
    else:
        shallowest = np.full(len(north), float(np.min(seabed.depth)))
    wide = reach * (1.0 + 1e-12)
    below = shallowest - z
    if not (below <= wide).any():  # beyond reach straight down: no beam reaches it
        return np.zeros(len(north), dtype=bool)
    # the bound reach sin(down + |pitch|), taken a relative 1e-12 wider than the scalar gate's
    # so that numpy's sine never skips a ping the scalar takes (a wider gate changes nothing)
    down = reach * np.sin(np.minimum(sonar.down + np.abs(theta), math.pi / 2)) * (1.0 + 1e-12)
    return np.asarray(below <= down)


def batch_gated_ping(sonar: Sonar3D, open_water: Sonar3D, reach: float, north: FloatArray,
                     east: FloatArray, z: FloatArray, psi: FloatArray, theta: FloatArray,
                     pairs: tuple[IntArray, IntArray], *, dist2: FloatArray | None = None
                     ) -> PairContacts3D:
    """The contacts of every run's 3-D ping (obstacles, then seabed, run by run), cut to
    ``reach`` [m]; ``pairs`` ``(run, point)`` sorted by run then point index the candidate
    points of ``sonar`` (``open_water`` is the same fan without the seabed).

    ``dist2`` [m^2] (k,), the pairs' squared 3-D distances if the caller has them: pairs out of
    reach are then dropped before the ping (which drops them itself, so nothing changes but
    the cost), and a run left without a pair and without the seabed in reach is not pinged.
    """
    n = len(north)
    run, point = pairs
    if dist2 is not None:
        r = min(reach, sonar.max_range)
        # a relative 1e-9 wider than the ping's own test, which decides
        near = (dist2 <= r * r * (1.0 + 1e-9)).nonzero()[0]
        run, point = run[near], point[near]
    seabed = batch_reaches_seabed(sonar, reach, north, east, z, theta)
    candidates = np.zeros(n, dtype=bool)
    candidates[run] = True
    level = theta == 0.0
    if not seabed.any() and level.all():  # the common case: one level open-water group
        if run.size == 0:
            return _NONE
        return _ping_group(open_water, reach, north, east, z, psi, theta, run, point, candidates,
                           True, every_pair=True)
    groups: list[tuple[Sonar3D, npt.NDArray[np.bool_], bool]] = []
    # without the seabed, a run with no candidate point sees nothing: not pinged
    for fan, mask in ((sonar, seabed), (open_water, candidates & ~seabed)):
        if not mask.any():
            continue
        flat = mask & level
        groups.extend((fan, g, is_level) for g, is_level in ((flat, True), (mask & ~flat, False))
                      if g.any())
    parts = [_ping_group(fan, reach, north, east, z, psi, theta, run, point, group, is_level)
             for fan, group, is_level in groups]
    if not parts:
        return _NONE
    if len(parts) == 1:
        return parts[0]
    run = np.concatenate([c.run for c in parts])
    order = np.argsort(run, kind='stable')
    return PairContacts3D(run[order], np.concatenate([c.range for c in parts])[order],
                          np.concatenate([c.bearing for c in parts])[order],
                          np.concatenate([c.elevation for c in parts])[order],
                          np.concatenate([c.point for c in parts])[order],
                          np.concatenate([c.beam for c in parts])[order])


def _ping_group(fan: Sonar3D, reach: float, north: FloatArray, east: FloatArray, z: FloatArray,
                psi: FloatArray, theta: FloatArray, run: IntArray, point: IntArray,
                group: npt.NDArray[np.bool_], is_level: bool, *, every_pair: bool = False
                ) -> PairContacts3D:
    """:func:`.batch.batch_ping_3d` of the runs in ``group`` (all level or all pitched) over
    their pairs (``every_pair``: each pair's run is in the group), numbered back to the
    fleet's runs."""
    idx = group.nonzero()[0]
    local = np.empty(len(north), dtype=np.intp)
    local[idx] = np.arange(idx.size, dtype=np.intp)
    if not every_pair:
        mine = group[run]
        run, point = run[mine], point[mine]
    seen = batch_ping_3d(fan, north[idx], east[idx], z[idx], psi[idx],
                         pitch=None if is_level else theta[idx],
                         max_range=np.full(idx.size, reach), pairs=(local[run], point))
    return seen._replace(run=idx[seen.run])
