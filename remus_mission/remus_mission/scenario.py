"""Scenario files: the start pose, the waypoints, the obstacles and every parameter override.

A scenario YAML is resolved in layers, each a plain mapping merged key by key:

1. each package's shipped defaults (vehicle, sonar, autopilot, dynamics),
2. the mode preset (``data/modes.yaml``: ``thesis`` reproduces Appendix A, ``corrected`` is the default),
3. the scenario's own ``vehicle:``, ``sonar:``, ``autopilot:``, ``dynamics:`` blocks,
4. overrides from the command line or ROS parameters.

The result is a frozen :class:`Scenario`; :func:`resolved_mapping` writes it back out in full,
which is what the ROS nodes of one run all load, so every process sees the same numbers.
Positions are NED metres (``north`` is the thesis's X); headings in the file are degrees.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal, Mapping

import numpy as np
import numpy.typing as npt

from remus_autopilot.params import AutopilotParams, default_autopilot_data
from remus_dynamics.params import DynamicsParams, VehicleParams, default_vehicle_data
from remus_msgs_py.params import ConfigError, build, load_yaml, merge, to_mapping
from remus_sonar.sonar import SonarParams, default_sonar_data

from .obstacles import Obstacle, ObstacleSpec, compile_obstacles

__all__ = ['Mode', 'Scenario', 'ScenarioFile', 'StartPose', 'Waypoint', 'builtin_scenarios',
           'find_scenario', 'load_scenario', 'resolved_mapping', 'scenario_from_mapping']

Mode = Literal['thesis', 'corrected']
OVERRIDE_BLOCKS = ('vehicle', 'sonar', 'autopilot', 'dynamics')


@dataclass(frozen=True)
class StartPose:
    """Initial state: NED position [m], heading ``psi_deg`` [deg], sway ``v`` [m/s], yaw rate ``r`` [rad/s]."""

    north: float
    east: float
    psi_deg: float
    v: float = 0.0
    r: float = 0.0


@dataclass(frozen=True)
class Waypoint:
    """A waypoint, NED [m]; ``watch_radius`` [m] overrides the autopilot's W_R when given."""

    north: float
    east: float
    watch_radius: float | None = None


@dataclass(frozen=True)
class CurrentSpec:
    """Water current in NED [m/s] (the thesis's Uc, Vc)."""

    north: float = 0.0
    east: float = 0.0


@dataclass(frozen=True)
class ScenarioFile:
    """The scenario keys other than the parameter override blocks, as written in the file."""

    name: str
    start: StartPose
    waypoints: tuple[Waypoint, ...]
    description: str = ''
    mode: Mode = 'corrected'
    obstacles: tuple[ObstacleSpec, ...] = ()
    dt: float = 0.0625
    duration: float = 1800.0
    current: CurrentSpec = CurrentSpec()
    obstacle_layout: Literal['grid', 'appendix'] = 'grid'
    vehicle_file: str | None = None

    def __post_init__(self) -> None:
        if not self.waypoints:
            raise ValueError('waypoints: expected at least one waypoint, got an empty list')
        if self.dt <= 0.0:
            raise ValueError(f'dt must be > 0 s, got {self.dt}')
        if self.duration <= 0.0:
            raise ValueError(f'duration must be > 0 s, got {self.duration}')


@dataclass(frozen=True)
class Scenario:
    """A fully resolved scenario: everything a run needs, SI units and radians."""

    name: str
    description: str
    mode: Mode
    source: str
    start: StartPose
    waypoints: tuple[Waypoint, ...]
    obstacles: tuple[Obstacle, ...]
    obstacle_specs: tuple[ObstacleSpec, ...]
    obstacle_layout: str
    dt: float
    duration: float
    current: CurrentSpec
    vehicle: VehicleParams
    sonar: SonarParams
    autopilot: AutopilotParams
    dynamics: DynamicsParams
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def psi0(self) -> float:
        """Initial heading [rad]."""
        return math.radians(self.start.psi_deg)

    @property
    def points(self) -> npt.NDArray[np.float64]:
        """All obstacle points stacked, shape (n, 2) NED [m], in obstacle order."""
        if not self.obstacles:
            return np.empty((0, 2))
        return np.vstack([o.points for o in self.obstacles])

    @property
    def point_owner(self) -> npt.NDArray[np.intp]:
        """Obstacle index of each row of :attr:`points`."""
        return np.concatenate([np.full(len(o.points), i, dtype=np.intp)
                               for i, o in enumerate(self.obstacles)] or [np.empty(0, np.intp)])


def _modes() -> dict[str, Any]:
    ref = resources.files('remus_mission').joinpath('data', 'modes.yaml')
    with resources.as_file(ref) as path:
        return load_yaml(path)


