"""``remus-mission``: publishes the mission and the obstacles, tracks progress, announces the end.

Loads a scenario (parameter ``scenario``: a built-in name or a YAML file, as ``remus-sim local``
takes; the launcher passes the run's resolved scenario), publishes the mission Path and the
obstacle MarkerArray (transient-local), and follows the state stream with the autopilot's own
switching rule (:func:`remus_autopilot.guidance.waypoint_reached` on
:func:`~remus_autopilot.guidance.line_of_sight`), so progress is tracked the same way whatever
autopilot flies. It announces ``running`` / ``complete`` / ``aborted`` on the status topic; the
dynamics stops stepping and the launcher stops the run.

In lockstep it is a participant (``ack_name``, default ``mission``): it acks each state once
taken, and withholds the ack of the final state, so the run ends exactly where the in-process
runner's does. With ``run_dir`` set it writes ``trajectory.csv`` (the runner's columns, from the
states and the autopilot debug topic, whose ``rudder`` field is the command; with
``require_debug:=false``, for an autopilot without that topic, from the rudder topic),
``mission.json`` (outcome) and a ``progress.json`` the launcher shows live.

Degraded mode (issue 13): a debug vector whose ``nearest_contact`` is NaN answers a state while
the autopilot holds a lost ping (``contract.LOST_PING_HEIGHT``). The node then reports
``degraded`` (``sonar_lost``) on the status topic (``contract.STATUS_KEYS``), writes the
intervals to mission.json (``degraded``, :func:`remus_autopilot.degraded.degraded_intervals`,
as the runner's summary) and, under ``autopilot.on_sonar_loss: abort``, aborts at that state
(the trajectory ends there, as the runner's does, whatever state came in meanwhile).

A 3-D (``vertical``) scenario's trajectory has the 3-D runner's columns
(:data:`~remus_mission.runner3d.COLUMNS3D`): the state's depth, pitch, heave, pitch rate and
surge, the 3-D debug vector's commands, and the applied fins, moved from the state's applied
angles towards the commands by the same law the dynamics applies
(:func:`~remus_mission.runner3d.table3d_from_messages`, which a bag's reader uses too).
"""
from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import NoReturn

import numpy as np
from rclpy.node import Node

from remus_autopilot.degraded import degraded_intervals, on_ping
from remus_autopilot.guidance import line_of_sight, make_track, waypoint_reached
from remus_msgs_py import contract as c
from remus_msgs_py.ros.convert import (ConvertError, ack_cdr, debug_from_cdr, obstacle_markers, path_msg,
                                   rudder_from_cdr, state_from_ned_cdr, status_msg)
from remus_msgs_py.ros.nodes import BadMessages, node_main
from remus_msgs_py.params import ConfigError
from remus_msgs_py.ros.convert3d import state3d_from_ned_cdr
from remus_msgs_py.ros.qos import publisher_profile, topic_profile
from remus_msgs_py.ros.rosparams import declare_mapping
from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Path as PathMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, Header
from visualization_msgs.msg import MarkerArray

from .results import write_csv
from .runner import COLUMNS
from .runner3d import COLUMNS3D, table3d_from_messages
from .scenario import find_scenario, load_scenario

__all__ = ['MissionNode', 'main', 'write_json_atomic']

_COL = {name: i for i, name in enumerate(COLUMNS)}


def write_json_atomic(path: Path, data: object) -> None:
    """Write JSON so a reader never sees half a file (write a temporary, then rename)."""
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(json.dumps(data), encoding='utf-8')
    os.replace(tmp, path)


