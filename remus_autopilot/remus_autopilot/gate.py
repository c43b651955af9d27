"""The autopilot node's answering rule as a pure value: which state to answer, when, with which
contacts; :mod:`remus_autopilot.node` only wires topics to it.

The rule is :func:`remus_mission.runner.run`'s: a state at which a ping is due
(:func:`~remus_msgs_py.lockstep.ping_due`) is answered with that ping's contacts, held until the
next ping. Over topics a state, its contacts and the mission arrive separately, in any order. In
lockstep (:attr:`GatePlan.lockstep`) a state waits for the mission and, when a ping is due, for
the contacts stamped with it (contacts for a state not seen yet wait in
:attr:`AnswerGate.early`; :func:`overdue` says when a state has waited too long, and for what); in realtime it is answered as soon as there is
a mission, with the newest contacts. A repeated stamp gets the same :class:`Reply`, an older one
is dropped (:class:`~remus_msgs_py.lockstep.Answered`); a new mission starts over. Every
``gate_*`` function returns the new gate and what to publish (None: nothing yet).

A 3-D mission (an :class:`~.autopilot3d.Autopilot3D`) is answered by the same rule with
:func:`~.autopilot3d.step3d`: the state is a :class:`State3D`, the contacts a
:class:`Returns3D`, and the reply's debug vector a :class:`~remus_msgs_py.contract.DebugValues3D`
(whose ``stern_plane`` and ``speed_command`` are the other two commands).

A lost ping (issue 13: the sonar's lost-ping cloud, :func:`gate_lost`) answers a due ping like
contacts do, so lockstep goes on; until the next ping the law gets what
:func:`remus_autopilot.degraded.on_ping` allows under :attr:`GatePlan.on_sonar_loss` (no
contacts), and the debug vector's ``nearest_contact`` is NaN, which the mission node reads as
degraded. Real silence still makes the state :func:`overdue`. A 3-D state answered while a lost
ping is held gets :func:`~.autopilot3d.step3d` without returns (and, under ``slow``, the slowed
speed command), as ``remus_mission.runner3d`` does.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from remus_dynamics.diving import DivingState
from remus_dynamics.model import VehicleState
from remus_msgs_py.contract import DebugValues, DebugValues3D
from remus_msgs_py.lockstep import Answered, ping_due
from remus_sonar.latency import DelayLine, delivered, sent

from .autopilot import Autopilot, AutopilotState, Command, initial_state, step
from .degraded import SonarLossPolicy, on_ping, slows
from .range_rate import NO_TRACKS, ContactTracks, RangeRateParams, on_ping as range_rate_ping
from .autopilot3d import (DECISIONS, Autopilot3D, AutopilotState3D, Command3D, initial_state3d,
                          slowed, step3d)

__all__ = ['Action', 'AnswerGate', 'GatePlan', 'NO_RETURNS3D', 'Older', 'Overdue', 'Pending', 'Reply',
           'Returns3D', 'State3D', 'debug_values', 'debug_values3d', 'gate_contacts', 'gate_lost',
           'gate_mission', 'gate_returns3d', 'gate_state', 'overdue']

FloatArray = npt.NDArray[np.float64]
RangeBearing = tuple[FloatArray, FloatArray]
"""Contacts as the law takes them: range [m] and bearing [rad, + starboard], shape (k,) each."""
_NONE: RangeBearing = (np.empty(0), np.empty(0))
_LOST: RangeBearing = (np.empty(0), np.empty(0))
"""Held in place of contacts after a lost ping (compared by identity)."""


class State3D(NamedTuple):
    """A 3-D run's state as the autopilot takes it: the planar ``x``, the diving ``xd`` and the
    ``seabed`` depth [m] under the vehicle (NaN: none known; the altitude is seabed - z)."""

    x: VehicleState
    xd: DivingState
    seabed: float


class Returns3D(NamedTuple):
    """A 3-D ping's returns: the obstacle contacts (seabed returns removed) for psi_oa, and every
    return with its elevation [rad, + up, sonar frame] for z_oa; shape (k,) each."""

    obstacle_range: FloatArray
    obstacle_bearing: FloatArray
    range: FloatArray
    bearing: FloatArray
    elevation: FloatArray


NO_RETURNS3D = Returns3D(*(np.empty(0),) * 5)
_CODE = {d: float(k) for k, d in enumerate(DECISIONS)}


@dataclass(frozen=True)
class GatePlan:
    """``lockstep`` (else realtime), the sonar's ``ping_period`` [s] and ``timeout`` [s, wall]:
    how long a lockstep state may wait for its mission or contacts (``contacts_timeout``);
    ``on_sonar_loss`` the degraded policy (:mod:`remus_autopilot.degraded`)."""

    lockstep: bool = True
    ping_period: float = 0.0
    timeout: float = 5.0
    on_sonar_loss: SonarLossPolicy = 'keep_track'
    latency_ns: int = 0
    """The sonar's latency in whole steps, as ns (:func:`remus_sonar.latency.latency_ns`): a
    ping's contacts are used from the first state that much after it; 0: at once."""
    range_rate: RangeRateParams | None = None
    """The range-rate option (:mod:`remus_autopilot.range_rate`), None when off: each ping's
    contacts are tracked at the state they were pinged at (lockstep; realtime: the state
    answered when they are first used) and the law gets the option's contacts, as the runner."""
    speed: float = 0.0
    """[m/s] The vehicle's surge for the tracker (the planar model's constant speed)."""
    silence_ns: int = 0
    """Realtime: once contacts have come, a state stamped more than this [ns of simulation
    time] after the newest contacts (beyond the sonar's latency) is answered as after a lost ping,
    under ``on_sonar_loss`` (issue 13: a silent sonar degrades the autopilot instead of leaving it
    on stale contacts); 0: the latest contacts are held however old (lockstep never needs it: a
    due ping waits for its contacts)."""


