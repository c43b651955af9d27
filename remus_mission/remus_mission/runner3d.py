"""The in-process runner in 3-D (``vertical: true`` scenarios); the planar :mod:`.runner` is untouched.

Each step, at state (x_i, xd_i, u_i), in the order of docs/depth-control.md:

1. the 3-D sonar pings (when due) at the vehicle's depth and pitch
   (:func:`remus_sonar.gated3d.gated_ping`, which skips what cannot return); level when the
   pitch is 0, so a level 3-D run of a planar mission pings as the 2-D runner; the altitude is a
   perfect altimeter: the seabed depth under the vehicle less its depth;
2. the autopilot answers (:func:`remus_autopilot.autopilot3d.step3d`): the planar step on the
   obstacle contacts only (seabed returns removed before psi_oa), then depth command, vertical
   term, over or around, resolve, guard, stern plane, speed command;
3. the fins (:func:`remus_dynamics.plant3d.apply_fins`) move rudder and stern plane towards the
   commands; the applied angles drive the plant;
4. the plant (:func:`remus_dynamics.plant3d.advance3d`): the steering and diving steppers
   scheduled on the surge speed, and the surge under the feed-forward thrust.

Steps 1, 3 and 4 are the pure laws the ``remus-sonar`` and ``remus-dynamics`` nodes call, and 2
the one ``remus-autopilot`` calls, so a lockstep run through the nodes is this runner's to the bit.

Sonar faults (issue 13, docs/faults.md): a scenario with faults runs :func:`_run3d_faulted`, the
same loop apart (a run without faults takes not one branch more): a due ping that
:func:`remus_sonar.faults.ping_lost` loses is not computed and gives no returns, and until the
next ping :func:`remus_autopilot.degraded.on_ping` decides (``slow``:
:func:`remus_autopilot.autopilot3d.slowed`; ``abort``: the log ends at that state). Only sonar
faults reach a 3-D run (``remus_mission.faults.check_vertical`` refuses the others).
"""
from __future__ import annotations

import itertools
import math
import operator
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np
import numpy.typing as npt

from remus_autopilot.autopilot import Command
from remus_autopilot.autopilot3d import (DECISIONS, Autopilot3D, Command3D, build_autopilot3d,
                                         initial_state3d, slowed, step3d)
from remus_autopilot.degraded import degraded_intervals, on_ping, slows
from remus_dynamics.diving import DivingState
from remus_dynamics.model import Current, VehicleState
from remus_dynamics.params import FinsParams
from remus_dynamics.plant3d import (SPEED_STEP, Plant3D, Vehicle3D, advance3d, apply_fins,
                                    compile_vehicle3d, fin_angles, initial_plant3d)
from remus_sonar.fan3d import Contacts3D, Sonar3D, ping_3d
from remus_sonar.faults import ping_lost
from remus_sonar.gated3d import (NOT_QUIET, Fan3D, Quiet, compile_fan3d, ping_pitch,
                                 seabed_depth_function, shallowest_within)
from remus_sonar.gated3d import gated_ping as gated_ping_at
from remus_sonar.world import FlatSeabed
from remus_msgs_py.contract import DEBUG3D_FIELDS, STATE_NED3D_FIELDS
from remus_sonar.sonar import Contacts

from .runner import COLUMNS, RunLog, initial_vehicle_state
from .scenario import Scenario

__all__ = ['COLUMNS3D', 'EXTRA_COLUMNS', 'NOT_QUIET', 'Quiet', 'SPEED_STEP', 'Simulation3D',
           'build_autopilot_of', 'compile_scenario3d', 'gated_ping', 'obstacle_contacts', 'run3d',
           'shallowest_within', 'sonar_reach', 'table3d_from_messages']

EXTRA_COLUMNS = ('z', 'theta', 'w', 'q', 'u', 'altitude', 'seabed_depth', 'depth_command', 'z_oa',
                 'stern_plane', 'stern_plane_applied', 'rudder_applied', 'speed_command',
                 'decision', 'guarded', 'sigma_depth')
"""Columns after :data:`~.runner.COLUMNS` in a 3-D log: depth z [m, down], pitch theta [rad, nose
up], heave w [m/s], pitch rate q [rad/s], surge u [m/s], altitude [m] and the seabed depth under
the vehicle [m] (NaN without a seabed), the guarded depth command [m] (z_oa included), z_oa [m],
the stern plane commanded and applied [rad], the rudder applied [rad] (``rudder`` is the
command), the speed command [m/s], the decision (0 none, 1 around, 2 over), guarded (1 when the
minimum-altitude guard cut the command) and the depth surface sigma."""
COLUMNS3D = COLUMNS + EXTRA_COLUMNS


