"""Per-node ROS parameters from one resolved scenario, written as ``--params-file`` YAML.

The launcher resolves the scenario once and gives each node exactly what it needs, under the
dotted names the node declares (see each package's ``node.py``), so the lower packages never
import :mod:`remus_mission`.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Literal, Sequence

import numpy as np

from remus_msgs_py.paramfile import params_file
from remus_msgs_py.params import dump_yaml, to_mapping
from remus_sonar.latency import latency_steps
from remus_sonar.motion import motion_json

from ..runner3d import build_autopilot_of, sonar_reach
from ..scenario import Scenario

__all__ = ['NODE_NAMES', 'node_args', 'node_parameters', 'startup_timeout', 'write_params_files']

NODE_NAMES = ('dynamics', 'sonar', 'autopilot', 'mission')
Mode = Literal['lockstep', 'realtime']


def node_args(remaps: Sequence[str], params: Sequence[str]) -> dict[str, tuple[str, ...]]:
    """``NODE:FROM:=TO`` remaps and ``NODE:NAME:=VALUE`` parameters to extra ``--ros-args`` per
    node (``-r FROM:=TO``, ``-p NAME:=VALUE``); ValueError naming the item that is neither."""
    out: dict[str, list[str]] = {}
    for flag, items in (('-r', remaps), ('-p', params)):
        for item in items:
            node, sep, rule = item.partition(':')
            if not sep or node not in NODE_NAMES or ':=' not in rule:
                raise ValueError(f"expected NODE:A:=B with NODE one of {', '.join(NODE_NAMES)}, got {item!r}")
            out.setdefault(node, []).extend([flag, rule])
    return {k: tuple(v) for k, v in out.items()}


def startup_timeout(timeout: float) -> float:
    """Seconds the dynamics waits for every peer before its first step, for a run whose silence
    timeout is ``timeout`` [s]: processes start at the same time, but on a busy CPU importing
    rclpy and numpy takes seconds."""
    return max(3.0 * timeout, 6.0)


def node_parameters(s: Scenario, *, scenario_file: Path, run_dir: Path, mode: Mode, rate: float,
                    participants: Sequence[str], timeout: float,
                    lagging: tuple[Sequence[str], int] = ((), 0),
                    own_autopilot: bool = True, clock_period: float = 0.0) -> dict[str, dict[str, Any]]:
    """Nested parameter mappings for each node in :data:`NODE_NAMES`.

    ``participants`` are the lockstep ack names the dynamics waits for (the mission node's
    ``mission`` when it is started, plus e.g. a recorder's); ``timeout`` [s] is the silence
    timeout (the autopilot's contacts timeout is half of it, so it reports first). ``lagging``
    names the participants that may fall behind and by how many steps.
    ``own_autopilot`` False (a foreign autopilot) stops the mission node waiting for the debug topic.
    ``clock_period`` [s] is the simulated time between /clock messages (0: every step).
    """
    vehicle = to_mapping(s.vehicle)
    pts = s.points
    out = {
        'dynamics': {
            'vehicle': vehicle, 'dynamics': to_mapping(s.dynamics),
            'dt': s.dt, 'duration': s.duration, 'mode': mode, 'rate': rate, 'clock_period': clock_period,
            'silence_timeout': timeout, 'skip_unsubscribed': set(participants) <= {'mission'},
            'run_dir': str(run_dir) if mode == 'realtime' else '',  # realtime.json (issue 13)
            'start': _planar_start(s), 'current': to_mapping(s.current),
            'lockstep': {'participants': list(participants), 'lagging': list(lagging[0]),
                         'lag': lagging[1], 'timeout': timeout,
                         'startup_timeout': startup_timeout(timeout)},
        },
        'sonar': {
            'use_sim_time': True, 'sonar': to_mapping(s.sonar),
            'skip_unsubscribed': set(participants) <= {'mission'},
            'obstacles': {'north': [float(v) for v in pts[:, 0]], 'east': [float(v) for v in pts[:, 1]]},
        },
        'autopilot': {
            'use_sim_time': True, 'autopilot': to_mapping(s.autopilot), 'vehicle': vehicle,
            'mode': mode, 'ping_period': s.sonar.ping_period, 'contacts_timeout': timeout / 2.0,
            'latency': latency_steps(s.sonar.latency, s.dt) * s.dt,  # whole steps (remus_sonar.latency)
            'watch_radius': [-1.0 if w.watch_radius is None else w.watch_radius for w in s.waypoints],
        },
        'mission': {
            'use_sim_time': True, 'scenario': str(scenario_file), 'run_dir': str(run_dir),
            'mode': mode, 'ack': 'mission' in participants, 'require_debug': own_autopilot,
        },
    }
    if s.vertical:
        _add_vertical(s, out)
    if s.sonar.realism.enabled:  # its draws are keyed on the seed and the step t / dt
        ts = np.where(np.isnan(s.point_target_strength), s.sonar.detection.target_strength,
                      s.point_target_strength)
        out['sonar'].update(seed=s.seed, dt=s.dt)
        out['sonar']['obstacles']['target_strength'] = [float(v) for v in ts]
    moving = s.moving_points()
    if moving is not None:  # issue 12: the sonar places them at the step time t = i dt
        out['sonar'].update(dt=s.dt)
        out['sonar']['obstacles']['motion'] = motion_json(moving)
    _add_faults(s, out, mode)
    if s.navigation.enabled:  # issue 12: the dynamics estimates, the autopilot steers on it
        out['dynamics'].update(navigation=to_mapping(s.navigation), seed=s.seed)
        out['autopilot']['state_input'] = 'estimate'
    return out


def _add_faults(s: Scenario, params: dict[str, dict[str, Any]], mode: Mode) -> None:
    """The scenario's faults (issue 13) as the sonar's and the dynamics' ``faults.*`` (the
    autopilot's ``on_sonar_loss`` is in its ``autopilot`` block); nothing without faults, so a
    run without them has exactly the parameters it had."""
    if s.faults.sonar.enabled:
        params['sonar'].update(seed=s.seed, dt=s.dt, mode=mode,
                               faults={'blackout': [float(v) for v in s.faults.sonar.blackout],
                                       'dropout': float(s.faults.sonar.dropout)})
    if s.faults.rudder.enabled:
        params['dynamics']['faults'] = to_mapping(s.faults.rudder)


def _add_vertical(s: Scenario, params: dict[str, dict[str, Any]]) -> None:
    """A 3-D scenario's extra parameters (a planar run's are exactly as before): the start depth,
    the world (points with depth, the seabed as JSON, the ping reach), the per-leg depth,
    altitude and speed (negative: none)."""
    assert s.world is not None
    seabed = json.dumps(dict(s.seabed_spec)) if s.seabed_spec is not None else ''
    pts = s.world.points
    params['dynamics'].update(vertical=True, start=to_mapping(s.start))
    params['sonar'].update(vertical=True, seabed=seabed, reach=sonar_reach(s, build_autopilot_of(s)),
                           obstacles={'north': [float(v) for v in pts[:, 0]],
                                      'east': [float(v) for v in pts[:, 1]],
                                      'depth': [float(v) for v in pts[:, 2]]})

    def legs(values: list[float | None]) -> list[float]:
        return [-1.0 if v is None else float(v) for v in values]

    params['autopilot'].update(vertical=True, seabed=seabed,
                               waypoint_depth=legs([w.depth for w in s.waypoints]),
                               waypoint_altitude=legs([w.altitude for w in s.waypoints]),
                               waypoint_speed=legs([w.speed for w in s.waypoints]))


def write_params_files(params: dict[str, dict[str, Any]], folder: Path) -> dict[str, Path]:
    """Write ``<node>.params.yaml`` for each node into ``folder``; return the paths."""
    out = {}
    for name, mapping in params.items():
        path = folder / f'{name}.params.yaml'
        path.write_text(dump_yaml(params_file('/**', mapping)), encoding='utf-8')
        out[name] = path
    return out


def _planar_start(s: Scenario) -> dict[str, Any]:
    """The start pose a planar run's dynamics node takes: every field but the 3-D ``depth``
    (a 3-D run's, :func:`_add_vertical`, has it too)."""
    return {k: v for k, v in to_mapping(s.start).items() if k != 'depth'}
