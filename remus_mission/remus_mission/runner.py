"""The headless in-process runner: sonar, autopilot and dynamics in one loop, no ROS.

Each step follows Appendix A's order, and the ROS lockstep mode follows the same order, so both
give the same trajectory:

1. the sonar pings at state x_i (when a ping is due),
2. the autopilot answers x_i with rudder delta_i (and decides any waypoint switch),
3. the dynamics integrate x_i under delta_i for dt to x_{i+1}.

The run stops at the step where the last waypoint is reached (that step is the last row of the
log) or when ``duration`` has elapsed.

Faults (issue 13, :mod:`remus_mission.faults`): a due ping that
:func:`remus_sonar.faults.ping_lost` loses gives no contacts and is not computed; until the next
ping the autopilot follows :func:`remus_autopilot.degraded.on_ping` (``keep_track``: no
avoidance; ``abort``: that step is the last). The rudder command becomes the applied fin angle
through :func:`remus_dynamics.faults.apply_rudder_faults`. remus-sonar, remus-autopilot and
remus-dynamics call the same functions, so a lockstep run with faults equals this one.

Moving obstacles (issue 12, item 7, :mod:`remus_sonar.motion`): the ping at step i places them
at t = i dt (:func:`remus_sonar.sonar.ping_moving`); remus-sonar keys its pings on the same t.
A scenario without them pings exactly as before.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from remus_autopilot.autopilot import Autopilot, Command, build_autopilot, initial_state, step
from remus_autopilot.degraded import degraded_intervals, on_ping
from remus_autopilot.range_rate import NO_TRACKS, ContactTracks, RangeRateParams, on_ping as rr_on_ping
from remus_dynamics.faults import apply_rudder_faults, initial_rudder_faults
from remus_dynamics.integrators import Stepper, make_stepper
from remus_dynamics.navigation import advance_estimate, initial_estimate
from remus_dynamics.model import Current, LinearSteering, VehicleState, linear_steering
from remus_msgs_py.contract import stamp_ns
from remus_sonar.faults import ping_lost
from remus_sonar.latency import DelayLine, delivered, latency_ns, sent
from remus_sonar.realism import noise_reach
from remus_sonar.sonar import NO_QUIET_ZONE, Contacts, Sonar, ping_moving, ping_quiet, ping_real

from .scenario import Scenario

__all__ = ['COLUMNS', 'RunLog', 'Simulation', 'compile_scenario', 'initial_vehicle_state', 'run']

COLUMNS = ('t', 'north', 'east', 'psi', 'v', 'r', 'rudder', 'psi_oa', 'waypoint',
           'cte', 'heading_error', 'in_window')
"""Log columns: SI units and radians; ``waypoint`` is the 0-based waypoint being steered for."""


@dataclass(frozen=True)
class Simulation:
    """A scenario compiled for running: model, integrator, sonar and autopilot."""

    scenario: Scenario
    model: LinearSteering
    step_dynamics: Stepper
    current: Current
    sonar: Sonar
    autopilot: Autopilot
    dt: float
    steps: int
    sonar_reach: float


class RunLog(NamedTuple):
    """One run: ``data`` has one row per step (shape (n, len(COLUMNS))) and the outcome;
    ``degraded`` the intervals a lost ping's contacts were held
    (:func:`remus_autopilot.degraded.degraded_intervals`; empty without faults)."""

    data: npt.NDArray[np.float64]
    completed: bool
    reached: tuple[tuple[int, float], ...]
    degraded: tuple[dict[str, Any], ...] = ()
    estimate: npt.NDArray[np.float64] | None = None
    """With the navigation estimate (:mod:`remus_dynamics.navigation`): the believed north,
    east [m] per row of :attr:`data` (shape (n, 2)), which the autopilot steered on."""

    def column(self, name: str) -> npt.NDArray[np.float64]:
        """One column of :attr:`data` by name (see :data:`COLUMNS`)."""
        return self.data[:, COLUMNS.index(name)]


def initial_vehicle_state(s: Scenario) -> VehicleState:
    """The scenario's start pose as a :class:`VehicleState`."""
    return VehicleState(s.start.north, s.start.east, s.psi0, s.start.v, s.start.r)


def delay_line(s: Scenario) -> DelayLine | None:
    """The sonar's latency line (:mod:`remus_sonar.latency`), None without latency (the thesis)."""
    delay = latency_ns(s.sonar.latency, s.dt)
    return DelayLine(delay) if delay else None


