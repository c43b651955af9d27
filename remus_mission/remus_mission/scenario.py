"""Scenario files: the start pose, the waypoints, the obstacles and every parameter override.

A scenario YAML is resolved in layers, each a plain mapping merged key by key:

1. each package's shipped defaults (vehicle, sonar, autopilot, dynamics),
2. the mode preset (``data/modes.yaml``: ``thesis`` reproduces Appendix A, ``corrected`` is the default),
3. the scenario's own ``vehicle:``, ``sonar:``, ``autopilot:``, ``dynamics:`` blocks,
4. overrides from the command line or ROS parameters.

The result is a frozen :class:`Scenario`; :func:`resolved_mapping` writes it back out in full,
which is what the ROS nodes of one run all load, so every process sees the same numbers.
Positions are NED metres (``north`` is the thesis's X); headings in the file are degrees.

**3-D scenarios.** ``vertical: true`` is the one switch (default false: the thesis's plane, every
result unchanged). It requires the vehicle's ``diving`` and ``surge`` blocks, the autopilot's
``depth`` block enabled and the sonar's ``fan3d`` enabled, and it allows: ``start.depth`` [m];
waypoints as ``{north, east, depth | altitude, speed}`` (``[north, east]`` still works; a
waypoint without depth or altitude takes the depth law's ``mode``); solid obstacles
(``{shape: point | box | cylinder, name, ...}``, :func:`remus_sonar.world.obstacle_from_mapping`)
beside the thesis clusters, which stand at the start depth; ``seabed:``
(:func:`remus_sonar.world.seabed_from_mapping`, a grid file relative to the scenario); and
``sample_spacing`` [m] between a shape's sampled points. A 2-D scenario carrying any of these is
refused, as are a seabed grid not covering the waypoints' area grown by the sonar range, a
depth waypoint at or below the seabed and a speed outside the vehicle's ``surge`` range.

**Moving obstacles** (issue 12, item 7): an ``obstacles`` entry may carry ``velocity: [vn, ve]``
[m/s] or ``track: {speed, waypoints}`` (:class:`remus_mission.obstacles.ObstacleSpec`,
:mod:`remus_sonar.motion`); the sonar pings it where it is at the ping's time. Planar scenarios
only, and not in ``remus-sim batch`` yet; a scenario without them resolves as before.

**Faults** (issue 13): ``faults:`` a list of spec strings (``sonar:blackout=60:120``, ...),
parsed by :mod:`remus_mission.faults` into :attr:`Scenario.faults`; none by default, and a
scenario without them resolves as before (docs/faults.md). A 3-D (vertical: true) scenario takes
the sonar faults only, and only it takes ``autopilot.on_sonar_loss: slow`` (faults.check_vertical).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, Literal, Mapping

import numpy as np
import numpy.typing as npt

from remus_autopilot.params import AutopilotParams, default_autopilot_data
from remus_dynamics.navigation import NavigationParams
from remus_dynamics.params import DynamicsParams, VehicleParams, default_vehicle_data
from remus_msgs_py.params import ConfigError, build, load_yaml, merge, to_mapping
from remus_sonar.motion import Motion, MovingPoints, moving_points
from remus_sonar.sonar import SonarParams, default_sonar_data
from remus_sonar.world import BoxObstacle, Shape, obstacle_from_mapping, seabed_from_mapping

from .faults import Faults, check_vertical, parse_faults
from .obstacles import Obstacle, ObstacleSpec, World, compile_obstacles, compile_world

__all__ = ['Mode', 'Scenario', 'ScenarioFile', 'StartPose', 'Waypoint', 'builtin_scenarios',
           'find_scenario', 'load_scenario', 'require_ideal_sonar', 'require_no_range_rate',
           'require_planar', 'require_true_navigation', 'resolved_mapping',
           'scenario_from_mapping']

Mode = Literal['thesis', 'corrected']
OVERRIDE_BLOCKS = ('vehicle', 'sonar', 'autopilot', 'dynamics', 'navigation')


@dataclass(frozen=True)
class StartPose:
    """Initial state: NED position [m], heading ``psi_deg`` [deg], sway ``v`` [m/s], yaw rate ``r`` [rad/s]."""

    north: float
    east: float
    psi_deg: float
    v: float = 0.0
    r: float = 0.0
    depth: float = 0.0


@dataclass(frozen=True)
class Waypoint:
    """A waypoint, NED [m]; ``watch_radius`` [m] overrides the autopilot's W_R when given.

    3-D only: ``depth`` [m, down] or ``altitude`` [m above the seabed] commanded on the leg to
    this waypoint, and its ``speed`` [m/s] (None: the vehicle's U_o).
    """

    north: float
    east: float
    watch_radius: float | None = None
    depth: float | None = None
    altitude: float | None = None
    speed: float | None = None

    def __post_init__(self) -> None:
        if self.depth is not None and self.altitude is not None:
            raise ValueError(f'give a depth or an altitude, not both (got depth {self.depth}, '
                             f'altitude {self.altitude})')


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
    vertical: bool = False
    sample_spacing: float = 1.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.waypoints:
            raise ValueError('waypoints: expected at least one waypoint, got an empty list')
        if self.dt <= 0.0:
            raise ValueError(f'dt must be > 0 s, got {self.dt}')
        if self.duration <= 0.0:
            raise ValueError(f'duration must be > 0 s, got {self.duration}')
        if not self.sample_spacing > 0.0:
            raise ValueError(f'sample_spacing must be > 0 m, got {self.sample_spacing}')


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
    vertical: bool = False
    world: World | None = None
    seabed_spec: Mapping[str, Any] | None = None
    sample_spacing: float = 1.0
    seed: int = 0
    """The seed of every random draw of the run (the realistic sonar's, remus_msgs_py.draws):
    with the step and the draw's purpose it fixes each draw, so two runs with one seed agree."""
    faults: Faults = Faults()
    """The ``faults:`` specs and the parameter blocks they give (:mod:`remus_mission.faults`);
    none by default."""
    navigation: NavigationParams = NavigationParams()
    """The ``navigation:`` block (:mod:`remus_dynamics.navigation`): off, the autopilot steers on
    the true position."""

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

    @property
    def point_target_strength(self) -> npt.NDArray[np.float64]:
        """Each obstacle point's ``target_strength`` [dB] from its obstacle, NaN where the
        obstacle gives none (the sonar's detection block's default then applies)."""
        ts = np.array([math.nan if o.target_strength is None else o.target_strength
                       for o in self.obstacle_specs] or [math.nan])
        return ts[self.point_owner] if len(self.obstacle_specs) else np.empty(0)

    @property
    def obstacle_motions(self) -> tuple[Motion | None, ...]:
        """How each obstacle moves (:mod:`remus_sonar.motion`), None for one that stands."""
        return tuple(o.motion for o in self.obstacle_specs)

    @property
    def moving(self) -> bool:
        """True when any obstacle moves."""
        return any(m is not None for m in self.obstacle_motions)

    def moving_points(self) -> MovingPoints | None:
        """The moving obstacles' points among :attr:`points` (None when none moves)."""
        motions = self.obstacle_motions
        moving = [m for m in motions if m is not None]
        index = np.cumsum([m is not None for m in motions]) - 1
        per_obstacle = np.where([m is not None for m in motions], index, -1).astype(np.intp)
        return moving_points(self.points, per_obstacle[self.point_owner] if len(motions)
                             else np.empty(0, np.intp), moving)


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
    faults = parse_faults(data.get('faults') or [], source)
    data = {k: v for k, v in data.items() if k != 'faults'}
    if data.get('vertical') is True:
        _refuse_moving_3d(data.get('obstacles'), source)
    data, shapes, seabed_data = _split_world(data, source)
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
    navigation = build(NavigationParams, _layers({}, preset, blocks, 'navigation'), source,
                       'navigation')
    obstacles = compile_obstacles(spec.obstacles, spec.obstacle_layout)
    scenario = Scenario(
        name=spec.name, description=spec.description, mode=spec.mode, source=source,
        start=spec.start, waypoints=spec.waypoints, obstacles=obstacles,
        obstacle_specs=spec.obstacles, obstacle_layout=spec.obstacle_layout,
        dt=spec.dt, duration=spec.duration, current=spec.current, vehicle=vehicle, sonar=sonar,
        autopilot=autopilot, dynamics=dynamics, seed=spec.seed,
        faults=faults.with_seed(spec.seed), navigation=navigation)
    if spec.vertical and navigation.enabled:
        raise ConfigError(source, 'navigation.enabled', 'the navigation estimate is planar so far '
                          '(docs/world.md); switch it off in a vertical scenario')
    check_vertical(faults.specs, autopilot.on_sonar_loss, source, vertical=spec.vertical)
    if not spec.vertical:
        _refuse_3d_keys(spec, shapes, seabed_data, source)
        return scenario
    seabed = (None if seabed_data is None else
              seabed_from_mapping(seabed_data, source, 'seabed', base_dir=base_dir))
    world = compile_world(obstacles, [sh for _, _, sh in shapes], [n for _, n, _ in shapes],
                          seabed, depth=spec.start.depth, spacing=spec.sample_spacing)
    scenario = replace(scenario, vertical=True, world=world, sample_spacing=spec.sample_spacing,
                       seabed_spec=_absolute_grid(seabed_data, base_dir))
    _check_vertical(scenario, source)
    return scenario


def _split_world(data: Mapping[str, Any], source: str
                 ) -> tuple[dict[str, Any], list[tuple[int, str, Shape]], Any]:
    """Take the solid shapes (``obstacles`` entries with a ``shape``: (index, name, shape)) and
    the ``seabed`` out of ``data``; the thesis clusters stay in ``obstacles``."""
    out = dict(data)
    seabed = out.pop('seabed', None)
    entries = out.get('obstacles')
    if not isinstance(entries, list) or not any(isinstance(e, Mapping) and 'shape' in e
                                                for e in entries):
        return out, [], seabed
    shapes, planar = [], []
    for i, e in enumerate(entries):
        if isinstance(e, Mapping) and 'shape' in e:
            body = {k: v for k, v in e.items() if k != 'name'}
            name = str(e.get('name') or f'obstacle {i + 1}')
            shapes.append((i, name, obstacle_from_mapping(body, source, f'obstacles[{i}]')))
        else:
            planar.append(e)
    out['obstacles'] = planar
    return out, shapes, seabed


def _refuse_moving_3d(entries: Any, source: str) -> None:
    """Moving obstacles are planar so far: a ``vertical: true`` file's ``obstacles[k]`` with a
    ``velocity`` or ``track`` is refused, naming it by its index in the file."""
    for k, e in enumerate(entries if isinstance(entries, list) else []):
        for key in ('velocity', 'track'):
            if isinstance(e, Mapping) and key in e:
                raise ConfigError(source, f'obstacles[{k}].{key}', 'moving obstacles are planar '
                                  'so far (docs/world.md); a vertical: true scenario takes none')


def _refuse_3d_keys(spec: ScenarioFile, shapes: list[tuple[int, str, Shape]], seabed: Any,
                    source: str) -> None:
    """A planar scenario carrying 3-D keys is refused: they would be silently ignored."""
    why = 'needs vertical: true (a 3-D scenario)'
    if shapes:
        raise ConfigError(source, f'obstacles[{shapes[0][0]}].shape', why)
    if seabed is not None:
        raise ConfigError(source, 'seabed', why)
    if spec.start.depth != 0.0:
        raise ConfigError(source, 'start.depth', why)
    for i, w in enumerate(spec.waypoints):
        for key in ('depth', 'altitude', 'speed'):
            if getattr(w, key) is not None:
                raise ConfigError(source, f'waypoints[{i}].{key}', why)


def _check_vertical(s: Scenario, source: str) -> None:
    """The blocks a 3-D scenario needs, the seabed's coverage, depths above it, speeds in range."""
    for block in ('detection', 'measurement', 'clutter', 'occlusion'):
        if getattr(s.sonar, block).enabled:
            raise ConfigError(source, f'sonar.{block}.enabled', 'the realistic sonar is planar so '
                              'far (docs/sonar-realism.md); switch it off in a vertical scenario')
    if s.sonar.latency:
        raise ConfigError(source, 'sonar.latency', 'the sonar latency is planar so far '
                          '(docs/sonar-realism.md); set it to 0 in a vertical scenario')
    if _range_rate_on(s):
        raise ConfigError(source, 'autopilot.range_rate.enabled', 'the range-rate option is planar '
                          'so far (docs/world.md); switch it off in a vertical scenario')
    if s.vehicle.diving is None or s.vehicle.surge is None:
        raise ConfigError(source, 'vehicle.diving' if s.vehicle.diving is None else 'vehicle.surge',
                          'vertical: true needs the vehicle\'s diving and surge blocks')
    if s.autopilot.depth is None or not s.autopilot.depth.enabled:
        raise ConfigError(source, 'autopilot.depth.enabled', 'vertical: true needs the depth law '
                          '(autopilot.depth with enabled: true)')
    if not s.sonar.fan3d.enabled:
        raise ConfigError(source, 'sonar.fan3d.enabled', 'vertical: true needs the 3-D sonar fan '
                          '(sonar.fan3d.enabled: true)')
    surge = s.vehicle.surge
    for i, w in enumerate(s.waypoints):
        if w.speed is not None and not surge.speed_min <= w.speed <= surge.speed_max:
            raise ConfigError(source, f'waypoints[{i}].speed', (
                f'{w.speed} m/s is outside the vehicle\'s speed range {surge.speed_min}..'
                f'{surge.speed_max} m/s (vehicle.surge.speed_min/speed_max)'))
    assert s.world is not None
    seabed = s.world.seabed
    if seabed is None:
        return
    north = [s.start.north] + [w.north for w in s.waypoints]
    east = [s.start.east] + [w.east for w in s.waypoints]
    grow = s.sonar.max_range
    try:
        seabed.require_covers(min(north) - grow, max(north) + grow, min(east) - grow,
                              max(east) + grow)
    except ConfigError as exc:
        raise ConfigError(source, 'seabed.grid', f'does not cover the waypoints\' area grown by '
                          f'the sonar range ({grow:g} m): {exc}') from None
    floor = float(seabed.depth_at(s.start.north, s.start.east))
    if not s.start.depth < floor:
        raise ConfigError(source, 'start.depth', f'{s.start.depth} m is at or below the seabed '
                          f'there ({floor:.2f} m)')
    for i, w in enumerate(s.waypoints):
        floor = float(seabed.depth_at(w.north, w.east))
        if w.depth is not None and not w.depth < floor:
            raise ConfigError(source, f'waypoints[{i}].depth', f'{w.depth} m is at or below the '
                              f'seabed at ({w.north}, {w.east}) ({floor:.2f} m)')


def _absolute_grid(seabed: Any, base_dir: Path | None) -> Mapping[str, Any] | None:
    """The seabed mapping with a grid file made absolute (the sidecar lives elsewhere)."""
    if not isinstance(seabed, Mapping) or 'grid' not in seabed:
        return seabed
    path = Path(str(seabed['grid']))
    if base_dir is not None and not path.is_absolute():
        path = base_dir / path
    return {**seabed, 'grid': str(path.resolve())}


def require_planar(s: Scenario, command: str) -> None:
    """Refuse a 3-D scenario where only the planar path exists yet (``remus-sim batch``): one
    ConfigError naming the scenario file and ``vertical``."""
    if s.vertical:
        raise ConfigError(s.source, 'vertical', f'3-D scenarios are not supported by remus-sim '
                          f'{command} yet (the batch core is planar); run them with remus-sim '
                          'local, run or run-batch')


def require_ideal_sonar(s: Scenario, command: str) -> None:
    """Refuse what the vectorised core (``remus-sim batch``) does not model yet: faults,
    moving obstacles and range rate, one ConfigError naming the first field switched on. The
    realistic sonar's four blocks (detection, measurement, clutter, occlusion) and the sonar's
    latency are in it (:mod:`remus_sonar.batch_realism`, :func:`remus_sonar.latency.take_runs`)."""
    if s.faults.enabled:  # issue 13: the vectorised core has no faults
        raise ConfigError(s.source, 'faults', f'faults are not in remus-sim {command} yet (its '
                          'vectorised core has none); run them with remus-sim local or run')
    if s.moving:
        raise ConfigError(s.source, _first_motion(s), f'moving obstacles are not in '
                          f'remus-sim {command} yet (its vectorised core culls fixed points); run '
                          'them with remus-sim local, run or run-batch')
    require_no_range_rate(s, command)


def require_true_navigation(s: Scenario, command: str) -> None:
    """Refuse the navigation estimate (issue 12, item 9) where it is not built yet: the
    vectorised batch core steers on the truth, so ``remus-sim batch`` would fly without it
    under its name."""
    if s.navigation.enabled:
        raise ConfigError(s.source, 'navigation.enabled', f'the navigation estimate is not in '
                          f'remus-sim {command} yet (its vectorised core steers on the true '
                          'position); run it with remus-sim local, run or run-batch')


def _range_rate_on(s: Scenario) -> bool:
    rr = s.autopilot.range_rate
    return rr is not None and rr.enabled


def require_no_range_rate(s: Scenario, command: str) -> None:
    """Refuse the range-rate avoidance option (issue 12, item 8) where it is not built yet:
    the vectorised batch core does not track contacts, so ``remus-sim batch`` would fly the
    thesis's law under the option's name."""
    if _range_rate_on(s):
        raise ConfigError(s.source, 'autopilot.range_rate.enabled', f'the range-rate option is '
                          f'not in remus-sim {command} yet (its vectorised core does not track '
                          'contacts); run it with remus-sim local, run or run-batch')


def _first_motion(s: Scenario) -> str:
    """The field of the first moving obstacle's motion, ``obstacles[k].velocity|track``."""
    k = next(i for i, m in enumerate(s.obstacle_motions) if m is not None)
    return f"obstacles[{k}].{'velocity' if s.obstacle_specs[k].velocity is not None else 'track'}"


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
    out = {
        'name': s.name, 'description': s.description, 'mode': s.mode,
        'start': _planar_keys(to_mapping(s.start), s.vertical, ('depth',)),
        'waypoints': [_planar_keys(to_mapping(w), s.vertical, ('depth', 'altitude', 'speed'))
                      for w in s.waypoints],
        'obstacles': [_without(to_mapping(o), _STANDING) for o in s.obstacle_specs],
        'obstacle_layout': s.obstacle_layout,
        'dt': s.dt, 'duration': s.duration, 'current': to_mapping(s.current),
        'vehicle': to_mapping(s.vehicle),
        'sonar': _without(to_mapping(s.sonar), _IDEAL_SONAR),
        'autopilot': to_mapping(s.autopilot), 'dynamics': to_mapping(s.dynamics),
    }
    if s.seed:
        out['seed'] = s.seed
    if s.faults.enabled:
        out['faults'] = list(s.faults.specs)
    if s.navigation != NavigationParams():
        out['navigation'] = to_mapping(s.navigation)
    if s.vertical:
        assert s.world is not None
        first = len(s.obstacle_specs)
        out['obstacles'] += [_shape_mapping(sh, name) for sh, name in
                             zip(s.world.shapes, s.world.names[first:])]
        out['vertical'] = True
        out['sample_spacing'] = s.sample_spacing
        if s.seabed_spec is not None:
            out['seabed'] = dict(s.seabed_spec)
    return out


_IDEAL_SONAR = {k: v for k, v in to_mapping(SonarParams(1.0, 1.0)).items()
                if k in ('detection', 'measurement', 'clutter', 'occlusion')}
"""The realistic sonar's blocks at their defaults (all off): left out of a resolved mapping, so
a scenario that uses none of them resolves as it did before they existed."""


_STANDING = {'target_strength': None, 'velocity': None, 'track': None}
"""An obstacle's optional keys at their defaults: left out, so it resolves as before they existed."""


def _without(d: dict[str, Any], defaults: Mapping[str, Any]) -> dict[str, Any]:
    """``d`` without the keys whose value is the one in ``defaults``."""
    return {k: v for k, v in d.items() if k not in defaults or v != defaults[k]}


def _planar_keys(d: dict[str, Any], vertical: bool, keys: tuple[str, ...]) -> dict[str, Any]:
    """A planar scenario's mapping without the 3-D keys (its resolved form is as before)."""
    return d if vertical else {k: v for k, v in d.items() if k not in keys}


def _shape_mapping(shape: Shape, name: str) -> dict[str, Any]:
    """A solid shape back as its YAML (a box's heading in degrees)."""
    kind = {'PointObstacle': 'point', 'BoxObstacle': 'box', 'CylinderObstacle': 'cylinder'}
    d: dict[str, Any] = {'shape': kind[type(shape).__name__], 'name': name, **to_mapping(shape)}
    if isinstance(shape, BoxObstacle):
        d['heading_deg'] = math.degrees(d.pop('heading'))
    return d
