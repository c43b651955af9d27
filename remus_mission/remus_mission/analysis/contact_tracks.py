"""Moving obstacles on the track plot (issue 12, item 7): where each went during the run.

For each moving obstacle (:mod:`remus_sonar.motion`) the track plot gets the path of its points'
centre over the run's time span (dashed, in the obstacles' green) and its points where they
were at the vehicle's closest point of approach (:mod:`remus_mission.cpa`), labelled with the
CPA distance and time. A scenario without moving obstacles draws nothing more. Called from
:func:`remus_mission.analysis.plots` track axes; matplotlib is imported there.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ..cpa import closest_approach
from ..obstacles import points_at
from .runbase import Run

__all__ = ['draw_contact_tracks']


def draw_contact_tracks(ax: Any, run: Run) -> None:
    """Draw the moving obstacles of ``run``'s scenario on the track axes ``ax`` (east
    horizontal, north vertical)."""
    s = run.scenario
    if not s.moving:
        return
    t = np.asarray(run['t'], dtype=np.float64)
    north, east = np.asarray(run['north']), np.asarray(run['east'])
    times = np.linspace(float(t[0]), float(t[-1]), 200) if len(t) else np.zeros(1)
    for k, (o, m) in enumerate(zip(s.obstacles, s.obstacle_motions)):
        if m is None or len(o.points) == 0:
            continue
        centre = o.points.mean(axis=0) + m.displacements(times)
        ax.plot(centre[:, 1], centre[:, 0], ls=':', lw=0.9, color='green',
                label='moving obstacles' if k == _first_moving(s) else None)
        distance, when = closest_approach(o.points, m, t, north, east)
        if not np.isfinite(when):
            continue
        pts = points_at([o], [m], when)[0]
        ax.plot(pts[:, 1], pts[:, 0], 'h', mfc='none', color='green', ms=4)
        ax.annotate(f'{o.name}: CPA {distance:.1f} m at {when:.0f} s', (pts[0, 1], pts[0, 0]),
                    textcoords='offset points', xytext=(4, -10), fontsize=7, color='green')


def _first_moving(s: Any) -> int:
    return next(k for k, m in enumerate(s.obstacle_motions) if m is not None)