class Pending(NamedTuple):
    """The newest state not answered yet: time [s], stamp [ns], state, wall time it came [s]."""

    t: float
    ns: int
    x: VehicleState | State3D
    since: float


class Reply(NamedTuple):
    """What answers the state stamped ``ns``: the rudder command ``debug.rudder`` and the debug vector."""

    ns: int
    debug: DebugValues | DebugValues3D


class Older(NamedTuple):
    """A state stamped ``ns`` older than the one answered at ``answered_ns``: drop it and say so."""

    ns: int
    answered_ns: int


class Overdue(NamedTuple):
    """A lockstep state (time ``t`` [s]) has waited ``waited`` [s, wall] for ``missing``."""

    t: float
    waited: float
    missing: Literal['mission', 'contacts']


Action = Reply | Older | None
"""What a gate function asks the node to do: publish a reply, drop an older state, or nothing."""


@dataclass(frozen=True)
class AnswerGate:
    """The autopilot node between messages: the mission's compiled autopilot (None: none yet)
    and its ``state``; the ``pending`` state; contacts received ``early`` by stamp (lockstep),
    ``held`` (of the last ping used) and ``latest`` (realtime); ``next_ping`` [s] as in the
    runner; the last state ``answered`` with its :class:`Reply`; with a sonar latency, the
    contacts not delivered yet (``line``, :mod:`remus_sonar.latency`)."""

    ap: Autopilot | Autopilot3D | None = None
    state: AutopilotState | AutopilotState3D = initial_state()
    pending: Pending | None = None
    early: Mapping[int, Any] = field(default_factory=dict)
    held: Any = _NONE
    latest: Any = _NONE
    next_ping: float | None = None
    answered: Answered[Reply] = Answered()
    line: DelayLine | None = None
    latest_ns: int = -1
    """The stamp [ns] of :attr:`latest` (-1: no contacts yet)."""
    tracks: ContactTracks = NO_TRACKS
    tracked: tuple[Any, Any] = (None, None)
    """Realtime with the range-rate option: the contacts last tracked (compared by identity)
    and what they were handed to the law as."""


def gate_mission(plan: GatePlan, gate: AnswerGate, ap: Autopilot | Autopilot3D
                 ) -> tuple[AnswerGate, Action]:
    """A new mission: the autopilot starts over at its first waypoint; a waiting state may go."""
    if isinstance(ap, Autopilot3D):
        held = gate.held if isinstance(gate.held, Returns3D) or gate.held is _LOST else NO_RETURNS3D
        latest = (gate.latest if isinstance(gate.latest, Returns3D) or gate.latest is _LOST
                  else NO_RETURNS3D)
        return _answer(plan, replace(gate, ap=ap, state=initial_state3d(), held=held, latest=latest))
    return _answer(plan, replace(gate, ap=ap, state=initial_state()))


def gate_state(plan: GatePlan, gate: AnswerGate, t: float, ns: int, x: VehicleState | State3D,
               now: float) -> tuple[AnswerGate, Action]:
    """The state ``x`` (3-D: a :class:`State3D`) at ``t`` [s] stamped ``ns`` came at wall time
    ``now`` [s]."""
    kind = gate.answered.stamp(ns)
    if kind == 'repeat':
        return gate, gate.answered.answer
    if kind == 'older':
        return gate, Older(ns, gate.answered.ns)
    p = gate.pending
    since = now if p is None or p.ns != ns else p.since
    return _answer(plan, replace(gate, pending=Pending(t, ns, x, since)))


