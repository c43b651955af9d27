"""The sonar window of :func:`.sonar.ping` for many vehicles at once.

The input is a flat list of candidate (run, point) pairs, sorted by run then point order, with
the offsets from each run's vehicle to its point; the output is the contacts of every run's
ping in the same order, as :func:`.sonar.ping` returns them run by run. Same steps in the same
order: range mask, bearing (Appendix A: atan2(..) - psi), wrap, field of view, quantisation
(with :func:`.sonar.quantise` itself, one formula for both). :func:`batch_ping_real` is
:func:`.sonar.ping_real` of every run: the exact window, :mod:`.batch_realism`, then the same
wrap and quantisation.

:func:`batch_ping_3d` is the same for :func:`.fan3d.ping_3d`, calling its elementwise steps.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from .batch_realism import BatchRealism, PoissonTable, RealismSwitches, batch_sense
from .fan3d import Sonar3D, beam_directions, fan_angles, in_aperture, quantised
from .sonar import quantise

__all__ = ['PairContacts', 'PairContacts3D', 'batch_ping', 'batch_ping_3d', 'batch_ping_real',
           'batch_window']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


class PairContacts(NamedTuple):
    """Contacts of many pings: ``run`` (k,) owns each ``range`` [m] and ``bearing`` [rad]."""

    run: IntArray
    range: FloatArray
    bearing: FloatArray


def batch_window(run: IntArray, d_north: FloatArray, d_east: FloatArray, dist2: FloatArray,
                 psi: FloatArray, reach: FloatArray, half_fov: FloatArray, *,
                 wrap_bearing: bool, apply_field_of_view: bool
                 ) -> tuple[IntArray, IntArray, FloatArray, FloatArray]:
    """The exact returns of every run's ping (:func:`batch_ping` before quantisation): the pair
    indices kept, their runs, ranges [m] and bearings [rad], in the pairs' order."""
    r = reach[run]
    idx = np.flatnonzero(dist2 <= r * r)
    run = run[idx]
    rng = np.sqrt(dist2[idx])
    if idx.size == 0:
        return idx, run, rng, rng
    brg = np.arctan2(d_east[idx], d_north[idx]) - psi[run]  # Appendix A: atan2(..) - psi
    if wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    if apply_field_of_view:
        keep = np.abs(brg) <= half_fov[run]  # = (|brg| - half_fov <= 0), as ping tests it
        idx, run, rng, brg = idx[keep], run[keep], rng[keep], brg[keep]
    return idx, run, rng, brg


def batch_ping(run: IntArray, d_north: FloatArray, d_east: FloatArray, dist2: FloatArray,
               psi: FloatArray, reach: FloatArray, half_fov: FloatArray,
               range_resolution: FloatArray, bearing_resolution: FloatArray, *,
               wrap_bearing: bool, apply_field_of_view: bool, quantise_range: bool,
               quantise_bearing: bool) -> PairContacts:
    """Ping of every run from its pose over its candidate pairs.

    Pairs: ``run``, ``d_north``/``d_east`` [m] (point minus vehicle) and ``dist2`` [m^2], shape
    (k,). Per run, shape (n,): heading ``psi`` [rad], ``reach`` [m], ``half_fov`` [rad] and the
    resolutions; the switches are the fleet's :class:`.sonar.Sonar` flags (a resolution > 0).
    """
    idx, run, rng, brg = batch_window(run, d_north, d_east, dist2, psi, reach, half_fov,
                                      wrap_bearing=wrap_bearing,
                                      apply_field_of_view=apply_field_of_view)
    if idx.size == 0:
        return PairContacts(run, rng, brg)
    return _quantised(run, rng, brg, range_resolution, bearing_resolution,
                      quantise_range=quantise_range, quantise_bearing=quantise_bearing)


def _quantised(run: IntArray, rng: FloatArray, brg: FloatArray, range_resolution: FloatArray,
               bearing_resolution: FloatArray, *, quantise_range: bool,
               quantise_bearing: bool) -> PairContacts:
    if quantise_range:
        rng = quantise(rng, range_resolution[run])
    if quantise_bearing:
        brg = quantise(brg, bearing_resolution[run])
    return PairContacts(run, rng, brg)


def batch_ping_real(switches: RealismSwitches, rp: BatchRealism, keys: npt.NDArray[np.uint64],
                    step: int, run: IntArray, point: IntArray, d_north: FloatArray,
                    d_east: FloatArray, dist2: FloatArray, psi: FloatArray, reach: FloatArray,
                    ts: FloatArray, range_resolution: FloatArray,
                    bearing_resolution: FloatArray, *, wrap_bearing: bool,
                    apply_field_of_view: bool, quantise_range: bool, quantise_bearing: bool,
                    clutter: PoissonTable | None = None,
                    clutter_reach: FloatArray | None = None) -> PairContacts:
    """:func:`.sonar.ping_real` of every run at simulation ``step``: the exact window over the
    pairs (``point``: each pair's obstacle point, ``ts`` (n, p) each run's point target
    strengths [dB]), :func:`.batch_realism.batch_sense` with each run's seed ``keys``
    (:func:`remus_msgs_py.draws.seed_keys`; and the runs'
    ``clutter`` count table; ``clutter_reach``: see :func:`.batch_realism.batch_sense`), then
    wrap and quantisation as the scalar ping does them. ``reach`` must include
    :func:`.realism.noise_reach`, as the runner's does."""
    idx, run, rng, brg = batch_window(run, d_north, d_east, dist2, psi, reach, rp.half_fov,
                                      wrap_bearing=wrap_bearing,
                                      apply_field_of_view=apply_field_of_view)
    pt = point[idx]
    run, rng, brg = batch_sense(switches, rp, keys, step, run, rng, brg, pt, ts[run, pt], clutter,
                                clutter_reach)
    if run.size == 0:
        return PairContacts(run, rng, brg)
    if wrap_bearing:
        brg = np.mod(brg + np.pi, 2.0 * np.pi) - np.pi
    return _quantised(run, rng, brg, range_resolution, bearing_resolution,
                      quantise_range=quantise_range, quantise_bearing=quantise_bearing)


