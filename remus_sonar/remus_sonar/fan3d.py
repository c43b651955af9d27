"""The 3-D forward-look fan: Chapter IV.B's 2-D fan given the vertical aperture of Chapter VI.B.

A ping sees every obstacle point (:func:`.world.sample_obstacles`) inside range, the horizontal
scan and the vertical aperture (cookie-cutter, as in 2-D), and the seabed where a lattice of
beams meets it. Each contact has a slant range [m], a bearing [rad, positive to starboard] and
an elevation [rad, positive UP above the sonar's horizontal plane]; the aperture spans
``+up`` to ``-down``. With a ``pitch`` [rad, NED, positive nose up] bearings and elevations are
measured in the pitched vehicle frame; without one, in the level frame, with the 2-D ping's own
bearing formula (so points at the sonar's depth give the 2-D ping's contacts to the bit).

Contacts are a separate :class:`Contacts3D`, not an ``elevation`` added to
:class:`.sonar.Contacts`: seabed returns have no obstacle point, and the 2-D path keeps its
three-array value and its cost. Depth is NED ``z``, positive down [m]. Scene and format:
docs/world.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .grid import Candidates
from .sonar import Contacts, Sonar, Sonar3DParams, SonarParams, quantise
from .world import Seabed

__all__ = ['Beams', 'Contacts3D', 'Sonar3D', 'Sonar3DParams', 'beam_directions', 'beam_lattice',
           'fan_angles', 'in_aperture', 'level_bearing', 'ping_3d', 'ping_candidates',
           'pose_trig', 'quantised']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
Trig = tuple[Any, Any, Any, Any]
"""``(cos psi, sin psi, cos theta, sin theta)``: floats for one ping, arrays for the batch."""


class Beams(NamedTuple):
    """The beams that meet the seabed, bearing-major, shape (m,) each: ``bearing`` [rad, port
    to starboard], ``elevation`` [rad, positive up, from +up down to -down] and the unit
    direction ``x, y, z`` in the vehicle frame (forward, starboard, down)."""

    bearing: FloatArray
    elevation: FloatArray
    x: FloatArray
    y: FloatArray
    z: FloatArray


def beam_lattice(half_fov: float, up: float, down: float, bearing_step: float,
                 elevation_step: float) -> Beams:
    """Beams at most ``bearing_step`` x ``elevation_step`` [rad] apart over the fan, edges
    included (a full circle without its repeated end)."""
    n_b = max(1, math.ceil(2.0 * half_fov / bearing_step - 1e-9))
    if 2.0 * half_fov >= 2.0 * math.pi - 1e-12:
        bearings = -math.pi + 2.0 * math.pi * np.arange(n_b) / n_b
    else:
        bearings = np.linspace(-half_fov, half_fov, n_b + 1)
    n_e = max(1, math.ceil((up + down) / elevation_step - 1e-9))
    grid_b, grid_e = np.meshgrid(bearings, np.linspace(up, -down, n_e + 1), indexing='ij')
    b, e = grid_b.ravel(), grid_e.ravel()
    return Beams(b, e, np.cos(e) * np.cos(b), np.cos(e) * np.sin(b), -np.sin(e))


@dataclass(frozen=True)
class Contacts3D:
    """The returns of one 3-D ping, obstacle points first (point order), then the seabed (beam
    order); shape (k,) each. ``range`` [m] is slant; ``bearing`` [rad, positive to starboard];
    ``elevation`` [rad, positive up]; ``point`` the obstacle point (-1 for the seabed) and
    ``beam`` the seabed beam (-1 for an obstacle point)."""

    range: FloatArray
    bearing: FloatArray
    elevation: FloatArray
    point: IntArray
    beam: IntArray

    @staticmethod
    def empty() -> 'Contacts3D':
        """A ping that saw nothing."""
        none = np.empty(0, dtype=np.intp)
        return Contacts3D(np.empty(0), np.empty(0), np.empty(0), none, none)

    def __len__(self) -> int:
        return int(self.range.shape[0])

    @property
    def seabed(self) -> npt.NDArray[np.bool_]:
        """True for seabed returns, shape (k,)."""
        return self.beam >= 0

    def obstacles(self) -> Contacts:
        """The obstacle contacts as 2-D :class:`.sonar.Contacts` (slant range, elevation dropped),
        for a 2-D consumer such as the avoidance law."""
        keep = self.point >= 0
        return Contacts(self.range[keep], self.bearing[keep], self.point[keep])


@dataclass(frozen=True)
class Sonar3D:
    """The 3-D fan compiled: the 2-D settings and point index (``planar``, over the points'
    north/east), each point's ``depth`` [m] (n,), the aperture ``up``/``down`` [rad, both
    positive for the thesis's +10/-30 deg], the elevation resolution [rad], the seabed beams,
    the seabed (None: open water) and the marching step [m] over a gridded seabed."""

    planar: Sonar
    depth: FloatArray
    up: float
    down: float
    elevation_resolution: float
    beams: Beams
    seabed: Seabed | None
    march_step: float
    points_depth: float | None = None
    """The depth [m] every obstacle point shares, to the bit and not -0.0 (a planar world
    given a depth), when the aperture holds the horizontal (up, down >= 0); else None."""

    @staticmethod
    def from_params(params: SonarParams, points: FloatArray, *, seabed: Seabed | None = None,
                    cell: float | None = None) -> 'Sonar3D':
        """Compile ``params`` (its ``fan3d`` block; degrees converted here) with obstacle
        ``points`` (shape (n, 3), NED ``[north, east, depth]`` [m]) and an optional ``seabed``;
        ``cell`` [m] is the index's cell, as in :meth:`.sonar.Sonar.from_params`."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        planar = Sonar.from_params(params, pts[:, :2], cell)
        f = params.fan3d
        up, down = math.radians(f.elevation_up_deg), math.radians(f.elevation_down_deg)
        beams = beam_lattice(planar.half_fov, up, down, math.radians(f.beam_bearing_step_deg),
                             math.radians(f.beam_elevation_step_deg))
        depth = np.ascontiguousarray(pts[:, 2])
        return Sonar3D(planar, depth, up, down, math.radians(f.elevation_resolution_deg), beams,
                       seabed, f.march_step, _shared_depth(depth, up, down))

    @property
    def max_range(self) -> float:
        """The sonar's range [m]."""
        return self.planar.max_range