def gate_contacts(plan: GatePlan, gate: AnswerGate, ns: int, rng: FloatArray,
                  brg: FloatArray) -> tuple[AnswerGate, Action]:
    """Contacts stamped ``ns`` (range [m], bearing [rad], shape (k,)) came."""
    return _contacts(plan, gate, ns, (rng, brg))


def gate_lost(plan: GatePlan, gate: AnswerGate, ns: int) -> tuple[AnswerGate, Action]:
    """The sonar says the ping stamped ``ns`` was lost (planar and 3-D runs alike)."""
    return _contacts(plan, gate, ns, _LOST)


def gate_returns3d(plan: GatePlan, gate: AnswerGate, ns: int, returns: Returns3D
                   ) -> tuple[AnswerGate, Action]:
    """A 3-D ping's returns stamped ``ns`` came."""
    return _contacts(plan, gate, ns, returns)


def _contacts(plan: GatePlan, gate: AnswerGate, ns: int, got: Any) -> tuple[AnswerGate, Action]:
    if not plan.lockstep:
        gate = replace(gate, latest_ns=max(ns, gate.latest_ns))
    if not plan.lockstep and plan.latency_ns:  # realtime: due latency_ns after their ping
        return replace(gate, latest=got, line=sent(_line(plan, gate), ns, got)), None
    if not plan.lockstep or ns <= gate.answered.ns:
        return replace(gate, latest=got), None
    return _answer(plan, replace(gate, latest=got, early={**gate.early, ns: got}))


def _line(plan: GatePlan, gate: AnswerGate) -> DelayLine:
    return gate.line if gate.line is not None else DelayLine(plan.latency_ns)


def overdue(plan: GatePlan, gate: AnswerGate, now: float) -> Overdue | None:
    """What a lockstep state has waited for longer than ``plan.timeout`` at wall time ``now``."""
    p = gate.pending
    if not plan.lockstep or p is None or now - p.since <= plan.timeout:
        return None
    return Overdue(p.t, now - p.since, 'mission' if gate.ap is None else 'contacts')


def debug_values(t: float, cmd: Command, complete: bool, nearest: float) -> DebugValues:
    """The debug vector of ``cmd`` answering the state at ``t`` [s]; ``nearest`` [m] contact."""
    return DebugValues(t=t, rudder=cmd.rudder, psi_oa=cmd.psi_oa, psi_track=cmd.psi_track,
                       cte=cmd.cte, heading_error=cmd.heading_error, sigma=cmd.sigma,
                       waypoint=float(cmd.waypoint), in_window=float(cmd.in_window),
                       reached=float(cmd.reached), complete=float(complete),
                       nearest_contact=nearest)


def debug_values3d(t: float, c3: Command3D, complete: bool, nearest: float, altitude: float | None,
                   seabed: float) -> DebugValues3D:
    """The 3-D debug vector of ``c3`` answering the state at ``t`` [s]."""
    cmd = c3.command
    return DebugValues3D(t=t, rudder=cmd.rudder, psi_oa=cmd.psi_oa, psi_track=cmd.psi_track,
                         cte=cmd.cte, heading_error=cmd.heading_error, sigma=cmd.sigma,
                         waypoint=float(cmd.waypoint), in_window=float(cmd.in_window),
                         reached=float(cmd.reached), complete=float(complete),
                         nearest_contact=nearest, stern_plane=c3.stern_plane,
                         depth_command=c3.depth_command, z_oa=c3.z_oa, sigma_depth=c3.sigma,
                         decision=_CODE[c3.decision], guarded=float(c3.guarded),
                         speed_command=c3.speed_command,
                         altitude=math.nan if altitude is None else altitude, seabed_depth=seabed)