@dataclass(frozen=True)
class Simulation3D:
    """A 3-D scenario compiled: autopilot, sonar (``open_water`` the same fan without the
    seabed; both in ``fan``), the ``vehicle`` compiled for 3-D steps (its ``steering(u)`` /
    ``diving(u)`` the steppers of u's speed step, built on first use and memoised: each is a
    pure function of the step, so reruns stay bit-identical)."""

    scenario: Scenario
    autopilot: Autopilot3D
    sonar: Sonar3D
    open_water: Sonar3D
    sonar_reach: float
    dt: float
    steps: int
    vehicle: Vehicle3D
    fan: Fan3D


def build_autopilot_of(s: Scenario) -> Autopilot3D:
    """The 3-D autopilot of ``s`` (what remus-autopilot builds from the Path and its parameters)."""
    return build_autopilot3d(s.autopilot, s.vehicle, (s.start.north, s.start.east),
                             [(w.north, w.east) for w in s.waypoints],
                             [w.watch_radius for w in s.waypoints],
                             depths=[w.depth for w in s.waypoints],
                             altitudes=[w.altitude for w in s.waypoints],
                             speeds=[w.speed for w in s.waypoints])


def sonar_reach(s: Scenario, ap: Autopilot3D) -> float:
    """[m] How far every ping of ``s`` looks: max(planar relevance range, vertical window b),
    capped by the sonar's range."""
    vertical_reach = ap.vertical.b if ap.vertical.enabled else 0.0
    return min(s.sonar.max_range, max(ap.planar.avoidance.relevance_range, vertical_reach))


def compile_scenario3d(s: Scenario) -> Simulation3D:
    """Build every core object a 3-D run of ``s`` needs (``s.vertical`` must be true)."""
    if not s.vertical or s.world is None:
        raise ValueError(f'{s.source}: not a 3-D scenario (vertical: true)')
    ap = build_autopilot_of(s)
    reach = sonar_reach(s, ap)
    fan = compile_fan3d(s.sonar, s.world.points, s.world.seabed, reach)
    current = Current(s.current.north, s.current.east)
    v = compile_vehicle3d(s.vehicle, s.dt, integrator=s.dynamics.integrator,
                          substeps=s.dynamics.substeps, current=current)
    return Simulation3D(s, ap, fan.sonar, fan.open_water, reach, s.dt,
                        int(math.floor(s.duration / s.dt + 1e-9)), v, fan)


def gated_ping(sim: Simulation3D, quiet: Quiet, x: VehicleState, xd: DivingState
               ) -> tuple[Contacts3D, Quiet]:
    """:func:`remus_sonar.gated3d.gated_ping` at the vehicle's pose (the result is
    :func:`ping_3d`'s)."""
    return gated_ping_at(sim.fan, quiet, x.north, x.east, xd.z, x.psi, xd.theta)


def obstacle_contacts(contacts: Contacts3D) -> Contacts:
    """The obstacle returns of a 3-D ping (seabed returns, which come last, removed), for psi_oa."""
    if not contacts.range.size:
        return _NO_OBSTACLES
    if contacts.beam[-1] < 0:  # no seabed return: all obstacles
        return Contacts(contacts.range, contacts.bearing, contacts.point)
    return contacts.obstacles()


_NOTHING = Contacts3D.empty()
_NO_OBSTACLES = _NOTHING.obstacles()


