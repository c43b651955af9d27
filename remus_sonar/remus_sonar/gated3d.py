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

from .fan3d import Contacts3D, Sonar3D, ping_3d, ping_candidates
from .sonar import SonarParams
from .world import FlatSeabed, PlaneSeabed, Seabed

__all__ = ['Fan3D', 'NOT_QUIET', 'Quiet', 'compile_fan3d', 'gated_ping', 'ping_pitch',
           'seabed_depth_function', 'shallowest_within']


@dataclass(frozen=True)
class Fan3D:
    """The 3-D sonar of a run: ``sonar`` (with the seabed), ``open_water`` (the same fan
    without it), the ``reach`` [m] every ping is cut to and ``shallowest`` [m], the seabed's
    :func:`shallowest_within` bound when it does not depend on the pose (flat or gridded
    seabed; None for a plane or no seabed), computed once."""

    sonar: Sonar3D
    open_water: Sonar3D
    reach: float
    shallowest: float | None = None


def compile_fan3d(params: SonarParams, points: npt.NDArray[np.float64], seabed: Seabed | None,
                  reach: float) -> Fan3D:
    """The fan over obstacle ``points`` (shape (n, 3), NED [m]) and ``seabed``, cut to ``reach``
    [m] (the runner's: max(planar relevance range, vertical window b), capped by the range);
    the point index's cell is reach / 4."""
    sonar = Sonar3D.from_params(params, points, seabed=seabed, cell=reach / 4.0)
    shallowest = (None if seabed is None or isinstance(seabed, PlaneSeabed)
                  else shallowest_within(seabed, 0.0, 0.0, reach))
    return Fan3D(sonar, replace(sonar, seabed=None), reach, shallowest)


class Quiet(NamedTuple):
    """Poses from which no obstacle point can return, learnt from the last ping that found none
    (the planar :class:`.sonar.QuietZone`'s proof on the points' horizontal projections,
    docs/performance.md): within sqrt(``radius2``) [m] of (``north``, ``east``) [m] and, for an
    abeam zone (``psi_tolerance`` finite), level and within ``psi_tolerance`` [rad] of ``psi``.
    ``radius2`` < 0: holds nowhere."""

    north: float
    east: float
    psi: float
    radius2: float
    psi_tolerance: float


NOT_QUIET = Quiet(math.nan, math.nan, math.nan, -1.0, 0.0)
_SLACK = 1e-6
"""[m] or [rad] taken off every zone, far above the round-off of what bounds it (as 2-D)."""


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
_HALF_PI = math.pi / 2
_INF = math.inf


def gated_ping(fan: Fan3D, quiet: Quiet, north: float, east: float, z: float, psi: float,
               theta: float) -> tuple[Contacts3D, Quiet]:
    """:func:`ping_3d` at the pose (NED [m], heading and pitch [rad]), skipping what cannot
    return (the result is the same): obstacle points while the pose is in the last quiet zone
    (:class:`Quiet`), the seabed while no beam can reach down to it (its shallowest depth within
    reach deeper than reach sin(aperture down + |pitch|) below the sonar). Returns the contacts
    and the quiet zone for the next ping."""
    sonar, reach = fan.sonar, fan.reach
    q_north, q_east, q_psi, radius2, tolerance = quiet
    dn, de = north - q_north, east - q_east
    held = dn * dn + de * de < radius2 and (
        tolerance == _INF or (theta == 0.0 and abs(psi - q_psi) < tolerance))
    near = None
    if not held:
        grid = sonar.planar.grid  # a lower bound on the nearest point's horizontal distance:
        near = grid.near(north, east, reach)
        nearest = near.box_distance(north, east)  # the candidates' box
        if nearest > reach:
            far = min(nearest, grid.edge_distance(north, east, reach))
            held, quiet = True, _circle(far - reach, north, east)
    seabed = sonar.seabed
    reaches_seabed = False
    if seabed is not None:
        shallowest = fan.shallowest
        if shallowest is None:
            shallowest = shallowest_within(seabed, north, east, reach)
        gap = shallowest - z  # reach sin(..) <= reach: a gap beyond reach needs no sine
        reaches_seabed = gap <= reach and gap <= reach * math.sin(min(sonar.down + abs(theta),
                                                                      _HALF_PI))
    if held and not reaches_seabed:
        return _NOTHING, quiet
    fan_sonar = sonar if reaches_seabed else fan.open_water
    if near is not None and reach <= sonar.max_range:  # ping_3d on the candidates just asked
        contacts = ping_candidates(fan_sonar, near, north, east, z, psi, ping_pitch(theta), reach)
    else:
        contacts = ping_3d(fan_sonar, north, east, z, psi, pitch=ping_pitch(theta), max_range=reach)
    if not held and (not len(contacts) or contacts.point[0] < 0):  # no obstacle returned
        quiet = _learnt(sonar, north, east, psi, theta, reach)
    elif not held:
        quiet = NOT_QUIET
    return contacts, quiet


def _circle(radius: float, north: float, east: float) -> Quiet:
    """The zone within ``radius`` [m] (less the slack) of (north, east), any heading and pitch."""
    radius -= _SLACK
    return Quiet(north, east, 0.0, radius * radius if radius > 0.0 else -1.0, math.inf)


def _learnt(sonar: Sonar3D, north: float, east: float, psi: float, theta: float,
            reach: float) -> Quiet:
    """What a ping that returned no obstacle point proves, on the points' horizontal offsets:
    none within reach (a circle), or, level with wrapped bearings and the scan applied, every
    one within reach outside the scan by a margin (an abeam zone, as the planar ``_abeam``)."""
    planar = sonar.planar
    grid = planar.grid
    near = grid.near(north, east, reach)
    if not len(near.point):
        return NOT_QUIET
    d_north, d_east = near.north - north, near.east - east
    hyp2 = d_north * d_north + d_east * d_east
    in_range = hyp2 <= reach * reach
    edge = grid.edge_distance(north, east, reach)
    if not in_range.any():
        return _circle(min(math.sqrt(float(hyp2.min())), edge) - reach, north, east)
    if theta != 0.0 or not (planar.wrap_bearing and planar.apply_field_of_view
                            and planar.quiet_zones):
        return NOT_QUIET
    brg = np.arctan2(d_east[in_range], d_north[in_range]) - psi
    outside = np.abs(np.mod(brg + np.pi, 2.0 * np.pi) - np.pi) - planar.half_fov
    margin = float(outside.min())
    if not margin > 0.0:
        return NOT_QUIET
    beyond = hyp2[~in_range]
    far = min(math.sqrt(float(beyond.min())) if beyond.size else math.inf, edge)
    closest = math.sqrt(float(hyp2[in_range].min()))
    radius = min(far - reach, closest * math.sin(margin / 2.0)) - _SLACK
    if not radius > 0.0:
        return NOT_QUIET
    return Quiet(north, east, psi, radius * radius, margin / 2.0 - _SLACK)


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