def _step(plan: GatePlan, ap: Autopilot | Autopilot3D, p: Pending, state: Any, held: Any
          ) -> tuple[Reply, Any]:
    """The law on one pending state: :func:`.autopilot.step` or, in 3-D, :func:`step3d` (the
    altitude as ``remus_mission.runner3d`` reads it: seabed depth - z, None when unknown)."""
    if isinstance(ap, Autopilot3D):
        s3 = p.x
        assert isinstance(s3, State3D)
        floor = s3.seabed
        altitude = None if floor != floor else floor - s3.xd.z
        if held is _LOST:  # as remus_mission.runner3d: no returns, then the policy's speed
            return _step3d_lost(plan, ap, p, s3, altitude, state)
        c3, state = step3d(ap, s3.x, s3.xd, altitude, state, held.obstacle_range,
                           held.obstacle_bearing, held.range, held.bearing, held.elevation)
        nearest = float(held.range.min()) if held.range.size else math.inf
        return Reply(p.ns, debug_values3d(p.t, c3, state.planar.complete, nearest, altitude,
                                          floor)), state
    lost = held is _LOST
    rng, brg = held if on_ping(plan.on_sonar_loss, lost).avoid else _NONE
    cmd, state = step(ap, cast(VehicleState, p.x), state, rng, brg)
    nearest = math.nan if lost else float(rng.min()) if rng.size else math.inf
    return Reply(p.ns, debug_values(p.t, cmd, state.complete, nearest)), state


def _step3d_lost(plan: GatePlan, ap: Autopilot3D, p: Pending, s3: State3D, altitude: float | None,
                 state: Any) -> tuple[Reply, Any]:
    """A 3-D state answered while a lost ping is held: :func:`step3d` without returns, the speed
    :func:`~.autopilot3d.slowed` under ``slow``, ``nearest_contact`` NaN (degraded)."""
    r = NO_RETURNS3D
    c3, state = step3d(ap, s3.x, s3.xd, altitude, state, r.obstacle_range, r.obstacle_bearing,
                       r.range, r.bearing, r.elevation)
    if slows(plan.on_sonar_loss, True):
        c3 = slowed(ap, c3)
    return Reply(p.ns, debug_values3d(p.t, c3, state.planar.complete, math.nan, altitude,
                                      s3.seabed)), state


def _answer(plan: GatePlan, gate: AnswerGate) -> tuple[AnswerGate, Action]:
    """Answer the pending state once the mission and (lockstep, ping due) its contacts are in."""
    p = gate.pending
    if p is None or gate.ap is None:
        return gate, None
    due = ping_due(p.t, gate.next_ping)
    early, held, line = gate.early, gate.held, gate.line
    tracks = gate.tracks
    if plan.lockstep:
        if due:
            got = early.get(p.ns)
            if got is None:
                return gate, None
            if plan.range_rate is not None:
                tracks, got = _tracked(plan, tracks, p, got)
            if plan.latency_ns:
                line = sent(_line(plan, gate), p.ns, got)
            else:
                held = got
        early = {k: v for k, v in early.items() if k > p.ns}
    elif not plan.latency_ns:
        held = gate.latest
    if plan.latency_ns:
        line, held = delivered(_line(plan, replace(gate, line=line)), p.ns, held)
    if _silent(plan, gate, p.ns):
        held = _LOST
    law, tracked = held, gate.tracked
    if not plan.lockstep and plan.range_rate is not None:  # tracked once, at the first answer
        if held is tracked[0]:
            law = tracked[1]
        else:
            tracks, law = _tracked(plan, tracks, p, held)
            tracked = (held, law)
    reply, state = _step(plan, gate.ap, p, gate.state, law)
    gate = replace(gate, state=state, pending=None, early=early, held=held, line=line,
                   next_ping=p.t + plan.ping_period if due else gate.next_ping,
                   answered=Answered(p.ns, reply), tracks=tracks, tracked=tracked)
    return gate, reply


def _silent(plan: GatePlan, gate: AnswerGate, ns: int) -> bool:
    """Realtime: whether the sonar has been silent too long for the state stamped ``ns``
    (:attr:`GatePlan.silence_ns`; never before the first contacts)."""
    return (not plan.lockstep and plan.silence_ns > 0 and gate.latest_ns >= 0
            and ns - gate.latest_ns > plan.silence_ns + plan.latency_ns)


def _tracked(plan: GatePlan, tracks: ContactTracks, p: Pending, got: Any) -> tuple[ContactTracks, Any]:
    """A planar ping's contacts through the range-rate option at the state ``p`` (the runner's
    :func:`~remus_mission.runner.run` does the same); a lost ping, or a 3-D one, as it came."""
    if got is _LOST or got is _NONE or isinstance(got, Returns3D) or plan.range_rate is None:
        return tracks, got
    x = cast(VehicleState, p.x)
    tracks, rng, bearing = range_rate_ping(plan.range_rate, tracks, p.t, x.north, x.east, x.psi,
                                           plan.speed, x.v, got[0], got[1])
    return tracks, (rng, bearing)
