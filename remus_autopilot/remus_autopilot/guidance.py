"""Line-of-sight guidance with a look-ahead point and the waypoint switching rule (Chapter III.D).

A :class:`Track` is the mission as legs: leg ``j`` runs from its origin (the start position for
``j = 0``, waypoint ``j - 1`` after) to waypoint ``j``. Positions are NED [m], angles radians.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Sequence

from remus_msgs_py.frames import wrap_angle

from .params import GuidanceParams

__all__ = ['LineOfSight', 'Track', 'line_of_sight', 'make_track', 'waypoint_reached']


@dataclass(frozen=True)
class Track:
    """Legs of a mission, precomputed: origins, ends, leg vectors, lengths and track headings.

    ``watch_radius[j]`` is waypoint j's watch radius W_R [m].
    """

    origin_north: tuple[float, ...]
    origin_east: tuple[float, ...]
    north: tuple[float, ...]
    east: tuple[float, ...]
    leg_north: tuple[float, ...]
    leg_east: tuple[float, ...]
    length: tuple[float, ...]
    psi_track: tuple[float, ...]
    watch_radius: tuple[float, ...]

    def __len__(self) -> int:
        return len(self.north)


def make_track(start: tuple[float, float], waypoints: Sequence[tuple[float, float]],
               watch_radius: Sequence[float]) -> Track:
    """Build a :class:`Track` from the start position and the waypoints (NED [m])."""
    if not waypoints:
        raise ValueError('a track needs at least one waypoint')
    if len(watch_radius) != len(waypoints):
        raise ValueError('watch_radius needs one value per waypoint')
    origins = [tuple(start)] + [tuple(w) for w in waypoints[:-1]]
    d_north = [w[0] - o[0] for w, o in zip(waypoints, origins)]
    d_east = [w[1] - o[1] for w, o in zip(waypoints, origins)]
    for k, (dn, de) in enumerate(zip(d_north, d_east)):
        if not (math.isfinite(dn) and math.isfinite(de)) or dn == de == 0.0:
            raise ValueError(f'leg {k + 1} from {origins[k]} to {tuple(waypoints[k])} has no '
                             f'finite, non-zero length (waypoints must be finite and differ '
                             f'from the point before them)')
    return Track(
        origin_north=tuple(float(o[0]) for o in origins),
        origin_east=tuple(float(o[1]) for o in origins),
        north=tuple(float(w[0]) for w in waypoints),
        east=tuple(float(w[1]) for w in waypoints),
        leg_north=tuple(float(d) for d in d_north),
        leg_east=tuple(float(d) for d in d_east),
        length=tuple(math.sqrt(dn ** 2 + de ** 2) for dn, de in zip(d_north, d_east)),
        psi_track=tuple(math.atan2(de, dn) for dn, de in zip(d_north, d_east)),  # Thesis eq. 43
        watch_radius=tuple(float(w) for w in watch_radius),
    )


class LineOfSight(NamedTuple):
    """Guidance quantities on leg ``j`` at one instant.

    ``to_go`` s: distance to go projected on the leg [m] (negative once past the waypoint);
    ``distance`` ss: straight-line distance to the waypoint [m]; ``cte``: cross-track error [m],
    negative when the vehicle is left (port side) of the leg; ``psi_track`` [rad].
    """

    to_go: float
    distance: float
    cte: float
    psi_track: float


def line_of_sight(track: Track, j: int, north: float, east: float,
                  params: GuidanceParams) -> LineOfSight:
    """Distance to go, range to the waypoint and cross-track error on leg ``j``.

    Mirrors Appendix A's operation order so the ``appendix`` cross-track choice is bit-faithful.
    """
    err_n = track.north[j] - north
    err_e = track.east[j] - east
    leg_n = track.leg_north[j]  # waypoint j minus its origin, as the appendix computes it
    leg_e = track.leg_east[j]
    length = track.length[j]
    to_go = (err_n * leg_n + err_e * leg_e) / length
    distance = math.sqrt(err_n ** 2 + err_e ** 2)
    if params.cross_track == 'appendix':
        dp = math.atan2(leg_e, leg_n) - math.atan2(err_e, err_n)
        if dp > math.pi:
            dp -= 2.0 * math.pi
        cte = to_go * math.sin(dp)  # Appendix A: s * sin(dp)
    else:
        cte = (err_n * leg_e - err_e * leg_n) / length  # perpendicular distance to the leg
    return LineOfSight(to_go, distance, cte, track.psi_track[j])


def heading_error(los: LineOfSight, psi: float, look_ahead: float, psi_oa: float,
                  wrap: str) -> float:
    """psi_tilde_LOS = psi_track - psi - atan(cte / look_ahead) + psi_oa (Thesis eq. 44, 51).

    ``wrap='principal'`` wraps to (-pi, pi]; ``'appendix'`` first reduces psi to within +/-2 pi
    and then subtracts 2 pi once if the error exceeds pi, as Appendix A does.
    """
    if wrap == 'appendix':
        psi_cont = psi
        while abs(psi_cont) > 2.0 * math.pi:
            psi_cont -= math.copysign(2.0 * math.pi, psi_cont)
        err = los.psi_track - psi_cont - math.atan2(los.cte, look_ahead) + psi_oa
        if abs(err) > math.pi:
            err = err - 2.0 * math.pi * err / abs(err)  # Appendix A's expression, kept verbatim
        return err
    return wrap_angle(los.psi_track - psi - math.atan2(los.cte, look_ahead) + psi_oa)


def waypoint_reached(track: Track, j: int, los: LineOfSight, look_ahead: float) -> bool:
    """Thesis eq. 45: inside the watch radius, past the waypoint, or closer than the look-ahead."""
    return los.distance <= track.watch_radius[j] or los.to_go < 0.0 or los.distance < look_ahead


__all__ += ['heading_error']