def run3d(sim: Simulation3D, *, gate: bool = True) -> RunLog:
    """Run ``sim`` to its last waypoint or its duration; the log has :data:`COLUMNS3D`.

    ``gate=False`` pings every time in full (for the test that :func:`gated_ping` changes nothing).
    Each step logs the plant, the answer and the seabed depth; :func:`_table` makes the columns.
    """
    s = sim.scenario
    if s.faults.enabled:
        return _run3d_faulted(sim)
    v = sim.vehicle
    plant = initial_plant3d(v, initial_vehicle_state(s), DivingState(0.0, 0.0, 0.0, s.start.depth))
    state = initial_state3d()
    contacts = pinged = _NOTHING
    obstacles = _NO_OBSTACLES
    next_ping = 0.0
    quiet = NOT_QUIET
    seabed = s.world.seabed if s.world is not None else None
    floor_at = seabed_depth_function(seabed)
    flat = seabed.depth if isinstance(seabed, FlatSeabed) else None  # floor_at's constant
    ap, sonar, reach, dt, fan = sim.autopilot, sim.sonar, sim.sonar_reach, sim.dt, sim.fan
    period = sonar.planar.ping_period
    plants: list[Plant3D] = []
    commands: list[Command3D] = []
    floors: list[float] = []
    log_plant, log_command, log_floor = plants.append, commands.append, floors.append
    reached: list[tuple[int, float]] = []
    applied = (0.0, 0.0)
    for i in range(sim.steps + 1):
        t = i * dt
        x, xd = plant.x, plant.xd
        floor = flat if flat is not None else floor_at(x.north, x.east)
        altitude = None if floor != floor else floor - xd.z
        if t >= next_ping:
            if gate:
                contacts, quiet = gated_ping_at(fan, quiet, x.north, x.east, xd.z, x.psi, xd.theta)
            else:
                contacts = ping_3d(sonar, x.north, x.east, xd.z, x.psi, pitch=ping_pitch(xd.theta),
                                   max_range=reach)
            if contacts is not pinged:  # a pure function of the contacts: the same ones, the same
                obstacles, pinged = obstacle_contacts(contacts), contacts
            next_ping = t + period
        c3, state = step3d(ap, x, xd, altitude, state, obstacles.range, obstacles.bearing,
                           contacts.range, contacts.bearing, contacts.elevation)
        cmd = c3.command
        if cmd.reached:
            reached.append((cmd.waypoint, t))
        applied = apply_fins(v, plant, cmd.rudder, c3.stern_plane)
        log_plant(plant)
        log_command(c3)
        log_floor(floor)
        if state.planar.complete or i == sim.steps:
            break
        plant = advance3d(v, plant, applied[0], applied[1], c3.speed_command)
    return RunLog(_table(dt, plants, commands, floors, applied), state.planar.complete,
                  tuple(reached))


def _run3d_faulted(sim: Simulation3D) -> RunLog:
    """:func:`run3d` with the scenario's sonar faults (module docstring); ``degraded`` in the log."""
    s = sim.scenario
    v, ap, fan, dt = sim.vehicle, sim.autopilot, sim.fan, sim.dt
    sonar_faults, policy, seed = s.faults.sonar, s.autopilot.on_sonar_loss, s.seed
    plant = initial_plant3d(v, initial_vehicle_state(s), DivingState(0.0, 0.0, 0.0, s.start.depth))
    state = initial_state3d()
    contacts, obstacles, lost = _NOTHING, _NO_OBSTACLES, False
    next_ping, quiet = 0.0, NOT_QUIET
    floor_at = seabed_depth_function(s.world.seabed if s.world is not None else None)
    plants: list[Plant3D] = []
    commands: list[Command3D] = []
    floors: list[float] = []
    reasons: list[str] = []
    reached: list[tuple[int, float]] = []
    applied = (0.0, 0.0)
    for i in range(sim.steps + 1):
        t = i * dt
        x, xd = plant.x, plant.xd
        floor = floor_at(x.north, x.east)
        altitude = None if floor != floor else floor - xd.z
        if t >= next_ping:
            lost = ping_lost(sonar_faults, seed, i, t)
            if lost:  # not computed: the quiet zone stays as it was
                contacts, obstacles = _NOTHING, _NO_OBSTACLES
            else:
                contacts, quiet = gated_ping_at(fan, quiet, x.north, x.east, xd.z, x.psi, xd.theta)
                obstacles = obstacle_contacts(contacts)
            next_ping = t + sim.sonar.planar.ping_period
        decision = on_ping(policy, lost)
        c3, state = step3d(ap, x, xd, altitude, state, obstacles.range, obstacles.bearing,
                           contacts.range, contacts.bearing, contacts.elevation)
        if slows(policy, lost):
            c3 = slowed(ap, c3)
        cmd = c3.command
        if cmd.reached:
            reached.append((cmd.waypoint, t))
        applied = apply_fins(v, plant, cmd.rudder, c3.stern_plane)
        plants.append(plant)
        commands.append(c3)
        floors.append(floor)
        reasons.append(decision.reason)
        if state.planar.complete or decision.abort or i == sim.steps:
            break
        plant = advance3d(v, plant, applied[0], applied[1], c3.speed_command)
    times = [k * dt for k in range(len(plants))]
    return RunLog(_table(dt, plants, commands, floors, applied), state.planar.complete,
                  tuple(reached), tuple(degraded_intervals(times, reasons)))


_STATE = [VehicleState._fields.index(n) for n in COLUMNS[1:6]]
_COMMAND = [Command._fields.index(n) for n in COLUMNS[6:]]
_WIDTH = len(VehicleState._fields)
_DIVING = [_WIDTH + DivingState._fields.index(n) for n in ('z', 'theta', 'w', 'q')]
_POSE = operator.itemgetter(*(Plant3D._fields.index(n) for n in ('x', 'xd')))
_MOTION = operator.itemgetter(*(Plant3D._fields.index(n) for n in ('u', 'stern', 'rudder')))
_ANSWER_COLUMNS = ('depth_command', 'z_oa', 'stern_plane', 'speed_command', 'guarded', 'sigma')
_ANSWER = operator.itemgetter(*(Command3D._fields.index(n) for n in _ANSWER_COLUMNS))
_PLANAR = operator.itemgetter(Command3D._fields.index('command'))
_DECISION = operator.itemgetter(Command3D._fields.index('decision'))
_CODE = {d: float(k) for k, d in enumerate(DECISIONS)}
_flatten = itertools.chain.from_iterable


