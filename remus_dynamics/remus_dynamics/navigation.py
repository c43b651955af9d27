"""The vehicle's navigation estimate: what it believes its position is (issue 12, item 9).

Fodrea (2002), Ch. VI.B: "errors in vehicle position and sensory information must be taken
into account", with the REMUS's 2-3 m of position error from its transponder cross-fixes. The
autopilot steers on this estimate, while the dynamics, the sonar's geometry and the metrics keep
the truth.

* **Dead reckoning.** Between fixes the estimate integrates the vehicle's measured motion:
  ``p += dt (u_m (cos psi_m, sin psi_m) + v (-sin psi_m, cos psi_m))``, with the surge
  ``u_m = u + speed_bias + speed_noise N`` (a DVL or the propeller's speed table) and the heading
  ``psi_m = psi + heading_bias + heading_noise N`` (the compass). It knows nothing of the water
  current, so a current, a speed bias or a heading bias make it drift, as a real DR does.
* **Fixes.** Every ``fix_period`` seconds of simulation (0: never) the estimate is reset to the
  true position plus an error of ``fix_error`` metres (1 sigma, each axis), as a long-baseline
  cross-fix would.
* **Heading and rates** the autopilot gets are the truth: the compass's error enters the
  position only (the sliding-mode heading law's own sensors are not modelled).

Every draw is keyed on ``(seed, step, purpose)`` (:mod:`remus_msgs_py.draws`), never on timing,
so a run is the same however it is executed. Disabled (the default), nothing here runs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from remus_msgs_py.draws import Purpose, normal

__all__ = ['NavEstimate', 'NavigationParams', 'advance_estimate', 'estimate_track', 'initial_estimate']


@dataclass(frozen=True)
class NavigationParams:
    """The navigation block (SI units, angles in degrees as written in YAML).

    ``speed_noise`` [m/s] and ``heading_noise_deg`` [deg] are 1-sigma white noise per step;
    ``speed_bias`` [m/s] and ``heading_bias_deg`` [deg] constant; ``fix_period`` [s] between
    position fixes (0: none), ``fix_error`` [m] 1-sigma per axis of a fix. Defaults: a DVL-aided
    REMUS 100 class DR with a fix every 60 s of 2 m per axis (2.8 m RMS radially: the thesis's
    "2-3 m of position error" from transponder cross-fixes), off."""

    enabled: bool = False
    speed_noise: float = 0.05
    speed_bias: float = 0.0
    heading_noise_deg: float = 0.5
    heading_bias_deg: float = 0.0
    fix_period: float = 60.0
    fix_error: float = 2.0

    def __post_init__(self) -> None:
        for name in ('speed_noise', 'heading_noise_deg', 'fix_period', 'fix_error'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name}: expected a finite number >= 0, got {value}')
        for name in ('speed_bias', 'heading_bias_deg'):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f'{name}: expected a finite number, got {getattr(self, name)}')


class NavEstimate(NamedTuple):
    """The believed position ``north``, ``east`` [m] and the time [s] of the last fix."""

    north: float
    east: float
    last_fix: float



def initial_estimate(north: float, east: float) -> NavEstimate:
    """The estimate at the start: the launch position is known exactly."""
    return NavEstimate(north, east, 0.0)


def _n(seed: int, step: int, a: Purpose, b: Purpose, index: int = 0) -> float:
    return float(normal(seed, step, (a, b), [index])[0])


def advance_estimate(p: NavigationParams, est: NavEstimate, seed: int, step: int, t: float,
                     dt: float, psi: float, u: float, v: float, north: float, east: float
                     ) -> NavEstimate:
    """The estimate at step ``step`` (time ``t`` [s]) from the one a step ``dt`` [s] before:
    dead reckoning over the step with the vehicle's heading ``psi`` [rad], surge ``u`` and sway
    ``v`` [m/s] measured with their errors, or a fix at the true ``(north, east)`` [m] when one
    is due (module docstring)."""
    if p.fix_period > 0.0 and t - est.last_fix >= p.fix_period - 1e-9:
        return NavEstimate(north + p.fix_error * _n(seed, step, Purpose.NAV_FIX_A, Purpose.NAV_FIX_B, 0),
                           east + p.fix_error * _n(seed, step, Purpose.NAV_FIX_A, Purpose.NAV_FIX_B, 1),
                           t)
    u_m = u + p.speed_bias + p.speed_noise * _n(seed, step, Purpose.NAV_SPEED_A, Purpose.NAV_SPEED_B)
    psi_m = psi + math.radians(p.heading_bias_deg + p.heading_noise_deg
                               * _n(seed, step, Purpose.NAV_HEADING_A, Purpose.NAV_HEADING_B))
    c, s = math.cos(psi_m), math.sin(psi_m)
    return NavEstimate(est.north + dt * (u_m * c - v * s), est.east + dt * (u_m * s + v * c),
                       est.last_fix)


def estimate_track(p: NavigationParams, seed: int, dt: float, speed: float,
                   north: npt.NDArray[np.float64], east: npt.NDArray[np.float64],
                   psi: npt.NDArray[np.float64], v: npt.NDArray[np.float64]
                   ) -> npt.NDArray[np.float64]:
    """The believed positions (shape (n, 2)) along a logged run: its true ``north``, ``east``
    [m], heading ``psi`` [rad] and sway ``v`` [m/s] per step ``dt`` [s] (shape (n,) each), the
    surge being the planar model's constant ``speed``. The same calls as the run made, so the
    result equals what the autopilot was given bit for bit: the metrics of a CSV or a bag need
    no estimate logged beside the truth."""
    out = np.empty((len(north), 2))
    if not len(north):
        return out
    est = initial_estimate(float(north[0]), float(east[0]))
    out[0] = est.north, est.east
    for i in range(1, len(north)):
        est = advance_estimate(p, est, seed, i, i * dt, dt, float(psi[i - 1]), speed,
                               float(v[i - 1]), float(north[i]), float(east[i]))
        out[i] = est.north, est.east
    return out
