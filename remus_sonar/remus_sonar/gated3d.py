"""The 3-D ping as a vertical run takes it: :func:`.fan3d.ping_3d` at the vehicle's depth and
pitch, skipping what cannot return (the result is the same), and the perfect altimeter.

The in-process 3-D runner (``remus_mission.runner3d``) and the ``remus-sonar`` node both ping
through :func:`gated_ping`, and the runner and ``remus-autopilot`` both read the altitude
through :func:`seabed_depth_function`, so a lockstep run through the nodes is the runner's to
the bit (docs/vertical-plane.md, "One step", items 1 and 2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, NamedTuple

import numpy as np
import numpy.typing as npt

from .fan3d import Contacts3D, Sonar3D, ping_3d
from .sonar import SonarParams
from .world import FlatSeabed, PlaneSeabed, Seabed

__all__ = ['Fan3D', 'NOT_QUIET', 'Quiet', 'compile_fan3d', 'gated_ping', 'ping_pitch',
           'seabed_depth_function', 'shallowest_within']


@dataclass(frozen=True)
class Fan3D:
    """The 3-D sonar of a run: ``sonar`` (with the seabed), ``open_water`` (the same fan
    without it) and the ``reach`` [m] every ping is cut to."""

    sonar: Sonar3D
    open_water: Sonar3D
    reach: float


def compile_fan3d(params: SonarParams, points: npt.NDArray[np.float64], seabed: Seabed | None,
                  reach: float) -> Fan3D:
    """The fan over obstacle ``points`` (shape (n, 3), NED [m]) and ``seabed``, cut to ``reach``
    [m] (the runner's: max(planar relevance range, vertical window b), capped by the range);
    the point index's cell is reach / 4."""
    sonar = Sonar3D.from_params(params, points, seabed=seabed, cell=reach / 4.0)
    return Fan3D(sonar, replace(sonar, seabed=None), reach)


class Quiet(NamedTuple):
    """What the last ping proved about the obstacles: none lies within ``slack`` [m] plus the
    reach of the horizontal point (``north``, ``east``) [m]."""

    north: float
    east: float
    slack: float


NOT_QUIET = Quiet(0.0, 0.0, -1.0)


def shallowest_within(seabed: Seabed, north: float, east: float, reach: float) -> float:
    """A bound [m] on the seabed's shallowest depth within horizontal ``reach`` of (north, east):
    a flat seabed's depth, a plane's depth there less its steepest rise over the reach, a grid's
    shallowest value anywhere."""
    if isinstance(seabed, FlatSeabed):
        return seabed.depth
    if isinstance(seabed, PlaneSeabed):
        return (float(seabed.depth_at(north, east))
                - math.hypot(seabed.slope_north, seabed.slope_east) * reach)
    return float(np.min(seabed.depth))


_NOTHING = Contacts3D.empty()


def gated_ping(fan: Fan3D, quiet: Quiet, north: float, east: float, z: float, psi: float,
               theta: float) -> tuple[Contacts3D, Quiet]:
    """:func:`ping_3d` at the pose (NED [m], heading and pitch [rad]), skipping what cannot
    return (the result is the same): obstacle points while the vehicle is inside the last ping's
    quiet circle (no point within horizontal reach), the seabed while no beam can reach down to
    it (its shallowest depth within reach deeper than reach sin(aperture down + |pitch|) below
    the sonar). Returns the contacts and the new quiet circle."""
    sonar, reach = fan.sonar, fan.reach
    if quiet.slack < 0.0 or math.hypot(north - quiet.north, east - quiet.east) >= quiet.slack:
        grid = sonar.planar.grid  # a lower bound on the nearest point's horizontal distance:
        near = grid.near(north, east, reach)  # the candidates' box, or the block's edge
        nearest = min(near.box_distance(north, east), grid.edge_distance(north, east, reach))
        quiet = Quiet(north, east, nearest - reach) if nearest > reach else NOT_QUIET
    seabed = sonar.seabed
    reaches_seabed = seabed is not None and (
        shallowest_within(seabed, north, east, reach) - z
        <= reach * math.sin(min(sonar.down + abs(theta), math.pi / 2)))
    if quiet.slack >= 0.0 and not reaches_seabed:
        return _NOTHING, quiet
    return ping_3d(sonar if reaches_seabed else fan.open_water, north, east, z, psi,
                   pitch=ping_pitch(theta), max_range=reach), quiet


def ping_pitch(theta: float) -> float | None:
    """The pitch handed to :func:`ping_3d`: None when level, so a level fan is the 2-D ping's
    own geometry to the bit (Appendix A's unwrapped bearing included, in thesis mode)."""
    return None if theta == 0.0 else theta


def seabed_depth_function(seabed: Seabed | None) -> Callable[[float, float], float]:
    """The seabed depth [m] under (north, east) [m] as a scalar function (NaN: no seabed or off
    the grid); the altitude is this less the vehicle's depth (a perfect altimeter)."""
    if seabed is None:
        return lambda north, east: math.nan
    if isinstance(seabed, FlatSeabed):
        depth = seabed.depth
        return lambda north, east: depth
    if isinstance(seabed, PlaneSeabed):
        d0, sn, se = seabed.depth0, seabed.slope_north, seabed.slope_east
        return lambda north, east: d0 + sn * north + se * east
    grid = seabed
    return lambda north, east: float(grid.depth_at(north, east))
