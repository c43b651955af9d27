"""Autopilot parameters as written in YAML: guidance, heading and depth control, avoidance, speed.

The shipped defaults are ``data/autopilot.yaml``; a scenario's ``autopilot:`` block and ROS
parameters override them key by key. Angles are degrees here, radians everywhere after
:mod:`remus_autopilot.autopilot` compiles them.
"""
from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal, Mapping

from remus_msgs_py.params import build, load_yaml, merge

from .range_rate import RangeRateParams

__all__ = ['AutopilotParams', 'AvoidanceParams', 'DepthControlParams', 'GuidanceParams',
           'HeadingParams', 'SpeedParams', 'VerticalAvoidanceParams', 'autopilot_from_mapping',
           'default_autopilot_data', 'load_autopilot']


@dataclass(frozen=True)
class GuidanceParams:
    """Line-of-sight guidance (Thesis eq. 42-45).

    ``look_ahead`` is the thesis's ``rabbit`` [m]; ``watch_radius`` W_R [m]. ``cross_track``
    selects the true perpendicular distance to the leg, or Appendix A's ``s * sin(dp)`` (the
    along-track distance to go times the sine of the LOS angle).
    """

    look_ahead: float
    watch_radius: float
    cross_track: Literal['perpendicular', 'appendix'] = 'perpendicular'

    def __post_init__(self) -> None:
        if self.look_ahead <= 0.0:
            raise ValueError(f'look_ahead must be > 0 m, got {self.look_ahead}')
        if self.watch_radius < 0.0:
            raise ValueError(f'watch_radius must be >= 0 m, got {self.watch_radius}')


@dataclass(frozen=True)
class HeadingParams:
    """Sliding-mode heading controller (Thesis eq. 38-41).

    ``poles`` [1/s] are placed on (A, B) of the vehicle model; exactly one must be zero, its left
    eigenvector is the sliding surface. ``heading_wrap`` picks proper wrapping of the heading
    error to (-pi, pi] or the appendix's (psi to +/-2 pi, then one subtraction of 2 pi).
    """

    poles: tuple[float, float, float]
    eta: float
    phi: float
    rudder_limit_deg: float
    r_com: float = 0.0
    heading_wrap: Literal['principal', 'appendix'] = 'principal'

    def __post_init__(self) -> None:
        if sum(1 for p in self.poles if p == 0.0) != 1:
            raise ValueError(f'poles must contain exactly one 0.0 (the sliding pole), got {list(self.poles)}')
        if any(p > 0.0 for p in self.poles):
            raise ValueError(f'poles must be <= 0 for stable sliding, got {list(self.poles)}')
        if self.phi <= 0.0:
            raise ValueError(f'phi must be > 0, got {self.phi}')
        if not 0.0 < self.rudder_limit_deg <= 90.0:
            raise ValueError(f'rudder_limit_deg must be in (0, 90], got {self.rudder_limit_deg}')


@dataclass(frozen=True)
class AvoidanceParams:
    """Fuzzy range x bearing obstacle avoidance (Thesis eq. 46-51).

    ``range_breakpoints`` [m] are zmf's (a, b): weight 1 closer than a, 0 beyond b.
    ``increase_weight`` = ``appendix`` reproduces the appendix flag that doubles both weights
    once two consecutive returns are closer than ``cluster_distance`` (compared with the
    *squared* distance, and never reset within a ping); ``off`` leaves it out.
    """

    enabled: bool
    bearing_center_deg: float
    bearing_shape_deg: float
    range_breakpoints: tuple[float, float]
    threshold: float
    max_heading_deg: float
    threshold_inclusive: bool = True
    increase_weight: Literal['off', 'appendix'] = 'off'
    cluster_distance: float = 0.0

    def __post_init__(self) -> None:
        a, b = self.range_breakpoints
        if not 0.0 <= a < b:
            raise ValueError(f'range_breakpoints must satisfy 0 <= a < b, got {[a, b]}')
        if self.bearing_shape_deg <= 0.0:
            raise ValueError(f'bearing_shape_deg must be > 0, got {self.bearing_shape_deg}')
        if not 0.0 <= self.threshold <= 1.0:
            raise ValueError(f'threshold must be in [0, 1], got {self.threshold}')