def _shared_depth(depth: FloatArray, up: float, down: float) -> float | None:
    """:attr:`Sonar3D.points_depth` of points at ``depth`` (n,), aperture ``up``/``down``."""
    if not (len(depth) and up >= 0.0 and down >= 0.0):
        return None
    bits = depth.view(np.int64)
    first = float(depth[0])
    if not bool(np.all(bits == bits[0])) or (first == 0.0 and math.copysign(1.0, first) < 0.0):
        return None
    return first


def fan_angles(d_north: FloatArray, d_east: FloatArray, d_depth: FloatArray, hyp2: FloatArray,
               psi: Any, trig: Trig | None, wrap_bearing: bool) -> tuple[FloatArray, FloatArray]:
    """Bearing and elevation [rad] of offsets (point minus sonar, NED [m]; ``hyp2`` their
    horizontal squared length): level (``trig`` None) with the 2-D ping's bearing, else in the
    frame turned by ``psi`` and pitched by theta (``trig``). Elementwise; pose values are floats
    or arrays aligned with the offsets."""
    if trig is None:
        brg = level_bearing(d_north, d_east, psi, wrap_bearing)
        return brg, np.arctan2(-d_depth, np.sqrt(hyp2))
    c_psi, s_psi, c_th, s_th = trig
    x1 = c_psi * d_north + s_psi * d_east  # heading, then pitch: v_body = Ry(theta)' Rz(psi)' v
    y = c_psi * d_east - s_psi * d_north
    x = c_th * x1 - s_th * d_depth
    z = s_th * x1 + c_th * d_depth
    return np.arctan2(y, x), np.arctan2(-z, np.sqrt(x * x + y * y))


def level_bearing(d_north: FloatArray, d_east: FloatArray, psi: Any, wrap_bearing: bool
                  ) -> FloatArray:
    """Bearing [rad] of horizontal offsets from a level sonar at heading ``psi``: the 2-D ping's."""
    brg = np.arctan2(d_east, d_north) - psi  # Appendix A: atan2(..) - psi, as ping does
    if wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    return brg


def in_aperture(sonar: Sonar3D, bearing: FloatArray, elevation: FloatArray) -> npt.NDArray[np.bool_]:
    """Inside the horizontal scan (when the sonar applies it) and ``-down <= elevation <= up``."""
    inside = (elevation <= sonar.up) & (elevation >= -sonar.down)
    if sonar.planar.apply_field_of_view:
        inside &= np.abs(bearing) <= sonar.planar.half_fov
    return inside


def beam_directions(beams: Beams, trig: Trig) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The beams' unit directions in NED: v = Rz(psi) Ry(theta) v_body. Elementwise; ``trig``
    holds floats, or arrays that broadcast against the beams (batch: shape (runs, 1))."""
    c_psi, s_psi, c_th, s_th = trig
    x1 = c_th * beams.x + s_th * beams.z
    z1 = c_th * beams.z - s_th * beams.x
    return c_psi * x1 - s_psi * beams.y, s_psi * x1 + c_psi * beams.y, z1


def quantised(sonar: Sonar3D, rng: FloatArray, brg: FloatArray,
              elev: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Range, bearing and elevation rounded to the sonar's resolutions (none when 0)."""
    p = sonar.planar
    if p.range_resolution > 0.0:
        rng = quantise(rng, p.range_resolution)
    if p.bearing_resolution > 0.0:
        brg = quantise(brg, p.bearing_resolution)
    if sonar.elevation_resolution > 0.0:
        elev = quantise(elev, sonar.elevation_resolution)
    return rng, brg, elev


