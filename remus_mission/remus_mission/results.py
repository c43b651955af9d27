"""Turning a run into outputs: the summary, its text form, and the CSV time series.

The CSV has a header row of :data:`~remus_mission.runner.COLUMNS` (it starts
``t,north,east,psi,v,r,rudder,psi_oa,waypoint``), SI units and radians, one row per step, the
first row the initial state. Floats are written with 17 significant digits, so reading a CSV
back gives the same numbers bit for bit. A 3-D run's CSV has the same first columns, then
:data:`~remus_mission.runner3d.EXTRA_COLUMNS` (a 2-D reader keeps working); ``nan`` marks an
unknown altitude.
"""
from __future__ import annotations

import csv
import math
from array import array
from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import numpy.typing as npt

from remus_dynamics.navigation import estimate_track

from .metrics import RunMetrics, Track, compute_metrics, navigation_error
from .metrics3d import RunMetrics3D, Track3D, compute_metrics3d
from .runner import COLUMNS, RunLog
from .runner3d import COLUMNS3D
from .scenario import Scenario

__all__ = ['format_summary', 'format_summary3d', 'metrics_track', 'metrics_track3d', 'read_csv',
           'summarize', 'summarize3d', 'summarize_columns', 'summarize_columns3d', 'write_csv']

INT_COLUMNS = frozenset({'waypoint', 'in_window', 'decision', 'guarded'})


def metrics_track(s: Scenario) -> Track:
    """The parts of a scenario the metrics need."""
    return Track(start=(s.start.north, s.start.east),
                 waypoints=tuple((w.north, w.east) for w in s.waypoints),
                 obstacle_names=tuple(o.name for o in s.obstacles),
                 obstacle_points=tuple(o.points for o in s.obstacles),
                 hull_length=s.vehicle.length, hull_diameter=s.vehicle.diameter,
                 rudder_limit=math.radians(s.autopilot.heading.rudder_limit_deg),
                 motions=s.obstacle_motions if s.moving else ())


def metrics_track3d(s: Scenario) -> Track3D:
    """The parts of a 3-D scenario the 3-D metrics need (the planar track without obstacles)."""
    assert s.world is not None and s.autopilot.depth is not None
    planar = replace(metrics_track(s), obstacle_names=(), obstacle_points=())
    return Track3D(planar, s.world.names, s.world.points, s.world.owner, s.world.seabed,
                   math.radians(s.autopilot.depth.delta_s_limit_deg))


def summarize_columns3d(s: Scenario, cols: dict[str, npt.NDArray[np.float64]],
                        reached: Sequence[tuple[int, float]], completed: bool) -> RunMetrics3D:
    """3-D metrics of a run given as named columns (:data:`~.runner3d.COLUMNS3D`)."""
    return compute_metrics3d(metrics_track3d(s), cols, reached, completed)


def summarize3d(s: Scenario, log: RunLog) -> RunMetrics3D:
    """Metrics of an in-process 3-D run."""
    cols = {name: log.data[:, i] for i, name in enumerate(COLUMNS3D)}
    return summarize_columns3d(s, cols, log.reached, log.completed)


def summarize_columns(s: Scenario, cols: dict[str, npt.NDArray[np.float64]],
                      reached: Sequence[tuple[int, float]], completed: bool,
                      believed: npt.NDArray[np.float64] | None = None) -> RunMetrics:
    """Metrics of a run given as named columns (from a log, a CSV or a bag); with the
    navigation estimate, its error, the estimate rebuilt from the truth the columns hold
    (:func:`remus_dynamics.navigation.estimate_track`) unless the run gave it (``believed``)."""
    m = compute_metrics(metrics_track(s), cols['t'], cols['north'], cols['east'], cols['psi'],
                        cols['rudder'], cols['psi_oa'], cols['waypoint'], reached, completed)
    if not s.navigation.enabled:
        return m
    if believed is None:
        believed = estimate_track(s.navigation, s.seed, s.dt, s.vehicle.speed, cols['north'],
                                  cols['east'], cols['psi'], cols['v'])
    return replace(m, navigation_error=navigation_error(cols['north'], cols['east'], believed))


def summarize(s: Scenario, log: RunLog) -> RunMetrics:
    """Metrics of an in-process run."""
    cols = {name: log.data[:, i] for i, name in enumerate(COLUMNS)}
    return summarize_columns(s, cols, log.reached, log.completed, log.estimate)


def write_csv(path: Path, data: npt.NDArray[np.float64], columns: Sequence[str] = COLUMNS) -> None:
    """Write a run log; integer columns as integers, floats with 17 significant digits. A
    non-finite value in an integer column (a run whose state diverged) is written as a float
    (``nan``), so the log of a failed run is still written and read back."""
    is_int = [c in INT_COLUMNS for c in columns]
    with open(path, 'w', newline='', encoding='utf-8') as fh:
        out = csv.writer(fh)
        out.writerow(columns)
        for row in data:
            out.writerow([str(int(v)) if i and math.isfinite(v) else repr(float(v))
                          for v, i in zip(row, is_int)])


