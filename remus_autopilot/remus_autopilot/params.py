"""Autopilot parameters as written in YAML: guidance, sliding-mode heading and avoidance.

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

__all__ = ['AutopilotParams', 'AvoidanceParams', 'GuidanceParams', 'HeadingParams',
           'autopilot_from_mapping', 'default_autopilot_data', 'load_autopilot']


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
class AutopilotParams:
    """Everything the autopilot needs besides the vehicle model and the mission."""

    guidance: GuidanceParams
    heading: HeadingParams
    avoidance: AvoidanceParams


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