def _table(dt: float, plants: list[Plant3D], commands: list[Command3D], floors: list[float],
           applied: tuple[float, float]) -> npt.NDArray[np.float64]:
    """The log array: the planar columns as :mod:`.runner` builds them, then :data:`EXTRA_COLUMNS`.

    Row k's applied fins are the ones plant k + 1 was advanced under (``applied``, rudder and
    stern, for the last row); the altitude is ``seabed_depth - z``, NaN without a seabed, as
    the loop computes it. Columns are gathered as blocks and joined once.
    """
    n = len(plants)
    pose = _rows(_flatten(map(_POSE, plants)), n, _WIDTH + len(DivingState._fields))
    motion = _rows(map(_MOTION, plants), n, 3)  # u, stern, rudder
    fins = np.empty((n, 2))  # stern_plane_applied, rudder_applied
    fins[:-1] = motion[1:, 1:]
    fins[-1] = applied[1], applied[0]
    floor = np.fromiter(floors, dtype=np.float64, count=n)
    altitude = floor - pose[:, _DIVING[0]]  # IEEE subtraction, as the loop's floor - xd.z
    altitude[np.isnan(floor)] = math.nan
    answer = _rows(map(_ANSWER, commands), n, len(_ANSWER_COLUMNS))  # guarded: 0.0 / 1.0
    decision = np.fromiter(map(_CODE.__getitem__, map(_DECISION, commands)), dtype=np.float64,
                           count=n)
    return np.column_stack((
        np.arange(n) * dt, pose[:, _STATE],
        _rows(map(_PLANAR, commands), n, len(Command._fields))[:, _COMMAND],
        pose[:, _DIVING], motion[:, 0], altitude, floor, answer[:, :3], fins, answer[:, 3],
        decision, answer[:, 4:]))


def _rows(rows: Iterable[Iterable[Any]], n: int, width: int) -> npt.NDArray[np.float64]:
    """``n`` rows of ``width`` numbers as an (n, width) array (fromiter: 4x np.array's speed)."""
    return np.fromiter(_flatten(rows), dtype=np.float64, count=n * width).reshape(n, width)


_FROM_STATE = ('t', 'north', 'east', 'psi', 'v', 'r', 'z', 'theta', 'w', 'q', 'u')
_FROM_DEBUG = ('rudder', 'psi_oa', 'waypoint', 'cte', 'heading_error', 'in_window', 'altitude',
               'seabed_depth', 'depth_command', 'z_oa', 'stern_plane', 'speed_command', 'decision',
               'guarded')


def table3d_from_messages(states: npt.NDArray[np.float64], debugs: npt.NDArray[np.float64],
                          fins: FinsParams, dt: float) -> npt.NDArray[np.float64]:
    """The :data:`COLUMNS3D` log of a run through the nodes, from its 3-D states (rows laid out
    as ``contract.STATE_NED3D_FIELDS``) and the 3-D debug vectors answering them (rows
    ``contract.DEBUG3D_FIELDS``; NaN rows where none came), shape (n, 13) and (n, 21): what the
    mission node writes and a bag reads back. The applied fins are the state's applied angles
    moved towards the commands by :func:`~remus_dynamics.plant3d.fin_angles` (the dynamics' own
    law; the last state has no successor to carry them)."""
    sc = {name: states[:, i] for i, name in enumerate(STATE_NED3D_FIELDS)}
    dc = {name: debugs[:, i] for i, name in enumerate(DEBUG3D_FIELDS)}
    table = np.empty((len(states), len(COLUMNS3D)))
    for i, name in enumerate(COLUMNS3D):
        if name in _FROM_STATE:
            table[:, i] = sc[name]
        elif name in _FROM_DEBUG or name == 'sigma_depth':
            table[:, i] = dc[name]
    rudder_at, stern_at = COLUMNS3D.index('rudder_applied'), COLUMNS3D.index('stern_plane_applied')
    for k in range(len(states)):
        table[k, rudder_at], table[k, stern_at] = fin_angles(
            fins, dt, float(sc['rudder_applied'][k]), float(sc['stern_applied'][k]),
            float(dc['rudder'][k]), float(dc['stern_plane'][k]))
    return table