def compile_scenario(s: Scenario) -> Simulation:
    """Build every core object a run of ``s`` needs, once."""
    ap = build_autopilot(s.autopilot, s.vehicle, (s.start.north, s.start.east),
                         [(w.north, w.east) for w in s.waypoints],
                         [w.watch_radius for w in s.waypoints])
    reach = min(s.sonar.max_range, ap.avoidance.relevance_range)
    rr = s.autopilot.range_rate
    if rr is not None and rr.enabled:  # the tracker needs contacts long before the window
        reach = s.sonar.max_range
    if s.sonar.realism.enabled:  # noise may bring a return from beyond the reach into it
        reach = min(s.sonar.max_range, reach + noise_reach(s.sonar.realism, s.sonar.range_resolution))
    sonar = Sonar.from_params(s.sonar, s.points, cell=reach / 4.0,
                              target_strength=s.point_target_strength, moving=s.moving_points())
    model = linear_steering(s.vehicle)
    current = Current(s.current.north, s.current.east)
    stepper = make_stepper(s.dynamics.integrator, model, s.dt, substeps=s.dynamics.substeps,
                           current=current)
    return Simulation(s, model, stepper, current, sonar, ap, s.dt,
                      int(math.floor(s.duration / s.dt + 1e-9)), reach)


def run(sim: Simulation) -> RunLog:
    """Run ``sim`` to its last waypoint or its duration and return the log.

    Contacts beyond the avoidance law's relevance range carry zero weight, so the sonar is asked
    only for those within it; the law's output is unchanged and the loop stays cheap.
    """
    if sim.scenario.faults.enabled or sim.scenario.navigation.enabled:
        return _run_faulted(sim)
    x = initial_vehicle_state(sim.scenario)
    memory = None
    state = initial_state()
    contacts = Contacts.empty()
    quiet = NO_QUIET_ZONE  # what the last empty ping proved (remus_sonar.sonar.QuietZone)
    next_ping = 0.0
    states: list[VehicleState] = []
    commands: list[Command] = []
    reached: list[tuple[int, float]] = []
    log_state, log_command = states.append, commands.append
    sonar, ap, reach = sim.sonar, sim.autopilot, sim.sonar_reach
    real, seed = sonar.realism.enabled, sim.scenario.seed
    moving = sonar.moving is not None
    rr = sim.scenario.autopilot.range_rate
    rr = rr if rr is not None and rr.enabled else None
    tracks, speed = NO_TRACKS, sim.scenario.vehicle.speed
    line = delay_line(sim.scenario)
    for i in range(sim.steps + 1):
        t = i * sim.dt
        if t >= next_ping:
            if real:  # remus_sonar.realism: every draw keyed on (seed, step i, point)
                fresh, quiet = ping_real(sonar, quiet, x.north, x.east, x.psi, seed, i, reach, t=t)
            elif moving:  # moving obstacles where they are at t
                fresh, quiet = ping_moving(sonar, quiet, x.north, x.east, x.psi, t, reach)
            else:
                fresh, quiet = ping_quiet(sonar, quiet, x.north, x.east, x.psi, reach)
            next_ping = t + sonar.ping_period
            if rr is not None:  # remus_autopilot.range_rate: tracked at the ping, then handed on
                tracks, fresh = _tracked(rr, tracks, t, x, speed, fresh)
            if line is None:
                contacts = fresh
            else:
                line = sent(line, stamp_ns(t), fresh)
        if line is not None:  # remus_sonar.latency: the ping's contacts arrive later
            line, contacts = delivered(line, stamp_ns(t), contacts)
        cmd, state = step(ap, x, state, contacts.range, contacts.bearing)
        log_state(x)
        log_command(cmd)
        if cmd.reached:
            reached.append((cmd.waypoint, t))
        if state.complete or i == sim.steps:
            break
        x, memory = sim.step_dynamics(x, memory, cmd.rudder)
    return RunLog(_table(sim.dt, states, commands), state.complete, tuple(reached))


