"""Thesis-style plots of runs (Fodrea 2002, Figures 9-21), headless with matplotlib's Agg.

* track plot (Figures 9, 11, 13, 15, 17): east horizontal, north vertical, equal axes; the
  legs (red, as Appendix A draws them), waypoints with their watch circles, obstacle points
  (green hexagrams, the appendix's ``'gh'``), the vehicle track, and the sonar fan (a wedge of
  the field of view and the maximum range, 120 deg x 110 m) at a few instants: where each
  avoidance episode starts, else evenly spaced;
* time plot (Figures 10, 12, 14, 16, 18): rudder, heading and psi_oa in degrees against time,
  stacked in three panels (the thesis overlays them on one axis, where the +/-9 deg rudder
  is hard to read next to the heading);
* comparison (Figure 21): two runs overlaid on both;
* depth profile (3-D runs, issue 11): depth against the distance run, over the seabed under the
  vehicle (filled), with the depth command and the obstacle points within 5 m of the track
  (plan distance), depth down; the altitude on a second axis. Kind ``both`` adds it as a
  bottom row for a 3-D run; kind ``profile`` draws it alone. A 2-D run's figures are unchanged.

matplotlib is an optional extra, imported on first use only; without it :class:`PlotError`
says how to install it.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .contact_tracks import draw_contact_tracks
from .runs import Run

__all__ = ['PlotError', 'compare_figure', 'fan_times', 'run_figure', 'save_figure']

COLOURS = ('tab:blue', 'tab:orange', 'tab:purple', 'tab:brown')


class PlotError(RuntimeError):
    """Plotting is not possible (matplotlib missing); the message says what to install."""


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError:
        raise PlotError('plots need matplotlib, an optional extra: pip install matplotlib') from None
    matplotlib.use('Agg', force=True)
    import matplotlib.pyplot as plt
    return plt


def fan_times(run: Run, count: int = 4) -> list[float]:
    """Instants [s] for the sonar fan: the start of each avoidance episode (psi_oa becoming
    non-zero), at most ``count``; evenly spaced over the run when there are none."""
    t, active = run['t'], run['psi_oa'] != 0.0
    starts = np.flatnonzero(active & ~np.concatenate([[False], active[:-1]]))
    if starts.size:
        return [float(t[i]) for i in starts[:count]]
    return [float(v) for v in np.linspace(t[0], t[-1], count + 2)[1:-1]]


def _draw_scene(ax: Any, run: Run) -> None:
    """Legs, waypoints, watch circles and obstacles of ``run``'s scenario."""
    from matplotlib.patches import Circle
    s = run.scenario
    north = [s.start.north] + [w.north for w in s.waypoints]
    east = [s.start.east] + [w.east for w in s.waypoints]
    ax.plot(east, north, color='red', lw=0.8, ls='--', label='track')
    default_wr = s.autopilot.guidance.watch_radius
    for k, w in enumerate(s.waypoints):
        wr = default_wr if w.watch_radius is None else w.watch_radius
        ax.add_patch(Circle((w.east, w.north), wr, fill=False, color='red', lw=0.6))
        ax.annotate(str(k), (w.east, w.north), textcoords='offset points', xytext=(3, 3),
                    fontsize=7, color='red')
    ax.plot(east[1:], north[1:], 'o', color='red', ms=3, label='waypoints')
    ax.plot([s.start.east], [s.start.north], 's', color='black', ms=4, label='start')
    pts = s.world.points if s.vertical and s.world is not None else s.points
    if len(pts):
        ax.plot(pts[:, 1], pts[:, 0], 'h', color='green', ms=4, label='obstacles')
    draw_contact_tracks(ax, run)  # moving obstacles' tracks (issue 12); nothing without


