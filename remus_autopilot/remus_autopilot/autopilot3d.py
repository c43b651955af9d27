"""The 3-D autopilot step: the planar step of Figure 8 unchanged, then the vertical plane.

:func:`step3d` is values in, values out, as :func:`.autopilot.step`. Per call
(docs/depth-control.md, "For the integration"):

1. the planar :func:`.autopilot.step` on the obstacle contacts only (psi_oa, rudder, switching);
2. z_com = :func:`.depth_control.depth_command` for the active leg (its waypoint's depth or
   altitude, else the depth law's mode);
3. the vertical term on every 3-D return (obstacles and seabed), their elevations turned from the
   pitched sonar frame to the horizontal (:func:`level_elevation`), over or around, resolve;
   when the choice is ``over`` and the planar step turned, the planar step is taken again
   without contacts (resolve drops psi_oa, so the rudder must not carry it);
4. the guard, then the stern plane (:func:`.depth_control.stern_plane`);
5. the speed command: the leg's speed, slowed while avoiding (:func:`.vertical_avoidance.avoidance_speed`).

While a lost ping is held under ``on_sonar_loss: slow`` the caller (the 3-D runner, the
autopilot node's gate) replaces the speed command by :func:`slowed`'s (issue 13).

The depth law is designed once per distinct leg speed on the diving model scheduled at it
(:func:`remus_dynamics.surge.speed_schedule`), so a slower leg gets its own gains. With vertical
avoidance off, items 2-4 are a pure function of (leg, diving state, altitude, last command,
completion): the state keeps the last answer (:class:`Held`) and gives it again for the same
inputs to the bit, as level flight at a held depth does every step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

from remus_dynamics.diving import DivingState, diving_matrices
from remus_dynamics.model import VehicleState
from remus_dynamics.params import VehicleParams
from remus_dynamics.surge import speed_schedule

from .autopilot import Autopilot, AutopilotState, Command, build_autopilot, step
from .degraded import lost_speed
from .depth_control import DepthDesign, depth_command, design_depth, guard_depth, stern_plane
from .params import AutopilotParams, SpeedParams
from .vertical_avoidance import (Decision, VerticalAvoidance, avoidance_speed, over_or_around,
                                 resolve_avoidance, vertical_avoidance_term)

__all__ = ['Autopilot3D', 'AutopilotState3D', 'Command3D', 'DECISIONS', 'Held',
           'build_autopilot3d', 'initial_state3d', 'level_elevation', 'slowed', 'step3d']

FloatArray = npt.NDArray[np.float64]
DECISIONS: tuple[Decision, ...] = ('none', 'around', 'over')
"""A decision's logged code is its index here."""
_EMPTY = np.empty(0)


class Held(NamedTuple):
    """The last depth-law answer with vertical avoidance off, and what it was computed from:
    the autopilot, leg ``j``, the diving state (that very object: the plant hands the same one
    back while level flight is held), altitude, previous command and completion."""

    ap: Autopilot3D
    j: int
    xd: DivingState
    altitude: float | None
    previous: float | None
    complete: bool
    z_command: float
    depth_command: float
    guarded: bool
    stern_plane: float
    sigma: float


class AutopilotState3D(NamedTuple):
    """The planar state, the last over-or-around ``decision``, the last unguarded depth
    command ``z_command`` [m] (held when the altitude is unknown; None before the first),
    ``held``, the last depth-law answer (:class:`Held`; a memo: the same inputs, to the bit,
    give it again without the law being evaluated) and the diving state ``xd`` last answered
    (the memo is kept only once it repeats: while it moves, keeping it would cost more)."""

    planar: AutopilotState
    decision: Decision
    z_command: float | None
    held: Held | None = None
    xd: DivingState | None = None


class Command3D(NamedTuple):
    """One 3-D answer: the planar ``command`` (its rudder steers; its psi_oa is the resolved
    one), ``stern_plane`` [rad], ``depth_command`` [m] (guarded, z_oa included), ``z_oa`` [m],
    ``sigma`` the depth surface, ``decision``, ``guarded`` (the minimum-altitude guard cut the
    command) and ``speed_command`` [m/s]."""

    command: Command
    stern_plane: float
    depth_command: float
    z_oa: float
    sigma: float
    decision: Decision
    guarded: bool
    speed_command: float


@dataclass(frozen=True)
class Autopilot3D:
    """The planar autopilot plus, per leg (waypoint order), the depth law's design, the depth
    or altitude commanded and the cruise speed [m/s]; the vertical avoidance and slow-down."""

    planar: Autopilot
    designs: tuple[DepthDesign, ...]
    depths: tuple[float | None, ...]
    altitudes: tuple[float | None, ...]
    speeds: tuple[float, ...]
    vertical: VerticalAvoidance
    speed: SpeedParams | None


