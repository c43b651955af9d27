"""Avoidance episodes of a run: when the law reacted, which way, how far off track, how fast back.

An episode is a maximal run of steps with psi_oa != 0 (Thesis eq. 50 had contacts in its
window). For each, from the logged columns and the scenario:

* ``onset_range`` [m]: distance from the vehicle to the obstacle point that started it (the
  nearest point inside the sonar's field of view and the range weighting's zero point b, else
  the nearest point): a larger value is an earlier reaction; and that obstacle;
* ``turn``: the side the law first commands, from the sign of psi_oa summed over the first
  ``initiate`` seconds (the first pings may flicker): psi_oa > 0 raises the commanded
  heading, a turn to starboard (Thesis eq. 51, psi positive clockwise);
* ``passed_on``: the side of the vehicle the obstacle is on at closest approach ('starboard'
  means the vehicle went round it by the left);
* ``rudder_peak`` [rad] in the first ``initiate`` seconds and whether it reached the limit;
* ``offset`` [m]: the largest perpendicular distance from the active leg between the onset
  and ``settle`` seconds after closest approach (same leg only);
* ``regain_time`` [s]: from closest approach until the perpendicular distance is back under
  ``on_track`` m on the same leg (None if the leg ends first).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .runs import Run

__all__ = ['Episode', 'avoidance_episodes', 'perpendicular_cte', 'turn_rudder_peaks']

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Episode:
    """One avoidance episode (see the module docstring); times [s], distances [m], angles [rad]."""

    start: float
    end: float
    obstacle: str
    onset_range: float
    turn: str
    closest_time: float
    clearance: float
    passed_on: str
    rudder_peak: float
    saturated: bool
    offset: float
    regain_time: float | None


def perpendicular_cte(run: Run) -> FloatArray:
    """Signed perpendicular distance [m] from the active leg, negative to port (as guidance)."""
    s = run.scenario
    origins = [(s.start.north, s.start.east)] + [(w.north, w.east) for w in s.waypoints[:-1]]
    ends = [(w.north, w.east) for w in s.waypoints]
    j = run['waypoint'].astype(np.intp)
    o = np.array(origins)[j]
    w = np.array(ends)[j]
    leg = w - o
    length = np.hypot(leg[:, 0], leg[:, 1])
    err_n, err_e = w[:, 0] - run['north'], w[:, 1] - run['east']
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(length > 0, (err_n * leg[:, 1] - err_e * leg[:, 0]) / length, 0.0)


def avoidance_episodes(run: Run, *, initiate: float = 5.0, settle: float = 30.0,
                       on_track: float = 1.0) -> list[Episode]:
    """Every avoidance episode of ``run`` (module docstring); an empty list without obstacles."""
    pts = run.scenario.points
    if len(pts) == 0:
        return []
    owner = run.scenario.point_owner
    names = [o.name for o in run.scenario.obstacles]
    t, north, east, psi = run['t'], run['north'], run['east'], run['psi']
    rudder, psi_oa, leg = run['rudder'], run['psi_oa'], run['waypoint']
    cte = perpendicular_cte(run)
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    limit = math.radians(run.scenario.autopilot.heading.rudder_limit_deg)
    active = psi_oa != 0.0
    edges = np.diff(np.concatenate([[0], active.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    out = []
    half_fov = math.radians(run.scenario.sonar.field_of_view_deg) / 2.0
    reach = run.scenario.autopilot.avoidance.range_breakpoints[1]
    for a, b in zip(starts, stops):
        d0 = np.hypot(pts[:, 0] - north[a], pts[:, 1] - east[a])
        brg0 = np.arctan2(pts[:, 1] - east[a], pts[:, 0] - north[a]) - psi[a]
        brg0 = np.mod(brg0 + np.pi, 2.0 * np.pi) - np.pi
        seen = np.flatnonzero((np.abs(brg0) <= half_fov) & (d0 <= reach))
        k = int(seen[np.argmin(d0[seen])]) if seen.size else int(np.argmin(d0))
        mine = pts[owner == owner[k]]
        window = slice(a, min(len(t), b + 1 + int(settle / dt)))
        d = np.min(np.hypot(mine[None, :, 0] - north[window, None],
                            mine[None, :, 1] - east[window, None]), axis=1)
        c = a + int(np.argmin(d))
        nearest = mine[int(np.argmin(np.hypot(mine[:, 0] - north[c], mine[:, 1] - east[c])))]
        bearing = math.atan2(nearest[1] - east[c], nearest[0] - north[c]) - psi[c]
        bearing = math.remainder(bearing, 2.0 * math.pi)
        first = slice(a, min(len(t), a + 1 + int(initiate / dt)))
        peak = float(rudder[first][np.argmax(np.abs(rudder[first]))])
        same = leg[a:] == leg[a]
        span = np.flatnonzero(~same)
        leg_end = a + (int(span[0]) if span.size else len(t) - a)
        stop = min(leg_end, c + 1 + int(settle / dt))
        offset = float(np.max(np.abs(cte[a:stop]))) if stop > a else 0.0
        back = np.flatnonzero(np.abs(cte[c:leg_end]) < on_track)
        out.append(Episode(
            start=float(t[a]), end=float(t[b]), obstacle=names[int(owner[k])],
            onset_range=float(d0[k]), turn='starboard' if psi_oa[first].sum() > 0 else 'port',
            closest_time=float(t[c]), clearance=float(d[c - a]),
            passed_on='starboard' if bearing > 0 else 'port', rudder_peak=peak,
            saturated=abs(peak) >= limit * (1.0 - 1e-9), offset=offset,
            regain_time=float(t[c + int(back[0])] - t[c]) if back.size else None))
    return out


def turn_rudder_peaks(run: Run, *, initiate: float = 5.0) -> list[tuple[int, float]]:
    """For each waypoint switch: (new waypoint, largest |rudder| [rad] in the next ``initiate`` s)."""
    t, wp, rudder = run['t'], run['waypoint'], run['rudder']
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    out = []
    for i in np.flatnonzero(wp[1:] != wp[:-1]) + 1:
        seg = rudder[i:min(len(t), i + 1 + int(initiate / dt))]
        out.append((int(wp[i]), float(np.max(np.abs(seg)))))
    return out