def _draw_fans(ax: Any, run: Run, times: Sequence[float], colour: str) -> None:
    """The sonar's field of view as a wedge at each instant in ``times``."""
    from matplotlib.patches import Wedge
    sonar = run.scenario.sonar
    t = run['t']
    for when in times:
        i = int(np.clip(np.searchsorted(t, when), 0, len(t) - 1))
        centre = 90.0 - math.degrees(float(run['psi'][i]))  # plot angle: from east, counter-clockwise
        half = sonar.field_of_view_deg / 2.0
        ax.add_patch(Wedge((float(run['east'][i]), float(run['north'][i])), sonar.max_range,
                           centre - half, centre + half, color=colour, alpha=0.07, lw=0))
        ax.add_patch(Wedge((float(run['east'][i]), float(run['north'][i])), sonar.max_range,
                           centre - half, centre + half, fill=False, color=colour, alpha=0.35,
                           lw=0.5))
        ax.plot([run['east'][i]], [run['north'][i]], '^', color=colour, ms=4)


def _track_axes(ax: Any, runs: Sequence[Run], fans: int, zoom: bool) -> None:
    _draw_scene(ax, runs[0])
    for k, run in enumerate(runs):
        colour = COLOURS[k % len(COLOURS)]
        if fans:
            _draw_fans(ax, run, fan_times(run, fans), colour)
        ax.plot(run['east'], run['north'], color=colour, lw=1.0, label=run.label)
    ax.set_aspect('equal', adjustable='box')
    ax.set_xlabel('east Y [m]')
    ax.set_ylabel('north X [m]')
    ax.grid(True, lw=0.3)
    if zoom and len(runs[0].scenario.points):
        pts = runs[0].scenario.points
        lo, hi = pts.min(axis=0) - 25.0, pts.max(axis=0) + 25.0
        ax.set_xlim(lo[1], hi[1])
        ax.set_ylim(lo[0], hi[0])
    else:
        east = np.concatenate([r['east'] for r in runs])
        north = np.concatenate([r['north'] for r in runs])
        pad = 10.0
        ax.set_xlim(east.min() - pad, east.max() + pad)
        ax.set_ylim(north.min() - pad, north.max() + pad)
    ax.legend(fontsize=7, loc='best')


def _time_axes(axes: Sequence[Any], runs: Sequence[Run]) -> None:
    labels = (('rudder', 'rudder [deg]'), ('psi', 'heading [deg]'), ('psi_oa', 'psi_oa [deg]'))
    for ax, (col, label) in zip(axes, labels):
        for k, run in enumerate(runs):
            ax.plot(run['t'], np.degrees(run[col]), color=COLOURS[k % len(COLOURS)], lw=0.8,
                    label=run.label)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    limit = runs[0].scenario.autopilot.heading.rudder_limit_deg
    axes[0].axhline(limit, color='grey', lw=0.5, ls=':')
    axes[0].axhline(-limit, color='grey', lw=0.5, ls=':')
    axes[-1].set_xlabel('time [s]')
    if len(runs) > 1:
        axes[0].legend(fontsize=7, loc='best')


def _distance(run: Run) -> np.ndarray:
    """Distance run along the track [m], per row."""
    steps = np.hypot(np.diff(run['north']), np.diff(run['east']))
    return np.concatenate([[0.0], np.cumsum(steps)])


def _profile_axes(ax: Any, runs: Sequence[Run]) -> None:
    """Depth profile over the seabed (module docstring); only the 3-D runs of ``runs``."""
    shown = [r for r in runs if r.scenario.vertical]
    for k, run in enumerate(shown):
        colour = COLOURS[k % len(COLOURS)]
        dist = _distance(run)
        floor = run['seabed_depth']
        if k == 0 and np.isfinite(floor).any():
            bottom = float(np.nanmax(floor)) + 2.0
            ax.fill_between(dist, floor, bottom, color='tan', alpha=0.6, lw=0, label='seabed')
            ax.plot(dist, floor, color='saddlebrown', lw=0.8)
        if k == 0:
            ax.plot(dist, run['depth_command'], color='grey', lw=0.8, ls='--', label='depth command')
            world = run.scenario.world
            if world is not None and len(world.points):
                pos = np.column_stack([run['north'], run['east']])
                near, where = _points_near(pos, world.points[:, :2], 5.0)
                if near.size:
                    ax.plot(dist[where], world.points[near, 2], '.', color='green', ms=2,
                            label='obstacle points within 5 m')
        ax.plot(dist, run['z'], color=colour, lw=1.0, label=f'{run.label} depth')
    ax.invert_yaxis()
    ax.set_xlabel('distance run [m]')
    ax.set_ylabel('depth [m]')
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc='best')
    if shown and np.isfinite(shown[0]['altitude']).any():
        twin = ax.twinx()
        twin.plot(_distance(shown[0]), shown[0]['altitude'], color='tab:green', lw=0.6, alpha=0.7)
        twin.set_ylabel('altitude [m]', color='tab:green')


