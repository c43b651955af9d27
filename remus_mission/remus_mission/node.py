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

The trajectory is streamed, so a long run's memory stays flat (issue 13, ``bench/bench_soak.py``):
rows are appended in stamp order to ``trajectory.csv.part`` as soon as their answers are in (or
once they are :data:`ROW_WINDOW` steps older than the newest state, with what came), and the
file is renamed ``trajectory.csv`` at the end. It has the same bytes as
:func:`~remus_mission.results.write_csv` of the whole table. A run stopped before its end
leaves the rows written so far in ``trajectory.csv.part``.

Degraded mode (issue 13): a debug vector whose ``nearest_contact`` is NaN answers a state while
the autopilot holds a lost ping (``contract.LOST_PING_HEIGHT``). The node then reports
``degraded`` (``sonar_lost``) on the status topic (``contract.STATUS_KEYS``), writes the
intervals to mission.json (``degraded``, :func:`remus_autopilot.degraded.degraded_intervals`,
as the runner's summary) and, under ``autopilot.on_sonar_loss: abort``, aborts at that state
(the trajectory ends there, as the runner's does, whatever state came in meanwhile).

In realtime it also reads ``/diagnostics``: when the dynamics' command watchdog aborts
(``contract.HEALTH_ABORTED`` set), the mission ends ``aborted`` with the watchdog's reason ("no
rudder command on /remus/rudder for S s ...") once it has taken the state of the abort (the
dynamics' last; or after ``finish_timeout`` if that state is lost), and the files are written at
once (the silent autopilot's answers are not waited for).

A 3-D (``vertical``) scenario's trajectory has the 3-D runner's columns
(:data:`~remus_mission.runner3d.COLUMNS3D`): the state's depth, pitch, heave, pitch rate and
surge, the 3-D debug vector's commands, and the applied fins, moved from the state's applied
angles towards the commands by the same law the dynamics applies
(:func:`~remus_mission.runner3d.table3d_from_messages`, which a bag's reader uses too).
"""
from __future__ import annotations

import csv
import json
import math
import os
import time
from pathlib import Path
from typing import IO, Any, NoReturn

import numpy as np
from rclpy.node import Node

from remus_autopilot.degraded import degraded_intervals, on_ping
from remus_autopilot.guidance import line_of_sight, make_track, waypoint_reached
from remus_dynamics.navigation import NavEstimate, advance_estimate, initial_estimate
from remus_msgs_py import contract as c
from remus_msgs_py.ros.convert import (ConvertError, ack_cdr, debug_from_cdr, obstacle_markers, path_msg,
                                   rudder_from_cdr, state_from_ned_cdr, status_msg)
from remus_msgs_py.ros.nodes import BadMessages, node_main
from remus_msgs_py.params import ConfigError
from remus_msgs_py.ros.convert3d import state3d_from_ned_cdr
from remus_msgs_py.ros.qos import topic_profile
from remus_msgs_py.ros.rosparams import declare_mapping
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Path as PathMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, Header
from visualization_msgs.msg import MarkerArray

from .results import INT_COLUMNS
from .runner import COLUMNS
from .runner3d import COLUMNS3D, table3d_from_messages
from .obstacles import points_at
from .scenario import find_scenario, load_scenario

__all__ = ['MissionNode', 'ROW_WINDOW', 'TrajectoryFile', 'main', 'write_json_atomic']

_COL = {name: i for i, name in enumerate(COLUMNS)}
_DEBUG_COLUMNS = ('psi_oa', 'cte', 'heading_error', 'in_window')

ROW_WINDOW = 4096
"""Steps a row waits for its answers before it is written without them: far beyond the lockstep
``lag`` (<= 64) and, in realtime, 12.8 s of wall time at 20x. An answer later than that is
counted (``late_answers`` in mission.json) and not written, so a run's memory stays bounded."""


def write_json_atomic(path: Path, data: object) -> None:
    """Write JSON so a reader never sees half a file (write a temporary, then rename)."""
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(json.dumps(data), encoding='utf-8')
    os.replace(tmp, path)


class TrajectoryFile:
    """A run CSV written a block of rows at a time, in the bytes of
    :func:`~remus_mission.results.write_csv` (integer columns as integers, floats by ``repr``),
    into ``PATH.part``, renamed to ``path`` by :meth:`close`: a reader never sees half a file."""

    def __init__(self, path: Path, columns: tuple[str, ...]) -> None:
        self.path = path
        self.part = path.with_name(path.name + '.part')
        self.is_int = [name in INT_COLUMNS for name in columns]
        self.fh: IO[str] = open(self.part, 'w', newline='', encoding='utf-8')
        self.out = csv.writer(self.fh)
        self.out.writerow(columns)

    def append(self, data: np.ndarray[Any, np.dtype[np.float64]]) -> None:
        """Rows of ``data``, shape (n, len(columns))."""
        is_int = self.is_int
        for row in data:
            self.out.writerow([str(int(v)) if i and math.isfinite(v) else repr(float(v))
                               for v, i in zip(row, is_int)])
        self.fh.flush()  # whole rows on disk: a run killed before its end leaves them in PATH.part

    def close(self) -> None:
        self.fh.close()
        os.replace(self.part, self.path)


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
        # issue 12: with the navigation estimate the autopilot switches waypoints on what the
        # vehicle believes; the mission follows it there, rebuilding the estimate from the true
        # states with the dynamics' own function, while its trajectory keeps the truth
        self.nav = self.s.navigation if self.s.navigation.enabled else None
        self.believed: tuple[NavEstimate, Any] | None = None  # the estimate, the state it is at
        self.vertical = self.s.vertical
        self.columns = COLUMNS3D if self.vertical else COLUMNS
        self.read_state = state3d_from_ned_cdr if self.vertical else state_from_ned_cdr

        self.path_pub = self.create_publisher(PathMsg, c.PATH.name, topic_profile(c.PATH))
        self.obstacle_pub = self.create_publisher(MarkerArray, c.OBSTACLES.name, topic_profile(c.OBSTACLES))
        self.status_pub = self.create_publisher(DiagnosticStatus, c.STATUS.name, topic_profile(c.STATUS))
        # Only a participant owns an ack publisher: the dynamics counts them before its first step.
        self.ack_pub = self.create_publisher(Header, c.ACK.name, topic_profile(c.ACK)) if self.ack else None
        # per-step topics are taken as CDR bytes (remus_msgs_py.cdr)
        self.create_subscription(Float64MultiArray, c.STATE_NED.name, self.on_state, topic_profile(c.STATE_NED),
                                 raw=True)
        # With the debug topic required (remus-autopilot) its 'rudder' field is the command, the
        # same double as on the rudder topic, so one message per step reaches us instead of two.
        self.rudder_sub = None if self.require_debug else self.create_subscription(
            JointState, c.RUDDER.name, self.on_rudder, topic_profile(c.RUDDER), raw=True)
        self.debug_sub = self.create_subscription(Float64MultiArray, c.DEBUG.name, self.on_debug,
                                                  topic_profile(c.DEBUG), raw=True)
        if opts['mode'] == 'realtime':  # the dynamics' watchdog abort (lockstep has no health)
            self.create_subscription(DiagnosticArray, c.DIAGNOSTICS.name, self.on_diagnostics,
                                     topic_profile(c.DIAGNOSTICS))

        self.path_pub.publish(path_msg(start, wps))
        self.obstacle_pub.publish(obstacle_markers([o.name for o in self.s.obstacles],
                                                   [o.points for o in self.s.obstacles]))
        self.motions = self.s.obstacle_motions if self.s.moving else ()  # issue 12: re-published
        self.next_markers = 1.0  # [s] of simulation time: moving obstacles' markers once a second
        self.j = 0
        # rows not yet written (stamp order) and the answers not yet joined to a written row
        self.rows: dict[int, list[float]] = {}
        self.states3d: dict[int, tuple[float, ...]] = {}
        self.rudders: dict[int, float] = {}
        self.debugs: dict[int, dict[str, float]] = {}
        self.window_ns = c.stamp_ns(ROW_WINDOW * self.s.dt)
        self.trajectory: TrajectoryFile | None = None
        self.flushed_ns = -1  # the newest stamp written
        self.n_rows = 0  # rows written
        self.n_missing = 0  # written without a rudder command
        self.first_missing_t: float | None = None
        self.n_missing_debug = 0  # written without a debug vector
        self.debug_seen = False
        self.unanswered: set[int] = set()  # rows written without an answer, the last 2 windows
        self.late_answers = 0  # answers that came for those (not in the file)
        self.degraded_marks: list[tuple[float, str]] = []  # written rows where the reason changed
        self.degraded_last: tuple[float, str] | None = None  # the last written row's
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
        self.answers_expected = True  # False once the autopilot is known silent (watchdog abort)
        self.watchdog_abort: tuple[int, str, float] | None = None  # (stamp, reason, wall) to end at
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
        if self.motions and t >= self.next_markers:
            self.next_markers = t + 1.0
            self.obstacle_pub.publish(obstacle_markers([o.name for o in self.s.obstacles],
                                                       points_at(self.s.obstacles, self.motions, t)))
        j = self.j
        north, east = self.position(t, x)
        los = line_of_sight(self.track, j, north, east, self.guidance)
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
        if self.watchdog_abort is not None and ns >= self.watchdog_abort[0]:
            self.finish('aborted', self.watchdog_abort[1])
            return
        self.acknowledge(ns)

    def position(self, t: float, x: Any) -> tuple[float, float]:
        """Where the autopilot believes the vehicle is at the state ``x`` (time ``t`` [s]): the
        truth without the navigation estimate, else the estimate advanced from the previous
        state (:func:`remus_dynamics.navigation.advance_estimate`; a state missed in realtime
        is not made up for)."""
        if self.nav is None:
            return x[0], x[1]
        if self.believed is None:
            est = initial_estimate(x[0], x[1])
        else:
            est, prev = self.believed
            est = advance_estimate(self.nav, est, self.s.seed, int(round(t / self.s.dt)), t,
                                   self.s.dt, prev[2], self.s.vehicle.speed, prev[3], x[0], x[1])
        self.believed = (est, x)
        return est.north, est.east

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
        if ns <= self.flushed_ns:
            self.late_answer(ns)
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
        self.debug_seen = True
        if ns <= self.flushed_ns:
            self.late_answer(ns)
        else:
            self.debugs[ns] = d
            if self.rudder_sub is None:
                self.rudders[ns] = d['rudder']
        self.on_degraded(ns, d)

    def late_answer(self, ns: int) -> None:
        """An answer to a row already written: a repeat (a lockstep re-send, a restarted autopilot
        answering held states) is dropped; the first to a row written without it is counted."""
        if ns in self.unanswered:
            self.unanswered.discard(ns)
            self.late_answers += 1

    def on_degraded(self, ns: int, d: dict[str, float]) -> None:
        """A NaN ``nearest_contact``: the answer to ``ns`` held a lost ping (degraded.py)."""
        decision = on_ping(self.s.autopilot.on_sonar_loss, d['nearest_contact'] != d['nearest_contact'])
        if decision.reason and ns > self.flushed_ns:
            self.degraded[ns] = decision.reason
        if self.outcome is not None and (self.abort_ns is None or ns > self.abort_ns):
            return
        if decision.abort:
            self.abort_ns = ns
            for k in [k for k in self.rows if k > ns]:  # came before this answer: past the end
                del self.rows[k]
            if self.flushed_ns > ns:
                self.get_logger().warning(f'the abort at t={d["t"]} s came after later rows were written '
                                          f'(more than {ROW_WINDOW} steps late): trajectory.csv goes on')
            self.t = d['t']
            self.degraded_now = decision.reason
            self.finish('aborted', f"sonar lost at t={d['t']} s (autopilot.on_sonar_loss: abort)")
            return
        if decision.reason != self.degraded_now:
            self.degraded_now = decision.reason
            self.publish_status('running')

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """Realtime: the dynamics' health; its watchdog's abort ends the mission aborted."""
        for status in msg.status:
            if status.name != c.HEALTH_STATUS or self.outcome is not None:
                continue
            aborted = next((kv.value for kv in status.values if kv.key == c.HEALTH_ABORTED), '')
            if aborted and self.watchdog_abort is None:
                try:
                    ns = c.stamp_ns(float(aborted))
                except (ValueError, OverflowError):
                    self.bad.drop(ConvertError(f'{c.DIAGNOSTICS.name}: {c.HEALTH_ABORTED}={aborted!r}, '
                                               'expected a time [s]'))
                    continue
                self.answers_expected = False
                self.watchdog_abort = (ns,
                                       status.message or f'command watchdog abort at t={aborted} s',
                                       time.monotonic())
                if self.last_ns >= self.watchdog_abort[0]:  # else on that state (on_state)
                    self.finish('aborted', self.watchdog_abort[1])

    # -- the end -----------------------------------------------------------------------------

    def finish(self, state: str, reason: str = '') -> None:
        self.outcome = (state, reason)
        self.finished_at = time.monotonic()
        self.publish_status(state, reason)
        self.get_logger().info(f'mission {state} at t={self.t} s' + (f': {reason}' if reason else ''))

    def poll(self) -> None:
        now = time.monotonic()
        if now >= self.next_progress:
            self.write_progress(now)
        if self.written:
            return
        wd = self.watchdog_abort
        if self.outcome is None and wd is not None and now - wd[2] > self.finish_timeout:
            self.finish('aborted', wd[1])  # the abort's own state never came (lost)
        if self.outcome is None:
            self.write_rows(self.ready_rows())
            return
        have_all = self.n_missing == 0 and all(k in self.rudders for k in self.rows) and (
            not self.debug_seen or (self.n_missing_debug == 0 and all(k in self.debugs for k in self.rows)))
        if have_all or not self.answers_expected or now - self.finished_at > self.finish_timeout:
            self.write_outputs()

    def write_progress(self, now: float) -> None:
        """progress.json, every ``progress_period`` and once with the outcome."""
        self.next_progress = now + self.progress_period
        if self.run_dir is not None:
            write_json_atomic(self.run_dir / 'progress.json', {
                't': self.t, 'wall': now - self.wall0, 'waypoint': self.j, 'waypoints': len(self.track),
                'nearest_contact': self.nearest if math.isfinite(self.nearest) else None,
                'state': 'running' if self.outcome is None else self.outcome[0]})

    def answered(self, k: int) -> bool:
        """Row ``k`` has its rudder and, once the debug topic has spoken, its debug vector."""
        return k in self.rudders and (k in self.debugs or not self.debug_seen)

    def ready_rows(self) -> list[int]:
        """The oldest rows, in stamp order, up to the first still waiting for its answers
        (within :data:`ROW_WINDOW` steps of the newest state)."""
        ready = []
        for k in self.rows:  # insertion order: states are taken in increasing stamp order
            if not self.answered(k) and self.last_ns - k <= self.window_ns:
                break
            ready.append(k)
        return ready

    def write_rows(self, order: list[int]) -> None:
        """Join rows ``order`` (stamp order, the oldest not written) with their answers, append
        them to the trajectory and forget them."""
        if not order:
            return
        data = self.table(order)
        if self.run_dir is not None:
            if self.trajectory is None:
                self.trajectory = TrajectoryFile(self.run_dir / 'trajectory.csv', self.columns)
            self.trajectory.append(data)
        for k in order:
            t = self.rows[k][0]
            if k not in self.rudders:
                self.n_missing += 1
                self.first_missing_t = t if self.first_missing_t is None else self.first_missing_t
            if k not in self.debugs:
                self.n_missing_debug += 1
            if not self.answered(k):
                self.unanswered.add(k)
            why = self.degraded.pop(k, '')
            if why != (self.degraded_last or (0.0, ''))[1]:
                self.degraded_marks.append((t, why))
            self.degraded_last = (t, why)
            del self.rows[k]
            self.states3d.pop(k, None)
            self.rudders.pop(k, None)
            self.debugs.pop(k, None)
        self.n_rows += len(order)
        self.flushed_ns = order[-1]
        for answers in (self.rudders, self.debugs, self.degraded):
            for k in [k for k in answers if k <= self.flushed_ns]:  # answers to no row taken
                del answers[k]
        if self.unanswered:
            self.unanswered -= {k for k in self.unanswered if k < self.flushed_ns - 2 * self.window_ns}

    def table(self, order: list[int]) -> np.ndarray[Any, np.dtype[np.float64]]:
        """Rows ``order`` in the runner's columns, shape (len(order), len(columns)): the states
        joined with the rudder commands and debug values answering them (NaN where none came)."""
        if self.vertical:
            nan3 = [math.nan] * len(c.DEBUG3D_FIELDS)
            debugs = [self.debugs.get(k) for k in order]
            return table3d_from_messages(  # row by row, so a block of rows is the whole table's
                np.array([self.states3d[k] for k in order], dtype=np.float64).reshape(
                    -1, len(c.STATE_NED3D_FIELDS)),
                np.array([nan3 if d is None or len(d) != len(nan3) else [d[n] for n in c.DEBUG3D_FIELDS]
                          for d in debugs], dtype=np.float64).reshape(-1, len(nan3)),
                self.s.vehicle.fins, self.s.dt)
        data = np.array([self.rows[k] for k in order], dtype=np.float64).reshape(-1, len(COLUMNS))
        for i, k in enumerate(order):
            data[i, _COL['rudder']] = self.rudders.get(k, math.nan)
            d = self.debugs.get(k)
            if d is not None:
                for name in _DEBUG_COLUMNS:
                    data[i, _COL[name]] = d[name]
        return data

    def write_outputs(self) -> None:
        """Write the rows still held, close the trajectory and write mission.json."""
        self.written = True
        self.write_rows(list(self.rows))
        if self.n_missing:
            self.get_logger().warning(f'{self.n_missing} states have no rudder command answering them '
                                      f'(first at t={self.first_missing_t} s)')
        if self.late_answers:
            self.get_logger().warning(f'{self.late_answers} answers came more than {ROW_WINDOW} steps '
                                      'after their state and are not in trajectory.csv')
        if self.run_dir is None:
            return
        if self.trajectory is None:
            self.trajectory = TrajectoryFile(self.run_dir / 'trajectory.csv', self.columns)
        self.trajectory.close()
        self.write_progress(time.monotonic())
        state, reason = self.outcome or ('aborted', '')
        marks = self.degraded_marks + ([self.degraded_last] if self.degraded_last is not None else [])
        degraded = degraded_intervals([t for t, _ in marks], [why for _, why in marks]) if marks else []
        write_json_atomic(self.run_dir / 'mission.json', {
            'state': state, 'reason': reason, 'completed': state == 'complete',
            'reached': [[j, t] for j, t in self.reached if self.abort_ns is None or
                        c.stamp_ns(t) <= self.abort_ns],
            'degraded': degraded, 'states': self.n_rows,
            'missing_rudder': self.n_missing, 'debug': self.debug_seen,
            'missing_debug': self.n_missing_debug if self.debug_seen else None,
            **({'late_answers': self.late_answers} if self.late_answers else {})})

    def poll_timeout(self) -> float:
        """0.1 s; 5 ms between the mission's end and its files written, which the launcher
        waits for to end the run."""
        return 0.005 if self.outcome is not None and not self.written else 0.1


def main(args: list[str] | None = None) -> NoReturn:
    """Console script ``remus-mission``."""
    node_main(MissionNode, args)