class MissionNode(Node):
    """The mission process; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('remus_mission')
        source = f'ROS parameters of {self.get_fully_qualified_name()}'
        opts = declare_mapping(self, {'scenario': 'appendix_a', 'scenario_mode': '', 'run_dir': '',
                                      'mode': 'lockstep', 'ack': True, 'ack_name': 'mission',
                                      'progress_period': 0.5, 'finish_timeout': 3.0,
                                      'require_debug': True}, '')
        if opts['mode'] not in ('lockstep', 'realtime'):
            raise ConfigError(source, 'mode', f"expected 'lockstep' or 'realtime', got {opts['mode']!r}")
        overrides = {'mode': opts['scenario_mode']} if opts['scenario_mode'] else None
        self.s = load_scenario(find_scenario(opts['scenario']), overrides)
        self.ack = bool(opts['ack']) and opts['mode'] == 'lockstep'
        self.ack_name = str(opts['ack_name'])
        self.run_dir = Path(opts['run_dir']) if opts['run_dir'] else None
        self.progress_period = float(opts['progress_period'])
        self.finish_timeout = float(opts['finish_timeout'])
        self.require_debug = bool(opts['require_debug'])
        wps = [(w.north, w.east) for w in self.s.waypoints]
        radii = [self.s.autopilot.guidance.watch_radius if w.watch_radius is None else w.watch_radius
                 for w in self.s.waypoints]
        start = (self.s.start.north, self.s.start.east)
        self.track = make_track(start, wps, radii)
        self.guidance = self.s.autopilot.guidance
        self.steps = int(math.floor(self.s.duration / self.s.dt + 1e-9))
        self.vertical = self.s.vertical
        self.columns = COLUMNS3D if self.vertical else COLUMNS
        self.read_state = state3d_from_ned_cdr if self.vertical else state_from_ned_cdr

        self.path_pub = self.create_publisher(PathMsg, c.PATH.name, publisher_profile(c.PATH))
        self.obstacle_pub = self.create_publisher(MarkerArray, c.OBSTACLES.name, publisher_profile(c.OBSTACLES))
        self.status_pub = self.create_publisher(DiagnosticStatus, c.STATUS.name, publisher_profile(c.STATUS))
        # Only a participant owns an ack publisher: the dynamics counts them before its first step.
        self.ack_pub = self.create_publisher(Header, c.ACK.name, publisher_profile(c.ACK)) if self.ack else None
        # per-step topics are taken as CDR bytes (remus_msgs_py.cdr)
        self.create_subscription(Float64MultiArray, c.STATE_NED.name, self.on_state, topic_profile(c.STATE_NED),
                                 raw=True)
        # With the debug topic required (remus-autopilot) its 'rudder' field is the command, the
        # same double as on the rudder topic, so one message per step reaches us instead of two.
        self.rudder_sub = None if self.require_debug else self.create_subscription(
            JointState, c.RUDDER.name, self.on_rudder, topic_profile(c.RUDDER), raw=True)
        self.debug_sub = self.create_subscription(Float64MultiArray, c.DEBUG.name, self.on_debug,
                                                  topic_profile(c.DEBUG), raw=True)

        self.path_pub.publish(path_msg(start, wps))
        self.obstacle_pub.publish(obstacle_markers([o.name for o in self.s.obstacles],
                                                   [o.points for o in self.s.obstacles]))
        self.j = 0
        self.rows: dict[int, list[float]] = {}
        self.states3d: dict[int, tuple[float, ...]] = {}
        self.rudders: dict[int, float] = {}
        self.debugs: dict[int, dict[str, float]] = {}
        self.reached: list[tuple[int, float]] = []
        self.last_ns = -1
        self.outcome: tuple[str, str] | None = None
        self.finished_at = 0.0
        self.written = False
        self.nearest = math.inf
        self.t = 0.0
        self.next_progress = 0.0
        self.wall0 = time.monotonic()
        self.bad = BadMessages(self.get_logger())
        self.warned_unmatched = False
        self.degraded: dict[int, str] = {}  # stamp -> why the answer to it was degraded
        self.degraded_now = ''
        self.abort_ns: int | None = None
        self.publish_status('waiting')
        self.get_logger().info(f'scenario {self.s.name} ({self.s.mode} mode): {len(wps)} waypoints, '
                               f'{len(self.s.obstacles)} obstacles, {opts["mode"]}'
                               + (f', lockstep participant {self.ack_name!r}' if self.ack else ''))

    def publish_status(self, state: str, reason: str = '') -> None:
        self.status_pub.publish(status_msg(state, self.j, len(self.track), self.t, reason,
                                           self.degraded_now))

    # -- the state stream --------------------------------------------------------------------

    def on_state(self, data: bytes) -> None:
        try:
            t, x = self.read_state(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        ns = c.stamp_ns(t)
        if ns <= self.last_ns:
            if ns == self.last_ns and self.outcome is None:
                self.acknowledge(ns)  # lockstep resend
            return
        if self.outcome is not None:
            return
        first = self.last_ns < 0
        self.last_ns = ns
        self.t = t
        j = self.j
        los = line_of_sight(self.track, j, x[0], x[1], self.guidance)
        self.rows[ns] = [t, x[0], x[1], x[2], x[3], x[4], math.nan, 0.0, float(j), math.nan, math.nan, 0.0]
        if self.vertical:
            self.states3d[ns] = (t, *x)
        if first:
            self.publish_status('running')
        if waypoint_reached(self.track, j, los, self.guidance.look_ahead):  # Thesis eq. 45
            self.reached.append((j, t))
            if j == len(self.track) - 1:
                self.finish('complete')
                return
            self.j = j + 1
            self.publish_status('running')
            self.get_logger().info(f'waypoint {j} reached at t={t} s')
        if int(round(t / self.s.dt)) >= self.steps:
            self.finish('aborted', f'duration {self.s.duration} s elapsed')
            return
        self.acknowledge(ns)

    def acknowledge(self, ns: int) -> None:
        """Ack a state only once the answers to it can reach us (rudder, and debug unless
        ``require_debug`` is false, as for a foreign autopilot without the debug topic).

        Until then the dynamics re-sends the state and the autopilot its cached answer, so a
        late match loses nothing.
        """
        if not self.ack:
            return
        answers = self.debug_sub if self.rudder_sub is None else self.rudder_sub
        if answers.get_publisher_count() < 1 or (
                self.require_debug and self.debug_sub.get_publisher_count() < 1):
            if not self.warned_unmatched:
                self.warned_unmatched = True
                self.get_logger().info('waiting for the rudder and debug publishers before acking')
            return
        self.ack_pub.publish(ack_cdr(ns, self.ack_name))

    def on_rudder(self, data: bytes) -> None:
        try:
            ns, delta = rudder_from_cdr(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        self.rudders[ns] = delta  # may arrive before its state: different writers, no ordering

    def on_debug(self, data: bytes) -> None:
        try:
            d = debug_from_cdr(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        self.nearest = d['nearest_contact']
        ns = c.stamp_ns(d['t'])
        self.debugs[ns] = d
        if self.rudder_sub is None:
            self.rudders[ns] = d['rudder']
        self.on_degraded(ns, d)

    def on_degraded(self, ns: int, d: dict[str, float]) -> None:
        """A NaN ``nearest_contact``: the answer to ``ns`` held a lost ping (degraded.py)."""
        decision = on_ping(self.s.autopilot.on_sonar_loss, d['nearest_contact'] != d['nearest_contact'])
        if decision.reason:
            self.degraded[ns] = decision.reason
        if self.outcome is not None and (self.abort_ns is None or ns > self.abort_ns):
            return
        if decision.abort:
            self.abort_ns = ns
            for k in [k for k in self.rows if k > ns]:  # came before this answer: past the end
                del self.rows[k]
            self.t = d['t']
            self.degraded_now = decision.reason
            self.finish('aborted', f"sonar lost at t={d['t']} s (autopilot.on_sonar_loss: abort)")
            return
        if decision.reason != self.degraded_now:
            self.degraded_now = decision.reason
            self.publish_status('running')

    # -- the end -----------------------------------------------------------------------------

    def finish(self, state: str, reason: str = '') -> None:
        self.outcome = (state, reason)
        self.finished_at = time.monotonic()
        self.publish_status(state, reason)
        self.get_logger().info(f'mission {state} at t={self.t} s' + (f': {reason}' if reason else ''))

    def poll(self) -> None:
        now = time.monotonic()
        if self.run_dir is not None and now >= self.next_progress:
            self.next_progress = now + self.progress_period
            write_json_atomic(self.run_dir / 'progress.json', {
                't': self.t, 'wall': now - self.wall0, 'waypoint': self.j, 'waypoints': len(self.track),
                'nearest_contact': self.nearest if math.isfinite(self.nearest) else None,
                'state': 'running' if self.outcome is None else self.outcome[0]})
        if self.outcome is None or self.written:
            return
        have_all = all(k in self.rudders for k in self.rows) and (
            not self.debugs or all(k in self.debugs for k in self.rows))
        if have_all or now - self.finished_at > self.finish_timeout:
            self.write_outputs()

    def write_outputs(self) -> None:
        """Join states, rudder commands and debug values into the runner's columns and write them."""
        self.written = True
        order = sorted(self.rows)
        missing = [k for k in order if k not in self.rudders]
        if missing:
            self.get_logger().warning(f'{len(missing)} states have no rudder command answering them '
                                      f'(first at t={self.rows[missing[0]][0]} s)')
        if self.run_dir is None:
            return
        if self.vertical:
            nan3 = [math.nan] * len(c.DEBUG3D_FIELDS)
            debugs = [self.debugs.get(k) for k in order]
            data = table3d_from_messages(
                np.array([self.states3d[k] for k in order], dtype=np.float64).reshape(
                    -1, len(c.STATE_NED3D_FIELDS)),
                np.array([nan3 if d is None or len(d) != len(nan3) else [d[n] for n in c.DEBUG3D_FIELDS]
                          for d in debugs], dtype=np.float64).reshape(-1, len(nan3)),
                self.s.vehicle.fins, self.s.dt)
        else:
            data = np.array([self.rows[k] for k in order], dtype=np.float64).reshape(-1, len(COLUMNS))
            for i, k in enumerate(order):
                data[i, _COL['rudder']] = self.rudders.get(k, math.nan)
                d = self.debugs.get(k)
                if d is not None:
                    for name in ('psi_oa', 'cte', 'heading_error', 'in_window'):
                        data[i, _COL[name]] = d[name]
        write_csv(self.run_dir / 'trajectory.csv', data, self.columns)
        state, reason = self.outcome or ('aborted', '')
        times = [self.rows[k][0] for k in order]
        degraded = degraded_intervals(times, [self.degraded.get(k, '') for k in order]) if order else []
        write_json_atomic(self.run_dir / 'mission.json', {
            'state': state, 'reason': reason, 'completed': state == 'complete',
            'reached': [[j, t] for j, t in self.reached if self.abort_ns is None or
                        c.stamp_ns(t) <= self.abort_ns],
            'degraded': degraded, 'states': len(order),
            'missing_rudder': len(missing), 'debug': bool(self.debugs),
            'missing_debug': sum(1 for k in order if k not in self.debugs) if self.debugs else None})

    def poll_timeout(self) -> float:
        """0.1 s; 5 ms between the mission's end and its files written, which the launcher
        waits for to end the run."""
        return 0.005 if self.outcome is not None and not self.written else 0.1


def main(args: list[str] | None = None) -> NoReturn:
    """Console script ``remus-mission``."""
    node_main(MissionNode, args)