@dataclass(frozen=True)
class DepthControlParams:
    """Sliding-mode depth and altitude control (Healey and Lienard 1993; docs/depth-control.md).

    ``poles`` [1/s] are placed on the diving model: three for [q, theta, z] with heave w a
    disturbance (``heave: disturbance``, Healey and Lienard), four for [w, q, theta, z]
    (``heave: state``); exactly one is zero, its left eigenvector is the surface. ``mode`` is
    the command a waypoint without its own depth or altitude gets: ``depth`` [m] or
    ``altitude`` [m] above the seabed. The guard keeps the command at least ``min_depth`` [m]
    below the surface and ``min_altitude`` [m] above the seabed (the seabed wins).
    ``pitch_limit_deg`` bounds the pitch on the surface by clipping the depth error.
    """

    enabled: bool
    mode: Literal['depth', 'altitude']
    depth: float
    altitude: float
    min_depth: float
    min_altitude: float
    poles: tuple[float, ...]
    eta: float
    phi: float
    delta_s_limit_deg: float
    pitch_limit_deg: float
    heave: Literal['disturbance', 'state'] = 'disturbance'

    def __post_init__(self) -> None:
        n = 3 if self.heave == 'disturbance' else 4
        if len(self.poles) != n:
            raise ValueError(f'poles must have {n} values with heave {self.heave!r}, got {list(self.poles)}')
        if sum(1 for p in self.poles if p == 0.0) != 1:
            raise ValueError(f'poles must contain exactly one 0.0 (the sliding pole), got {list(self.poles)}')
        if any(p > 0.0 for p in self.poles):
            raise ValueError(f'poles must be <= 0 for stable sliding, got {list(self.poles)}')
        if self.eta <= 0.0 or self.phi <= 0.0:
            raise ValueError(f'eta and phi must be > 0, got eta={self.eta}, phi={self.phi}')
        if not 0.0 < self.delta_s_limit_deg <= 90.0:
            raise ValueError(f'delta_s_limit_deg must be in (0, 90], got {self.delta_s_limit_deg}')
        if not 0.0 < self.pitch_limit_deg < 90.0:
            raise ValueError(f'pitch_limit_deg must be in (0, 90), got {self.pitch_limit_deg}')
        if self.min_depth < 0.0 or self.min_altitude < 0.0:
            raise ValueError(f'min_depth and min_altitude must be >= 0 m, got {self.min_depth}, '
                             f'{self.min_altitude}')
        if self.depth < self.min_depth:
            raise ValueError(f'depth must be >= min_depth ({self.min_depth} m), got {self.depth}')
        if self.altitude < self.min_altitude:
            raise ValueError(f'altitude must be >= min_altitude ({self.min_altitude} m), got {self.altitude}')


@dataclass(frozen=True)
class VerticalAvoidanceParams:
    """Fuzzy range x elevation avoidance in the vertical plane and the over-or-around rule.

    Built like Thesis eq. 46-50 with elevation (positive up) in place of bearing: a gaussian
    elevation weight, the zmf range weight and, unless ``bearing_shape_deg`` is 0, the
    gaussian bearing weight, so that a contact abeam does not make the vehicle climb.
    ``max_depth_offset`` [m] is the climb at full weight (as pi/4 in eq. 48). Returns within
    ``seabed_band`` [m] of the seabed under the vehicle are the seabed, left to the altitude
    guard. The vehicle climbs over when every contact in the window is ``margin`` [m] below
    its best climb over the range to it; ``hysteresis`` [m] of the margin is forgiven once
    climbing. docs/depth-control.md gives the rule.
    """

    enabled: bool
    elevation_center_deg: float
    elevation_shape_deg: float
    bearing_shape_deg: float
    range_breakpoints: tuple[float, float]
    threshold: float
    max_depth_offset: float
    seabed_band: float
    margin: float
    hysteresis: float
    threshold_inclusive: bool = True

    def __post_init__(self) -> None:
        a, b = self.range_breakpoints
        if not 0.0 <= a < b:
            raise ValueError(f'range_breakpoints must satisfy 0 <= a < b, got {[a, b]}')
        if self.elevation_shape_deg <= 0.0:
            raise ValueError(f'elevation_shape_deg must be > 0, got {self.elevation_shape_deg}')
        if self.bearing_shape_deg < 0.0:
            raise ValueError(f'bearing_shape_deg must be >= 0 (0: not weighted), got {self.bearing_shape_deg}')
        if not 0.0 <= self.threshold <= 1.0:
            raise ValueError(f'threshold must be in [0, 1], got {self.threshold}')
        if self.max_depth_offset < 0.0 or self.seabed_band < 0.0 or self.margin < 0.0:
            raise ValueError(f'max_depth_offset, seabed_band and margin must be >= 0 m, got '
                             f'{self.max_depth_offset}, {self.seabed_band}, {self.margin}')
        if not 0.0 <= self.hysteresis <= self.margin:
            raise ValueError(f'hysteresis must be in [0, margin={self.margin}] m, got {self.hysteresis}')