def read_csv(path: Path) -> dict[str, npt.NDArray[np.float64]]:
    """Read a run CSV into named columns; raises ValueError naming the file on bad content.
    Rows are parsed one at a time into packed doubles (8 bytes a value), so a 10-hour run's
    trajectory does not become millions of Python strings first (bench/bench_soak.py)."""
    values = array('d')
    with open(path, newline='', encoding='utf-8') as fh:
        reader = csv.reader(fh)
        header = next(reader, [])
        if header[:9] != list(COLUMNS[:9]):
            raise ValueError(f'{path}: not a remus-sim run CSV (expected a header starting '
                             f"{','.join(COLUMNS[:9])})")
        try:
            for row in reader:
                if len(row) != len(header):
                    raise ValueError(f'a row of {len(row)} fields under a header of {len(header)}')
                values.extend(map(float, row))
        except ValueError as exc:
            raise ValueError(f'{path}: bad number in the data rows ({exc})') from None
    data = np.frombuffer(values, dtype=np.float64).reshape(-1, len(header))
    return {name: data[:, i] for i, name in enumerate(header)}


def format_summary(s: Scenario, m: RunMetrics) -> str:
    """A short human-readable summary of :class:`RunMetrics`."""
    lines = [f'scenario {s.name} ({s.mode} mode)',
             f"outcome: {'completed' if m.completed else 'NOT completed'}"
             + (' with a COLLISION' if m.collision else '')
             + (f' in {m.mission_time:.4f} s' if m.mission_time is not None else
                f' after {m.duration:.4f} s'),
             f'waypoints reached: {len(m.waypoints)} of {m.waypoint_count}']
    lines += [f'  waypoint {i}: {t:.4f} s' for i, t in m.waypoints]
    lines.append(f'path length: {m.path_length:.1f} m')
    for name, c in zip(m.obstacles, m.clearance):
        lines.append(f'clearance to {name}: {c:.3f} m')
    lines.append(f"collision: {'YES' if m.collision else 'no'}")
    for j, (cmax, crms) in enumerate(zip(m.cte_max, m.cte_rms)):
        if cmax is not None:
            lines.append(f'leg {j}: cross-track max {cmax:.2f} m, rms {crms:.2f} m')
    lines.append(f'rudder reversals: {m.rudder_reversals}')
    lines.append(f'rudder saturated: {100 * m.saturated_fraction:.1f} % of the time')
    if m.psi_oa_max_time is not None:
        lines.append(f'max |psi_oa|: {math.degrees(m.psi_oa_max):.2f} deg at {m.psi_oa_max_time:.4f} s')
    return '\n'.join(lines)


def format_summary3d(s: Scenario, m: RunMetrics3D) -> str:
    """:func:`format_summary` of the planar part (its clearances are the 3-D hull's), then the
    vertical plane's lines."""
    lines = [format_summary(s, m.planar).replace('clearance to ', '3-D clearance (hull cylinder) to ')]
    for j, (emax, erms) in enumerate(zip(m.depth_error_max, m.depth_error_rms)):
        if emax is not None:
            lines.append(f'leg {j}: depth error max {emax:.2f} m, rms {erms:.2f} m')
    lines.append(f'depth: {m.min_depth:.2f} .. {m.max_depth:.2f} m')
    if m.min_altitude is not None:
        lines.append(f'min altitude: {m.min_altitude:.2f} m at {m.min_altitude_time:.4f} s')
    if m.seabed_clearance is not None:
        lines.append(f'seabed clearance (hull underside): {m.seabed_clearance:.2f} m')
    lines.append(f'max |pitch|: {math.degrees(m.max_pitch):.2f} deg at {m.max_pitch_time:.4f} s')
    lines.append(f'stern-plane reversals: {m.stern_plane_reversals}, at its limit '
                 f'{m.stern_plane_saturated_time:.2f} s')
    lines.append(f'vertical avoidance: over {m.over_time:.2f} s, around {m.around_time:.2f} s, '
                 f'altitude guard {m.guarded_time:.2f} s')
    return '\n'.join(lines)


def json_ready(value: Any) -> Any:
    """Replace non-finite floats by None so the summary is strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


__all__ += ['json_ready']


def degraded_json(s: Scenario, degraded: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The summary's ``degraded`` key (a list of ``{reason, t_start, t_end}``,
    :func:`remus_autopilot.degraded.degraded_intervals`) for a scenario with faults; nothing for
    one without, so its summary is as before."""
    if not s.faults.enabled:
        return {}
    return {'degraded': [dict(d) for d in degraded]}


def format_degraded(degraded: Sequence[Mapping[str, Any]]) -> str:
    """The degraded intervals as summary lines ('' when none): the first five, then a count."""
    lines = [f"degraded ({d['reason']}): {d['t_start']:.4f} .. {d['t_end']:.4f} s"
             for d in degraded[:5]]
    if len(degraded) > 5:
        total = sum(float(d['t_end']) - float(d['t_start']) for d in degraded)
        lines.append(f'  ... {len(degraded) - 5} more intervals, {total:.2f} s degraded in all')
    return '\n'.join(lines)


__all__ += ['degraded_json', 'format_degraded']