def build_autopilot3d(params: AutopilotParams, vehicle: VehicleParams, start: tuple[float, float],
                      waypoints: Sequence[tuple[float, float]],
                      watch_radius: Sequence[float | None] | None = None, *,
                      depths: Sequence[float | None], altitudes: Sequence[float | None],
                      speeds: Sequence[float | None]) -> Autopilot3D:
    """Compile the 3-D autopilot; ``speeds`` None entries are the vehicle's U_o.

    Raises ValueError when ``params`` has no enabled depth block, or ``on_sonar_loss: slow``
    without a ``speed`` block (its ``slow_fraction`` is the lost-ping speed).
    """
    if params.depth is None or not params.depth.enabled:
        raise ValueError('the 3-D autopilot needs an enabled depth block (autopilot.depth)')
    if params.on_sonar_loss == 'slow' and params.speed is None:
        raise ValueError('autopilot.on_sonar_loss: slow needs the autopilot.speed block '
                         '(its slow_fraction)')
    depth = params.depth
    legs = [vehicle.speed if u is None else u for u in speeds]
    cache: dict[float, DepthDesign] = {}
    for u in legs:
        if u not in cache:
            cache[u] = design_depth(*diving_matrices(speed_schedule(vehicle, u)), depth)
    vertical = params.vertical_avoidance
    if vertical is None:
        raise ValueError('the 3-D autopilot needs the vertical_avoidance block (enabled or not)')
    return Autopilot3D(build_autopilot(params, vehicle, start, waypoints, watch_radius),
                       tuple(cache[u] for u in legs), tuple(depths), tuple(altitudes),
                       tuple(legs), VerticalAvoidance.from_params(vertical, depth), params.speed)


def level_elevation(elevation: FloatArray, bearing: FloatArray, theta: float) -> FloatArray:
    """Elevation [rad, up] above the horizontal plane of returns the sonar gives in the frame
    pitched by ``theta`` [rad, nose up] (remus_sonar.fan3d): the vertical term's h_c = r sin(e)
    is a height. v_level = Ry(theta) v_body, so sin e_level = sin(theta) cos(e) cos(b) +
    cos(theta) sin(e). Level (theta == 0): ``elevation`` itself."""
    if theta == 0.0 or len(elevation) == 0:
        return elevation
    s = (math.sin(theta) * np.cos(elevation) * np.cos(bearing)
         + math.cos(theta) * np.sin(elevation))
    return np.arcsin(np.clip(s, -1.0, 1.0))


def slowed(ap: Autopilot3D, c3: Command3D) -> Command3D:
    """``c3`` with the speed command of ``on_sonar_loss: slow`` (:func:`.degraded.lost_speed`:
    the leg's cruise speed times ``speed.slow_fraction``, whether the avoidance slow-down is
    enabled or not); the rest of the answer is the law's, which had no contacts."""
    assert ap.speed is not None  # build_autopilot3d refuses slow without the block
    return c3._replace(speed_command=lost_speed(ap.speeds[c3.command.waypoint],
                                                ap.speed.slow_fraction))


def initial_state3d() -> AutopilotState3D:
    """Steering for the first waypoint, no avoidance decision, no depth command yet."""
    return AutopilotState3D(AutopilotState(0, False), 'none', None)


def step3d(ap: Autopilot3D, x: VehicleState, xd: DivingState, altitude: float | None,
           state: AutopilotState3D, obstacle_range: FloatArray, obstacle_bearing: FloatArray,
           contact_range: FloatArray, contact_bearing: FloatArray, contact_elevation: FloatArray
           ) -> tuple[Command3D, AutopilotState3D]:
    """One 3-D control step (module docstring). ``obstacle_*`` are the obstacle contacts (seabed
    returns removed) for psi_oa; ``contact_*`` every 3-D return [m, rad, rad up] for z_oa;
    ``altitude`` [m] above the seabed (None: unknown or no seabed)."""
    cmd, planar = step(ap.planar, x, state.planar, obstacle_range, obstacle_bearing)
    j = cmd.waypoint
    held, complete, previous = state.held, state.planar.complete, state.z_command
    decision: Decision
    # The memo's inputs again, to the bit: each value the same object, or equal and not zero
    # (equal non-zero doubles are one double; a zero's sign is not compared, so it is redone).
    if (held is not None and held.xd is xd and held.j == j and held.ap is ap
            and held.complete is complete
            and (held.altitude is altitude or (held.altitude == altitude and altitude != 0.0))
            and (held.previous is previous or (held.previous == previous and previous != 0.0))):
        decision, psi_oa, z_oa = 'none', cmd.psi_oa, 0.0
        z_cmd, z_com, guarded, delta_s, sigma = held[6:]
    else:
        design = ap.designs[j]
        z_cmd = depth_command(design, xd.z, altitude, depth=ap.depths[j],
                              altitude_command=ap.altitudes[j], previous=previous)
        if ap.vertical.enabled:
            term = vertical_avoidance_term(ap.vertical, contact_range, contact_bearing,
                                           level_elevation(contact_elevation, contact_bearing,
                                                           xd.theta), z=xd.z, altitude=altitude)
            decision = over_or_around(ap.vertical, term, state.decision)
            psi_oa, z_oa = resolve_avoidance(ap.vertical, decision, cmd.psi_oa, term, z_cmd)
            if psi_oa != cmd.psi_oa:  # over: steer as if nothing were ahead (same switching)
                cmd, planar = step(ap.planar, x, state.planar, _EMPTY, _EMPTY)
        else:  # what the three laws return when off, without calling them
            decision, psi_oa, z_oa = 'none', cmd.psi_oa, 0.0
        z_com, guarded = guard_depth(design, z_cmd + z_oa, xd.z, altitude)
        delta_s, sigma = stern_plane(design, xd, z_com)
        if complete:
            delta_s = 0.0
        held = None if ap.vertical.enabled or xd != state.xd else Held(
            ap, j, xd, altitude, previous, complete, z_cmd, z_com, guarded, delta_s, sigma)
    u_cmd = avoidance_speed(ap.speeds[j], psi_oa, z_oa, ap.speed)
    if (planar is not state.planar or decision is not state.decision or xd is not state.xd
            or z_cmd is not state.z_command or held is not state.held):
        state = AutopilotState3D(planar, decision, z_cmd, held, xd)  # else: the same again
    return Command3D(cmd, delta_s, z_com, z_oa, sigma, decision, guarded, u_cmd), state