def _normalise(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    """Accept the short form ``[north, east]`` for waypoints (any other list is an error)."""
    out = dict(data)
    wps = out.get('waypoints')
    if isinstance(wps, list):
        for i, w in enumerate(wps):
            if isinstance(w, list) and len(w) != 2:
                raise ConfigError(source, f'waypoints[{i}]', f'expected [north, east] or '
                                  f'{{north: .., east: ..}}, got a list of {len(w)}: {w}')
        out['waypoints'] = [{'north': w[0], 'east': w[1]} if isinstance(w, list) else w for w in wps]
    return out


def scenario_from_mapping(data: Mapping[str, Any], source: str,
                          overrides: Mapping[str, Any] | None = None,
                          base_dir: Path | None = None) -> Scenario:
    """Resolve a scenario mapping (see the module docstring); errors name ``source`` and the field."""
    if not isinstance(data, Mapping):
        raise ConfigError(source, '', 'expected a mapping at top level')
    data = merge(data, overrides or {})
    blocks = {k: data.get(k, {}) for k in OVERRIDE_BLOCKS}
    for key, block in blocks.items():
        if not isinstance(block, Mapping):
            raise ConfigError(source, key, f'expected a mapping of overrides, got {type(block).__name__}')
    top = {k: v for k, v in _normalise(data, source).items() if k not in OVERRIDE_BLOCKS}
    mode = top.get('mode', 'corrected')
    presets = _modes()
    if mode not in presets:
        raise ConfigError(source, 'mode', f"expected one of {sorted(presets)}, got {mode!r}")
    preset = presets[mode]
    if 'obstacle_layout' in preset and 'obstacle_layout' not in top:
        top['obstacle_layout'] = preset['obstacle_layout']
    spec = build(ScenarioFile, top, source, also=OVERRIDE_BLOCKS)
    _check_legs(spec, source)
    vehicle = _vehicle(spec, blocks['vehicle'], preset.get('vehicle', {}), source, base_dir)
    sonar = build(SonarParams, _layers(default_sonar_data(), preset, blocks, 'sonar'), source, 'sonar')
    autopilot = build(AutopilotParams, _layers(default_autopilot_data(), preset, blocks, 'autopilot'),
                      source, 'autopilot')
    dynamics = build(DynamicsParams, _layers({}, preset, blocks, 'dynamics'), source, 'dynamics')
    return Scenario(
        name=spec.name, description=spec.description, mode=spec.mode, source=source,
        start=spec.start, waypoints=spec.waypoints,
        obstacles=compile_obstacles(spec.obstacles, spec.obstacle_layout),
        obstacle_specs=spec.obstacles, obstacle_layout=spec.obstacle_layout,
        dt=spec.dt, duration=spec.duration, current=spec.current, vehicle=vehicle, sonar=sonar,
        autopilot=autopilot, dynamics=dynamics)


def _check_legs(spec: ScenarioFile, source: str) -> None:
    """Refuse a waypoint that repeats the point before it: a leg of zero length has no track
    heading (the autopilot's :func:`remus_autopilot.guidance.make_track` refuses it too)."""
    previous = (spec.start.north, spec.start.east)
    for i, w in enumerate(spec.waypoints):
        if (w.north, w.east) == previous:
            before = 'the start' if i == 0 else f'waypoints[{i - 1}]'
            raise ConfigError(source, f'waypoints[{i}]', f'repeats {before} ({w.north}, {w.east}): '
                              'a leg needs a length')
        previous = (w.north, w.east)


def _layers(defaults: Mapping[str, Any], preset: Mapping[str, Any], blocks: Mapping[str, Any],
            key: str) -> dict[str, Any]:
    """Package defaults, then the mode preset, then the scenario's own block for ``key``."""
    return merge(merge(defaults, preset.get(key, {})), blocks[key])


def _vehicle(spec: ScenarioFile, block: Mapping[str, Any], preset: Mapping[str, Any], source: str,
             base_dir: Path | None) -> VehicleParams:
    if spec.vehicle_file is None:
        base = default_vehicle_data()
    else:
        path = Path(spec.vehicle_file)
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        try:
            base = load_yaml(path)
        except ConfigError as exc:
            raise ConfigError(source, 'vehicle_file', str(exc)) from None
        source = f'{source} (vehicle_file {path})'
    return build(VehicleParams, merge(merge(base, preset), block), source, 'vehicle')


def load_scenario(path: Path | str, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Load and resolve a scenario file; raises :class:`ConfigError` on any bad field."""
    path = Path(path)
    return scenario_from_mapping(load_yaml(path), str(path), overrides, base_dir=path.parent)


def builtin_scenarios() -> dict[str, Path]:
    """Names and paths of the scenarios shipped in ``remus_mission/scenarios``."""
    root = resources.files('remus_mission').joinpath('scenarios')
    return {Path(str(p)).stem: Path(str(p)) for p in sorted(root.iterdir(), key=str)
            if str(p).endswith('.yaml')}


def find_scenario(name_or_path: str | None) -> Path:
    """A built-in scenario by name, or a file path; ``None`` is the Appendix A mission."""
    if name_or_path is None:
        name_or_path = 'appendix_a'
    builtin = builtin_scenarios()
    if name_or_path in builtin:
        return builtin[name_or_path]
    path = Path(name_or_path)
    if not path.exists():
        known = ', '.join(builtin)
        raise ConfigError(name_or_path, '', f'no such scenario file or built-in scenario (built-in: {known})')
    return path


def resolved_mapping(s: Scenario) -> dict[str, Any]:
    """The fully resolved scenario as plain data; loading it back gives an equal :class:`Scenario`.

    Mode presets are already applied, so the result is written with its ``mode`` but every
    parameter explicit.
    """
    return {
        'name': s.name, 'description': s.description, 'mode': s.mode,
        'start': to_mapping(s.start),
        'waypoints': [to_mapping(w) for w in s.waypoints],
        'obstacles': [to_mapping(o) for o in s.obstacle_specs],
        'obstacle_layout': s.obstacle_layout,
        'dt': s.dt, 'duration': s.duration, 'current': to_mapping(s.current),
        'vehicle': to_mapping(s.vehicle), 'sonar': to_mapping(s.sonar),
        'autopilot': to_mapping(s.autopilot), 'dynamics': to_mapping(s.dynamics),
    }