def pose_trig(psi: float, pitch: float | None) -> Trig:
    """``(cos psi, sin psi, cos theta, sin theta)`` with ``math``, level when ``pitch`` is None."""
    th = 0.0 if pitch is None else pitch
    return math.cos(psi), math.sin(psi), math.cos(th), math.sin(th)


_EMPTY = Contacts3D.empty()


def ping_3d(sonar: Sonar3D, north: float, east: float, depth: float, psi: float, *,
            pitch: float | None = None, max_range: float | None = None) -> Contacts3D:
    """Contacts seen from NED ``(north, east, depth)`` [m] at heading ``psi`` [rad] and
    ``pitch`` [rad, nose up; None: level]. ``max_range`` [m] narrows the scan, never widens it.

    Obstacle points: range <= reach, then the scan and the aperture (:func:`in_aperture`).
    Seabed: every beam's first meeting with it within reach (:meth:`.world.PlaneSeabed.ray_range`
    and siblings), reported at the beam's bearing and elevation. Remembers nothing.
    """
    reach = sonar.max_range if max_range is None else min(max_range, sonar.max_range)
    return ping_candidates(sonar, sonar.planar.grid.near(north, east, reach), north, east, depth,
                           psi, pitch, reach)


def ping_candidates(sonar: Sonar3D, near: Candidates, north: float, east: float, depth: float,
                    psi: float, pitch: float | None, reach: float) -> Contacts3D:
    """:func:`ping_3d` with its point index already asked: ``near`` is
    ``sonar.planar.grid.near(north, east, reach)`` and ``reach`` [m] at most the sonar's range."""
    dn, de = near.north - north, near.east - east
    hyp2 = dn * dn + de * de
    if pitch is None and depth == sonar.points_depth:  # a planar world flown at its depth
        rng, brg, elev, keep = _at_points_depth(sonar, dn, de, hyp2, psi, reach)
    else:
        dd = sonar.depth[near.point] - depth
        dist2 = hyp2 + dd * dd
        keep = (dist2 <= reach * reach).nonzero()[0]
        if keep.size == 0 and sonar.seabed is None:  # nothing in reach: common near a cell edge
            return _EMPTY
        brg, elev = fan_angles(dn[keep], de[keep], dd[keep], hyp2[keep], psi,
                               None if pitch is None else pose_trig(psi, pitch),
                               sonar.planar.wrap_bearing)
        seen = in_aperture(sonar, brg, elev).nonzero()[0]
        keep = keep[seen]
        rng, brg, elev = quantised(sonar, np.sqrt(dist2[keep]), brg[seen], elev[seen])
    if keep.size == 0 and sonar.seabed is None:  # all abeam, astern or out of the aperture
        return _EMPTY
    point = near.point[keep]
    if sonar.seabed is None:  # open water: obstacle returns only (no concatenation)
        return Contacts3D(rng, brg, elev, point, np.full(point.size, -1, dtype=np.intp))
    beam = np.empty(0, dtype=np.intp)
    if sonar.seabed is not None:
        d_n, d_e, d_d = beam_directions(sonar.beams, pose_trig(psi, pitch))
        r = sonar.seabed.ray_range(north, east, depth, d_n, d_e, d_d, reach, sonar.march_step)
        beam = np.isfinite(r).nonzero()[0]
        s_rng, s_brg, s_elev = quantised(sonar, r[beam], sonar.beams.bearing[beam],
                                         sonar.beams.elevation[beam])
        rng, brg, elev = (np.concatenate(p) for p in ((rng, s_rng), (brg, s_brg), (elev, s_elev)))
    return Contacts3D(rng, brg, elev,
                      np.concatenate([point, np.full(beam.size, -1, dtype=np.intp)]),
                      np.concatenate([np.full(point.size, -1, dtype=np.intp), beam]))


def _at_points_depth(sonar: Sonar3D, dn: FloatArray, de: FloatArray, hyp2: FloatArray, psi: float,
                     reach: float) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:
    """:func:`ping_3d`'s obstacle returns ``(range, bearing, elevation, candidate index)`` from a
    level sonar at :attr:`Sonar3D.points_depth`, to the bit: every depth offset is +0, so the
    slant range is the horizontal one (hyp2 + 0 * 0 = hyp2), every elevation atan2(-0, r) is
    -0.0 (and quantises to -0.0), inside an aperture with up, down >= 0: only the scan cuts."""
    keep = (hyp2 <= reach * reach).nonzero()[0]
    if keep.size == 0:
        return _EMPTY.range, _EMPTY.bearing, _EMPTY.elevation, keep
    planar = sonar.planar
    brg = level_bearing(dn[keep], de[keep], psi, planar.wrap_bearing)
    if planar.apply_field_of_view:
        seen = (np.abs(brg) <= planar.half_fov).nonzero()[0]
        keep, brg = keep[seen], brg[seen]
    rng = np.sqrt(hyp2[keep])
    if planar.range_resolution > 0.0:
        rng = quantise(rng, planar.range_resolution)
    if planar.bearing_resolution > 0.0:
        brg = quantise(brg, planar.bearing_resolution)
    return rng, brg, np.full(keep.size, -0.0), keep