class PairContacts3D(NamedTuple):
    """Contacts of many 3-D pings, shape (k,) each, run by run as :func:`.fan3d.ping_3d` returns
    them (obstacle points, then seabed beams): ``run``, ``range`` [m], ``bearing`` [rad],
    ``elevation`` [rad, positive up], ``point`` (-1: seabed) and ``beam`` (-1: obstacle)."""

    run: IntArray
    range: FloatArray
    bearing: FloatArray
    elevation: FloatArray
    point: IntArray
    beam: IntArray


def batch_ping_3d(sonar: Sonar3D, north: FloatArray, east: FloatArray, depth: FloatArray,
                  psi: FloatArray, *, pitch: FloatArray | None = None,
                  max_range: FloatArray | None = None,
                  pairs: tuple[IntArray, IntArray] | None = None) -> PairContacts3D:
    """:func:`.fan3d.ping_3d` of every run (pose arrays of shape (n,); ``pitch`` None: all
    level) over one shared sonar, world and seabed, with the same elementwise steps (pose
    trigonometry with ``math``, as the scalar ping), so each run's contacts equal its ping's.

    ``pairs`` are candidate ``(run, point)`` index arrays sorted by run then point (a cull, as
    the 2-D batch takes); None pairs every point with every run. Cost: the seabed is marched
    over runs x beams rays at once.
    """
    n = len(north)
    reach = (np.full(n, sonar.max_range) if max_range is None
             else np.minimum(max_range, sonar.max_range))
    th = np.zeros(n) if pitch is None else np.asarray(pitch, dtype=np.float64)
    # the pose's trigonometry only where it is used: a pitched ping or the seabed's beams
    trig = (tuple(np.array([f(a) for a in angles]) for f, angles in
                  ((math.cos, psi), (math.sin, psi), (math.cos, th), (math.sin, th)))
            if pitch is not None or sonar.seabed is not None else ())
    if pairs is None:
        k = len(sonar.depth)
        pairs = (np.repeat(np.arange(n, dtype=np.intp), k), np.tile(np.arange(k, dtype=np.intp), n))
    run, point = pairs
    dn = sonar.planar.grid.north[point] - north[run]
    de = sonar.planar.grid.east[point] - east[run]
    dd = sonar.depth[point] - depth[run]
    hyp2 = dn * dn + de * de
    dist2 = hyp2 + dd * dd
    r = reach[run]
    keep = np.flatnonzero(dist2 <= r * r)
    run, point = run[keep], point[keep]
    pose = None if pitch is None else (trig[0][run], trig[1][run], trig[2][run], trig[3][run])
    brg, elev = fan_angles(dn[keep], de[keep], dd[keep], hyp2[keep], psi[run], pose,
                           sonar.planar.wrap_bearing)
    seen = np.flatnonzero(in_aperture(sonar, brg, elev))
    run, point = run[seen], point[seen]
    rng, brg, elev = quantised(sonar, np.sqrt(dist2[keep][seen]), brg[seen], elev[seen])
    beam = np.full(run.size, -1, dtype=np.intp)
    if sonar.seabed is not None:
        m = sonar.beams.bearing.size
        d_n, d_e, d_d = beam_directions(sonar.beams, tuple(t[:, None] for t in trig))  # type: ignore[arg-type]
        hit = sonar.seabed.ray_range(north[:, None], east[:, None], depth[:, None], d_n, d_e, d_d,
                                     reach[:, None], sonar.march_step).ravel()
        flat = np.flatnonzero(np.isfinite(hit))
        s_beam = (flat % m).astype(np.intp)
        s_rng, s_brg, s_elev = quantised(sonar, hit[flat], sonar.beams.bearing[s_beam],
                                         sonar.beams.elevation[s_beam])
        order = np.argsort(np.concatenate([run, flat // m]), kind='stable')
        run = np.concatenate([run, (flat // m).astype(np.intp)])[order]
        rng, brg, elev = (np.concatenate(p)[order] for p in ((rng, s_rng), (brg, s_brg),
                                                               (elev, s_elev)))
        point = np.concatenate([point, np.full(flat.size, -1, dtype=np.intp)])[order]
        beam = np.concatenate([beam, s_beam])[order]
    return PairContacts3D(run, rng, brg, elev, point, beam)