def _run_faulted(sim: Simulation) -> RunLog:
    """:func:`run` with the scenario's faults (see the module docstring) or its navigation
    estimate (the autopilot steers on the believed position, :mod:`remus_dynamics.navigation`):
    the same loop, apart so a run without either takes not one branch more."""
    s = sim.scenario
    sonar_faults, rudder_faults = s.faults.sonar, s.faults.rudder
    policy = s.autopilot.on_sonar_loss
    x = initial_vehicle_state(s)
    memory = None
    state = initial_state()
    contacts = Contacts.empty()
    lost = False
    rudder = initial_rudder_faults(rudder_faults, sim.dt)
    quiet = NO_QUIET_ZONE
    next_ping = 0.0
    states: list[VehicleState] = []
    commands: list[Command] = []
    reasons: list[str] = []
    reached: list[tuple[int, float]] = []
    sonar, ap, reach = sim.sonar, sim.autopilot, sim.sonar_reach
    real, seed = sonar.realism.enabled, s.seed
    moving = sonar.moving is not None
    completed = False
    line = delay_line(s)
    rr = s.autopilot.range_rate
    rr = rr if rr is not None and rr.enabled else None
    tracks = NO_TRACKS
    nav = s.navigation if s.navigation.enabled else None
    est = initial_estimate(x.north, x.east)
    believed: list[tuple[float, float]] = []
    for i in range(sim.steps + 1):
        t = i * sim.dt
        if t >= next_ping:
            lost = ping_lost(sonar_faults, seed, i, t)
            if lost:
                fresh = Contacts.empty()
            elif real:
                fresh, quiet = ping_real(sonar, quiet, x.north, x.east, x.psi, seed, i, reach, t=t)
            elif moving:
                fresh, quiet = ping_moving(sonar, quiet, x.north, x.east, x.psi, t, reach)
            else:
                fresh, quiet = ping_quiet(sonar, quiet, x.north, x.east, x.psi, reach)
            next_ping = t + sonar.ping_period
            if rr is not None and not lost:  # a lost ping leaves the tracks as they are
                tracks, fresh = _tracked(rr, tracks, t, x, s.vehicle.speed, fresh)
            if line is None:
                contacts = fresh
            else:
                line = sent(line, stamp_ns(t), (fresh, lost))
        if line is not None:
            line, (contacts, lost) = delivered(line, stamp_ns(t), (contacts, lost))
        decision = on_ping(policy, lost)
        seen = x if nav is None else x._replace(north=est.north, east=est.east)
        cmd, state = step(ap, seen, state, contacts.range, contacts.bearing)
        states.append(x)
        believed.append((seen.north, seen.east))
        commands.append(cmd)
        reasons.append(decision.reason)
        if cmd.reached:
            reached.append((cmd.waypoint, t))
        completed = state.complete
        if state.complete or decision.abort or i == sim.steps:
            break
        delta, rudder = apply_rudder_faults(rudder_faults, rudder, i, sim.dt, cmd.rudder)
        before = x
        x, memory = sim.step_dynamics(x, memory, delta)
        if nav is not None:  # dead reckoning over the step just flown, or a fix
            est = advance_estimate(nav, est, seed, i + 1, (i + 1) * sim.dt, sim.dt, before.psi,
                                   s.vehicle.speed, before.v, x.north, x.east)
    times = [k * sim.dt for k in range(len(states))]
    return RunLog(_table(sim.dt, states, commands), completed, tuple(reached),
                  tuple(degraded_intervals(times, reasons)),
                  None if nav is None else np.array(believed, dtype=np.float64).reshape(-1, 2))


def _tracked(rr: RangeRateParams, tracks: ContactTracks, t: float, x: VehicleState, speed: float,
             fresh: Contacts) -> tuple[ContactTracks, Contacts]:
    """The ping's contacts through the range-rate option (:func:`remus_autopilot.range_rate.on_ping`,
    the planar model's surge being the vehicle's constant ``speed``)."""
    tracks, rng, bearing = rr_on_ping(rr, tracks, t, x.north, x.east, x.psi, speed, x.v,
                                      fresh.range, fresh.bearing)
    return tracks, Contacts(rng, bearing, fresh.point)


_STATE_COLUMNS = [VehicleState._fields.index(name) for name in COLUMNS[1:6]]
_COMMAND_COLUMNS = [Command._fields.index(name) for name in COLUMNS[6:]]


def _table(dt: float, states: list[VehicleState], commands: list[Command]) -> npt.NDArray[np.float64]:
    """The log array: time, the state's five fields, then the command's logged fields.

    Built once at the end from the per-step tuples (cheaper than a row tuple per step);
    ``t = i dt`` exactly as the loop computes it.
    """
    table = np.empty((len(states), len(COLUMNS)))
    table[:, 0] = np.arange(len(states)) * dt
    table[:, 1:6] = _floats(states, len(VehicleState._fields))[:, _STATE_COLUMNS]
    table[:, 6:] = _floats(commands, len(Command._fields))[:, _COMMAND_COLUMNS]
    return table


def _floats(rows: list[VehicleState] | list[Command], width: int) -> npt.NDArray[np.float64]:
    """Tuples of ``width`` numbers as a (len(rows), width) array (fromiter: 4x np.array's speed)."""
    flat = np.fromiter(itertools.chain.from_iterable(rows), dtype=np.float64, count=len(rows) * width)
    return flat.reshape(len(rows), width)