@dataclass(frozen=True)
class SpeedParams:
    """Slow down while avoiding (Chapter VI.B's suggestion); off by default.

    The speed command falls linearly from the cruise speed to ``slow_fraction`` of it as
    |psi_oa| grows to ``full_psi_oa_deg`` or |z_oa| to ``full_z_oa`` [m], whichever is larger.
    """

    enabled: bool
    slow_fraction: float
    full_psi_oa_deg: float
    full_z_oa: float

    def __post_init__(self) -> None:
        if not 0.0 < self.slow_fraction <= 1.0:
            raise ValueError(f'slow_fraction must be in (0, 1], got {self.slow_fraction}')
        if self.full_psi_oa_deg <= 0.0 or self.full_z_oa <= 0.0:
            raise ValueError(f'full_psi_oa_deg and full_z_oa must be > 0, got '
                             f'{self.full_psi_oa_deg}, {self.full_z_oa}')


@dataclass(frozen=True)
class AutopilotParams:
    """Everything the autopilot needs besides the vehicle model and the mission.

    ``depth``, ``vertical_avoidance`` and ``speed`` are optional blocks (issue 11): absent
    (None) or ``enabled: false`` leaves the planar autopilot of the thesis unchanged.
    """

    guidance: GuidanceParams
    heading: HeadingParams
    avoidance: AvoidanceParams
    depth: DepthControlParams | None = None
    vertical_avoidance: VerticalAvoidanceParams | None = None
    speed: SpeedParams | None = None
    on_sonar_loss: Literal['keep_track', 'abort', 'slow'] = 'keep_track'
    """What to do while the contacts of a lost ping are held (:mod:`remus_autopilot.degraded`):
    steer the track without avoidance, abort the mission, or (3-D only) steer the track at
    ``speed.slow_fraction`` of the cruise speed."""
    range_rate: RangeRateParams | None = None
    """Contacts tracked ping to ping and the closing-contact avoidance option
    (:mod:`remus_autopilot.range_rate`, issue 12 item 8); None or ``enabled: false``: the thesis."""


def default_autopilot_data() -> dict[str, Any]:
    """The shipped autopilot defaults (``data/autopilot.yaml``) as a mapping."""
    ref = resources.files('remus_autopilot').joinpath('data', 'autopilot.yaml')
    with resources.as_file(ref) as path:
        return load_yaml(path)


def autopilot_from_mapping(data: Mapping[str, Any], source: str,
                           overrides: Mapping[str, Any] | None = None) -> AutopilotParams:
    """Build :class:`AutopilotParams` from ``data`` updated by ``overrides``."""
    return build(AutopilotParams, merge(data, overrides or {}), source)


def load_autopilot(path: Path | str | None = None,
                   overrides: Mapping[str, Any] | None = None) -> AutopilotParams:
    """Load autopilot parameters from ``path`` (the shipped defaults when None)."""
    if path is None:
        return autopilot_from_mapping(default_autopilot_data(), 'autopilot.yaml', overrides)
    return autopilot_from_mapping(load_yaml(path), str(path), overrides)