def _points_near(track: np.ndarray, points: np.ndarray, radius: float, chunk: int = 2048
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Indices of ``points`` (k, 2) within ``radius`` [m] of a row of ``track`` (n, 2), and
    the nearest row of each."""
    keep, rows = [], []
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk]
        d2 = ((p[:, None, :] - track[None, ::4, :]) ** 2).sum(axis=2)
        best = d2.argmin(axis=1)
        ok = d2[np.arange(len(p)), best] <= radius * radius
        keep.append(np.flatnonzero(ok) + start)
        rows.append(best[ok] * 4)
    return np.concatenate(keep), np.concatenate(rows)


def run_figure(run: Run, *, kind: str = 'both', fans: int = 4, zoom: bool = False,
               title: str | None = None) -> Any:
    """The figure of one run: ``kind`` 'track', 'time', 'both' (side by side; a 3-D run adds
    its depth profile below) or 'profile' (3-D runs only)."""
    return _figure([run], kind=kind, fans=fans, zoom=zoom, title=title)


def compare_figure(runs: Sequence[Run], *, kind: str = 'both', fans: int = 0, zoom: bool = True,
                   title: str | None = None) -> Any:
    """Runs overlaid (Figure 21); the first run's scenario draws the legs and obstacles."""
    return _figure(runs, kind=kind, fans=fans, zoom=zoom, title=title)


def _figure(runs: Sequence[Run], *, kind: str, fans: int, zoom: bool, title: str | None) -> Any:
    if kind not in ('track', 'time', 'both', 'profile'):
        raise ValueError(f"kind must be 'track', 'time', 'both' or 'profile', got {kind!r}")
    vertical = any(r.scenario.vertical for r in runs)
    if kind == 'profile' and not vertical:
        raise PlotError('--kind profile needs a 3-D run (a scenario with vertical: true)')
    plt = _pyplot()
    if kind == 'profile':
        fig, ax = plt.subplots(figsize=(10.0, 4.5))
        _profile_axes(ax, runs)
    elif kind == 'both' and vertical:
        fig = plt.figure(figsize=(14.0, 9.0))
        grid = fig.add_gridspec(4, 2, width_ratios=(1.15, 1.0), height_ratios=(1, 1, 1, 1.4))
        _track_axes(fig.add_subplot(grid[:3, 0]), runs, fans, zoom)
        first = fig.add_subplot(grid[0, 1])
        axes = [first] + [fig.add_subplot(grid[k, 1], sharex=first) for k in (1, 2)]
        _time_axes(axes, runs)
        _profile_axes(fig.add_subplot(grid[3, :]), runs)
    elif kind == 'track':
        fig, ax = plt.subplots(figsize=(7.5, 6.0))
        _track_axes(ax, runs, fans, zoom)
    elif kind == 'time':
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7.5, 6.0))
        _time_axes(axes, runs)
    else:
        fig = plt.figure(figsize=(14.0, 6.0))
        grid = fig.add_gridspec(3, 2, width_ratios=(1.15, 1.0))
        _track_axes(fig.add_subplot(grid[:, 0]), runs, fans, zoom)
        first = fig.add_subplot(grid[0, 1])
        axes = [first] + [fig.add_subplot(grid[k, 1], sharex=first) for k in (1, 2)]
        _time_axes(axes, runs)
    if title is None:
        s = runs[0].scenario
        title = (f'{s.name} ({s.mode} mode)' if len(runs) == 1 else
                 ' vs '.join(r.label for r in runs))
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def save_figure(fig: Any, path: Path | str, *, dpi: int = 110) -> Path:
    """Write ``fig`` as PNG (or whatever the suffix says) and release it."""
    plt = _pyplot()
    fig.savefig(str(path), dpi=dpi)
    plt.close(fig)
    return Path(path)
