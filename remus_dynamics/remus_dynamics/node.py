"""``remus-dynamics``: integrates the steering model on rudder commands; owns simulation time.

Publishes, per step i (stamp t_i = i dt): the lossless NED state, the REP-105 Odometry and the
viewer pose, and ``/clock`` before them on every step or, with ``clock_period``, once per that
much simulated time (names and QoS from :mod:`remus_msgs_py.contract`). Two modes:

* ``lockstep``: state i+1 is computed only once the rudder answering state i and an ack from
  every name in ``lockstep.participants`` are in (:mod:`remus_msgs_py.lockstep`); deterministic.
* ``realtime``: one step every ``dt / rate`` wall seconds, zero-order hold on the latest rudder.

With ``vertical:=true`` (a 3-D scenario) it steps the 3-D plant instead
(:func:`remus_dynamics.plant3d.advance3d` after :func:`~remus_dynamics.plant3d.apply_fins`, as
``remus_mission.runner3d`` does): the state carries depth, pitch, heave, pitch rate, surge and
the applied fins (``contract.STATE_NED3D_FIELDS``), and a step waits for the stern-plane and
speed commands too. ``start.depth`` [m] is the initial depth.

Faults (issue 13, parameters ``faults.*``, :class:`remus_dynamics.faults.RudderFaults`): the
command answering state i becomes the fin angle through
:func:`remus_dynamics.faults.apply_rudder_faults` at step i, as the runner does; in realtime on
the held command of each tick. ``faults.state_drop``: a dropped state's first copy is not
published on the NED state topic (the Odometry and pose still are); in lockstep the re-send
after ``lockstep.resend_period`` delivers it, so the run equals one without the fault; in
realtime no one gets it. Planar runs only.

Command watchdog (realtime): after ``watchdog.centre_after`` wall seconds without a rudder
command the rudder is centred (0 rad) instead of held; after ``silence_timeout`` it aborts: it
stops stepping, writes ``realtime.json`` (with a ``watchdog`` object) and publishes a last
``/diagnostics`` with ``contract.HEALTH_ABORTED`` set, level ERROR and the reason ("no rudder
command on ... for S s") as its message, on which remus-mission ends the mission ``aborted``. If
no ``complete``/``aborted`` status follows within another ``silence_timeout`` (no mission node),
it ends with exit code 3 and that reason. A command ends the centring.

It stops stepping when the mission status says ``complete`` or ``aborted`` or after
``duration``, and keeps spinning until it is stopped. A silent participant ends the node with
exit code 3 and an error naming what is missing. This node does not use ``use_sim_time``: it is
the clock.
"""
from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Any, NoReturn

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, Header

import remus_msgs_py.tf as tf
from remus_msgs_py import contract as c
from remus_msgs_py.lockstep import (ANSWERS3D, RUDDER_ANSWER, SPEED_ANSWER, STERN_ANSWER, Await,
                                    Lagging, clock_due)
from remus_msgs_py.params import ConfigError, build, to_mapping
from remus_msgs_py.ros.convert import (ConvertError, ack_from_cdr, clock_cdr, odometry_cdr, pose_cdr,
                                       rudder_from_cdr, state_ned_cdr, status_from_msg)
from remus_msgs_py.ros.convert3d import (odometry3d_cdr, pose3d_cdr, speed_command_from_cdr,
                                         state_ned3d_cdr, stern_plane_from_cdr)
from remus_msgs_py.ros.live_tf import live_tf
from remus_msgs_py.ros.nodes import BadMessages, NodeExit, node_main
from remus_msgs_py.ros.qos import topic_profile
from remus_msgs_py.ros.rosparams import declare_mapping

from .diving import DivingState
from .faults import (RudderFaults, WatchdogStage, apply_rudder_faults, initial_rudder_faults,
                     state_dropped, watchdog_stage)
from .health import RealtimeHealth, flat
from .integrators import make_stepper
from .model import Current, VehicleState, linear_steering
from .navigation import NavigationParams, advance_estimate, initial_estimate
from .params import DynamicsParams, VehicleParams, default_vehicle_data
from .plant3d import Plant3D, advance3d, apply_fins, compile_vehicle3d, initial_plant3d
from .run_params import RunParams

__all__ = ['DynamicsNode', 'RunParams', 'main']


class DynamicsNode(Node):
    """The dynamics process; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('remus_dynamics')
        source = f'ROS parameters of {self.get_fully_qualified_name()}'
        vehicle = build(VehicleParams, declare_mapping(self, default_vehicle_data(), 'vehicle'),
                        source, 'vehicle')
        dyn = build(DynamicsParams, declare_mapping(self, to_mapping(DynamicsParams()), 'dynamics'),
                    source, 'dynamics')
        self.p = build(RunParams, declare_mapping(self, to_mapping(RunParams()), ''), source)
        self.faults = build(RudderFaults, declare_mapping(self, to_mapping(RudderFaults()), 'faults'),
                            source, 'faults')
        if self.faults.enabled and self.p.vertical:
            raise ConfigError(source, 'faults', 'rudder faults are planar so far (docs/faults.md)')
        self.rudder_faults = initial_rudder_faults(self.faults, self.p.dt)
        self.nav = build(NavigationParams, declare_mapping(self, to_mapping(NavigationParams()),
                                                           'navigation'), source, 'navigation')
        if self.nav.enabled and self.p.vertical:
            raise ConfigError(source, 'navigation.enabled', 'the navigation estimate is planar so far')
        self.model = linear_steering(vehicle)
        self.current = Current(self.p.current.north, self.p.current.east)
        self.stepper = make_stepper(dyn.integrator, self.model, self.p.dt, substeps=dyn.substeps,
                                    current=self.current)
        self.steps = int(math.floor(self.p.duration / self.p.dt + 1e-9))
        self.clock_interval = self.p.clock_interval
        s = self.p.start
        self.x = VehicleState(s.north, s.east, math.radians(s.psi_deg), s.v, s.r)
        self.est = initial_estimate(s.north, s.east)  # the navigation estimate (when enabled)
        self.memory: Any = None
        self.vertical = self.p.vertical
        self.answers = ANSWERS3D if self.vertical else (RUDDER_ANSWER,)
        self.plant: Plant3D | None = None
        if self.vertical:
            self.vehicle3d = compile_vehicle3d(vehicle, self.p.dt, integrator=dyn.integrator,
                                               substeps=dyn.substeps, current=self.current)
            self.plant = initial_plant3d(self.vehicle3d, self.x, DivingState(0.0, 0.0, 0.0, s.depth))
        self.step = 0
        ls = self.p.lockstep
        self.lagging_names = frozenset(ls.lagging)
        self.participants = frozenset(ls.participants) - self.lagging_names  # every step
        self.lagging = Lagging.start(self.lagging_names)
        self.held_by_lagging = 0  # times a step was held for a lagging participant to catch up

        self.clock_pub = self.create_publisher(Clock, c.CLOCK.name, topic_profile(c.CLOCK))
        self.ned_pub = self.create_publisher(Float64MultiArray, c.STATE_NED.name, topic_profile(c.STATE_NED))
        self.odom_pub = self.create_publisher(Odometry, c.STATE.name, topic_profile(c.STATE))
        self.pose_pub = self.create_publisher(PoseStamped, c.POSE.name, topic_profile(c.POSE))
        self.nav_pub = (self.create_publisher(Float64MultiArray, c.NAV_STATE_NED.name,
                                              topic_profile(c.NAV_STATE_NED))
                        if self.nav.enabled else None)
        self.live_tf = live_tf(self, self.p.publish_tf)  # None without tf2_msgs (the PyPI wheels)
        # the hot path publishes and takes CDR bytes (remus_msgs_py.cdr): no Python message objects
        self.rudder_sub = self.create_subscription(JointState, c.RUDDER.name, self.on_rudder,
                                                   topic_profile(c.RUDDER), raw=True)
        self.ack_sub = self.create_subscription(Header, c.ACK.name, self.on_ack, topic_profile(c.ACK),
                                                raw=True)
        self.create_subscription(DiagnosticStatus, c.STATUS.name, self.on_status, topic_profile(c.STATUS))
        if self.vertical:  # 3-D only: a planar run has no such topics
            self.stern_sub = self.create_subscription(JointState, c.STERN_PLANE.name, self.on_stern,
                                                      topic_profile(c.STERN_PLANE), raw=True)
            self.speed_sub = self.create_subscription(TwistStamped, c.SPEED_COMMAND.name,
                                                      self.on_speed, topic_profile(c.SPEED_COMMAND),
                                                      raw=True)

        now = time.monotonic()
        self.created_at = now
        self.started = False
        self.stopped = False
        self.awaiting: Await | None = None
        self.sent_at = now
        self.last_send = now
        self.delta = 0.0  # realtime: last rudder (zero-order hold)
        self.delta_ns = -1
        self.dt_ns = c.stamp_ns(self.p.dt)
        self.held = {STERN_ANSWER: (0.0, -1), SPEED_ANSWER: (vehicle.speed, -1)}  # realtime, 3-D
        self.last_rudder_at = now
        self.next_tick = now
        self.ticked = False
        self.bad = BadMessages(self.get_logger())
        self.health: RealtimeHealth | None = None
        self.health_written = False
        self.watchdog: WatchdogStage = 'hold'
        self.watchdog_log: dict[str, Any] = {'centred_steps': 0, 'centrings': 0,
                                             'first_centred_t': None, 'longest_silence_s': 0.0,
                                             'aborted_t': None}
        self.dropped_states = 0
        self.silence_at_return = 0.0
        self.abort_reason = ''  # the watchdog's, once it aborted
        self.abort_deadline: float | None = None  # [monotonic s] for a mission node to end it
        if self.p.mode == 'realtime':  # issue 13: how well the loop keeps up, step by step
            self.health = RealtimeHealth(self.p.dt / self.p.rate)
            self.diag_pub = self.create_publisher(DiagnosticArray, c.DIAGNOSTICS.name,
                                                  topic_profile(c.DIAGNOSTICS))
            self.diag_at = now
        self.get_logger().info(
            f'{self.p.mode} dt={self.p.dt} s, {self.steps} steps max, integrator {dyn.integrator}'
            + (', 3-D (vertical)' if self.vertical else '')
            + (f', ack participants {sorted(self.participants)}' if self.participants else '')
            + (f', lagging up to {ls.lag} steps: {sorted(self.lagging_names)}' if ls.lagging else '')
            + (f', rate {self.p.rate}x' if self.p.mode == 'realtime' else '')
            + (f', /clock every {self.clock_interval:g} s' if self.clock_interval > self.p.dt else ''))

    # -- publishing ----------------------------------------------------------------------

    def t(self) -> float:
        """Simulation time of the current state, computed as the runner does (i * dt)."""
        return self.step * self.p.dt

    def publish_state(self, first: bool = True) -> None:
        """Publish the current state on every state topic (clock first, NED hot path next).

        With ``skip_unsubscribed`` the Odometry and the pose are not built for nobody; a run with
        a recording participant turns that off, so no subscriber matching late can miss one.
        The ``first`` copy of a state ``faults.state_drop`` drops skips the NED topic.
        """
        t = self.t()
        ns = c.stamp_ns(t)
        if self.p.publish_clock and clock_due(t, self.clock_interval):
            self.clock_pub.publish(clock_cdr(ns))
        skip = self.p.skip_unsubscribed
        if self.plant is not None:
            x3 = self.state3d(self.plant)
            self.ned_pub.publish(state_ned3d_cdr(t, x3))
            if not skip or self.odom_pub.get_subscription_count():
                self.odom_pub.publish(odometry3d_cdr(ns, x3, self.current))
            if not skip or self.pose_pub.get_subscription_count():
                self.pose_pub.publish(pose3d_cdr(ns, x3))
            if self.live_tf is not None:
                self.live_tf.publish(tf.map_to_base(ns, x3[0], x3[1], x3[2], x3[5], x3[6]))
            self.last_send = time.monotonic()
            if self.health is not None:
                self.health.published(self.step, self.last_send)
            return
        if first and self.faults.state_drop > 0.0 and state_dropped(self.faults, self.step):
            self.dropped_states += 1
        else:
            if self.nav_pub is not None:  # what the vehicle believes, for its autopilot
                self.nav_pub.publish(state_ned_cdr(t, self.x._replace(north=self.est.north,
                                                                      east=self.est.east)))
            self.ned_pub.publish(state_ned_cdr(t, self.x))
        if not skip or self.odom_pub.get_subscription_count():
            self.odom_pub.publish(odometry_cdr(ns, self.x, self.model.speed, self.current))
        if not skip or self.pose_pub.get_subscription_count():
            self.pose_pub.publish(pose_cdr(ns, self.x))
        if self.live_tf is not None:
            self.live_tf.publish(tf.map_to_base(ns, self.x.north, self.x.east, self.x.psi))
        self.last_send = time.monotonic()
        if self.health is not None:
            self.health.published(self.step, self.last_send)

    @staticmethod
    def state3d(plant: Plant3D) -> tuple[float, ...]:
        """The 3-D state vector after ``t`` (layout ``contract.STATE_NED3D_FIELDS``)."""
        xd = plant.xd
        return (*plant.x, xd.z, xd.theta, xd.w, xd.q, plant.u, plant.rudder, plant.stern)

    def send_step(self) -> None:
        """Publish state i and start waiting for its answers (lockstep)."""
        self.awaiting = Await.start(c.stamp_ns(self.t()), self.participants, self.answers)
        self.publish_state()
        self.sent_at = self.last_send

    # -- callbacks -----------------------------------------------------------------------

    def on_rudder(self, data: bytes) -> None:
        try:
            ns, delta = rudder_from_cdr(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        if self.p.mode == 'realtime':
            newest = c.stamp_ns(self.t())
            if ns > newest:  # answers a state not published yet: would hide every later rudder
                self.bad.drop(ConvertError(f'{c.RUDDER.name}: stamped t={ns / 1e9} s, after the '
                                           f'newest state (t={newest / 1e9} s)'))
                if self.health is not None:
                    self.health.dropped_command()
                return
            if ns >= self.delta_ns:
                self.delta, self.delta_ns = delta, ns
            elif self.health is not None:
                self.health.late_command()
            if self.health is not None:
                self.health.answered(round(ns / self.dt_ns), time.monotonic())
            self.silence_at_return = time.monotonic() - self.last_rudder_at
            self.last_rudder_at = time.monotonic()
            if self.watchdog != 'hold' and not self.abort_reason:  # (an abort stays one)
                self.on_silence(self.last_rudder_at)
            return
        if self.awaiting is not None:
            self.awaiting = self.awaiting.with_rudder(ns, delta)
            self.advance_if_answered()

    def on_stern(self, data: bytes) -> None:
        try:
            ns, delta_s = stern_plane_from_cdr(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        self.on_answer(STERN_ANSWER, ns, delta_s)

    def on_speed(self, data: bytes) -> None:
        try:
            ns, speed = speed_command_from_cdr(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        self.on_answer(SPEED_ANSWER, ns, speed)

    def on_answer(self, name: str, ns: int, value: float) -> None:
        """A 3-D command answer (stern plane, speed): held (realtime) or awaited (lockstep)."""
        if self.p.mode == 'realtime':
            if ns <= c.stamp_ns(self.t()) and ns >= self.held[name][1]:
                self.held[name] = (value, ns)
            return
        if self.awaiting is not None:
            self.awaiting = self.awaiting.with_answer(ns, name, value)
            self.advance_if_answered()

    def on_ack(self, data: bytes) -> None:
        if self.awaiting is None:
            return
        try:
            ns, name = ack_from_cdr(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        if name in self.lagging_names:
            self.lagging = self.lagging.with_ack(ns, name)
        else:
            self.awaiting = self.awaiting.with_ack(ns, name)
        self.advance_if_answered()

    def on_status(self, msg: DiagnosticStatus) -> None:
        state = status_from_msg(msg).get('state', '')
        if state in ('complete', 'aborted'):
            self.abort_deadline = None  # a watchdog abort, if any, was taken
        if state in ('complete', 'aborted') and not self.stopped:
            self.stopped = True
            self.report_health(final=True)
            self.get_logger().info(f'mission {msg.message} at t={self.t()} s; stopped stepping'
                                   + (f'; waited {self.held_by_lagging} times for '
                                      f'{sorted(self.lagging_names)} to catch up'
                                      if self.lagging_names else '')
                                   + (f'; dropped the first copy of {self.dropped_states} states '
                                      '(faults.state_drop)' if self.faults.state_drop > 0.0 else ''))

    def advance_if_answered(self) -> None:
        """Lockstep: integrate and publish the next state once every answer is in."""
        aw = self.awaiting
        if aw is None or not aw.done or self.stopped:
            return
        if self.step >= self.steps:
            self.awaiting = None
            self.get_logger().info(f'duration {self.p.duration} s reached; waiting to be stopped')
            return
        if self.lagging_behind():
            self.held_by_lagging += 1
            return  # their next ack calls this again
        assert aw.delta is not None
        if self.plant is not None:
            self.step3d(aw.delta, aw.value(STERN_ANSWER), aw.value(SPEED_ANSWER))
        else:
            before = self.x
            self.x, self.memory = self.stepper(self.x, self.memory, self.applied(aw.delta))
            self.navigate(before)
        self.step += 1
        self.send_step()

    def navigate(self, before: VehicleState) -> None:
        """The navigation estimate at the step about to be counted, from the one the vehicle
        flew from ``before`` (:func:`remus_dynamics.navigation.advance_estimate`, as the runner)."""
        if self.nav_pub is not None:
            step = self.step + 1
            self.est = advance_estimate(self.nav, self.est, self.p.seed, step, step * self.p.dt,
                                        self.p.dt, before.psi, self.model.speed, before.v, self.x.north,
                                        self.x.east)

    def applied(self, delta: float) -> float:
        """The fin angle the rudder command ``delta`` gives over this step (rudder faults)."""
        if not self.faults.enabled:
            return delta
        out, self.rudder_faults = apply_rudder_faults(self.faults, self.rudder_faults, self.step,
                                                      self.p.dt, delta)
        return out

    def step3d(self, rudder: float, stern: float, speed: float) -> None:
        """The 3-D plant one step on under the commands (the fins move first), as the runner."""
        assert self.plant is not None
        v = self.vehicle3d
        rudder_applied, stern_applied = apply_fins(v, self.plant, rudder, stern)
        self.plant = advance3d(v, self.plant, rudder_applied, stern_applied, speed)
        self.x = self.plant.x

    def lagging_behind(self) -> list[str]:
        """Lagging participants that must catch up before state ``step + 1`` may go out."""
        oldest = self.step - self.p.lockstep.lag  # state they must hold by then
        if not self.lagging_names or oldest < 0:
            return []
        return self.lagging.behind(c.stamp_ns(oldest * self.p.dt))

    # -- wall clock ----------------------------------------------------------------------

    def poll_timeout(self) -> float:
        """Seconds until the next ``poll``: 10 ms while waiting for the peers (the first step
        is that much after the last of them appears), then the pace (realtime) or 0.1 s."""
        if not self.started:
            return 0.01
        if self.p.mode == 'realtime' and not self.stopped:
            return max(0.0, min(0.1, self.next_tick - time.monotonic()))
        return 0.1

    def poll(self) -> None:
        now = time.monotonic()
        if not self.started:
            missing = self.missing_peers()
            if not missing:
                self.started = True
                self.get_logger().info('all peers present; starting')
                if self.p.mode == 'lockstep':
                    self.send_step()
                else:  # realtime: the first state after start_settle (run_params)
                    self.next_tick = now + self.p.start_settle
                    self.last_rudder_at = self.next_tick
            elif now - self.created_at > self.p.lockstep.startup_timeout:
                raise NodeExit(3, f'gave up after {self.p.lockstep.startup_timeout:g} s waiting for '
                               + '; '.join(missing))
            return
        if self.stopped:
            if self.abort_deadline is not None and now > self.abort_deadline:
                raise NodeExit(3, f'{self.abort_reason}; no mission node ended the mission on it '
                                  f'within {self.p.silence_timeout:g} s')
            return
        if self.p.mode == 'realtime':
            self.realtime_tick(now)
            return
        if self.awaiting is None:
            return
        if now - self.sent_at > self.p.lockstep.timeout:
            raise NodeExit(3, self.silence_message(self.awaiting, now - self.sent_at))
        if not self.awaiting.done and now - self.last_send > self.p.lockstep.resend_period:
            self.publish_state(first=False)  # (a lagging peer behind is working through its queue: no resend)

    def report_health(self, final: bool = False) -> None:
        """Realtime: ``/diagnostics`` now, and ``realtime.json`` in the run folder (if given): the
        summary so far, which ``remus-sim run``'s live progress line shows; ``final`` (the mission
        ended, or the node stops before it did): the last of both, once, so the file is the
        last ``/diagnostics`` the recorder took."""
        if self.health is None or (final and self.health_written):
            return
        summary = self.health_summary()
        msg = DiagnosticArray()
        msg.header.stamp = Time(nanoseconds=c.stamp_ns(self.t())).to_msg()
        level = max(self.health.level(), {'hold': 0, 'centre': 1, 'abort': 2}[self.watchdog])
        status = DiagnosticStatus(level=bytes([level]), name=c.HEALTH_STATUS,
                                  message=self.abort_reason or (
                                      f"lateness p99 {summary['lateness_ms']['p99'] or 0:.2f} ms, "
                                      f"{summary['held_steps']} held, {summary['late_steps']} late "
                                      f"of {summary['steps']} steps"),
                                  hardware_id='remus-sim')
        status.values = [KeyValue(key=k, value=v) for k, v in flat(summary)]
        msg.status = [status]
        self.diag_pub.publish(msg)
        self.diag_at = time.monotonic()
        if self.p.run_dir:
            self.health_written = final
            path = Path(self.p.run_dir) / 'realtime.json'
            tmp = path.with_suffix('.json.tmp')
            tmp.write_text(json.dumps(summary, indent=1) + '\n', encoding='utf-8')
            os.replace(tmp, path)

    def health_summary(self) -> dict[str, Any]:
        """The realtime summary, with the ``watchdog`` object once it acted and the count of
        ``dropped_states`` under ``faults.state_drop`` (numbers only: ``health.unflat``)."""
        assert self.health is not None
        out = self.health.summary()
        w = self.watchdog_log
        if w['centrings'] or w['aborted_t'] is not None:
            out['watchdog'] = dict(w)
        if self.faults.state_drop > 0.0:
            out['dropped_states'] = self.dropped_states
        return out

    def on_silence(self, now: float) -> None:
        """Realtime command watchdog: hold, centre, abort (:func:`.faults.watchdog_stage`)."""
        silence = now - self.last_rudder_at
        stage = watchdog_stage(silence, self.p.watchdog.centre_after, self.p.silence_timeout)
        if stage == 'centre' and self.delta_ns < 0:
            stage = 'hold'  # no command yet: the rudder is at 0 rad anyway, and start-up is slow
        w = self.watchdog_log
        if stage == self.watchdog:
            return
        if stage == 'hold':  # a command came back
            w['longest_silence_s'] = max(w['longest_silence_s'], self.silence_at_return)
            self.get_logger().info(f'rudder commands back at t={self.t()} s; watchdog released')
        elif stage == 'centre':
            w['centrings'] += 1
            w['first_centred_t'] = self.t() if w['first_centred_t'] is None else w['first_centred_t']
            self.get_logger().warning(f'no rudder command for {silence:.1f} s: rudder centred at '
                                      f't={self.t()} s (watchdog.centre_after)')
        self.watchdog = stage
        if stage == 'abort':
            w['longest_silence_s'] = max(w['longest_silence_s'], silence)
            w['aborted_t'] = self.t()
            self.stopped = True
            self.abort_reason = (f'no rudder command on {self.rudder_sub.topic_name} for {silence:.1f} s '
                                 f'(is remus-autopilot running?); the watchdog aborted the mission at '
                                 f't={self.t()} s after holding the rudder'
                                 + (f' {self.p.watchdog.centre_after:g} s and centring it'
                                    if w['centrings'] else ''))
            self.abort_deadline = now + self.p.silence_timeout
            self.get_logger().error(self.abort_reason)
            self.report_health(final=True)  # the mission node ends the mission on it

    def destroy_node(self) -> None:
        try:
            self.report_health(final=True)  # a run that ended before its mission did
        except Exception:  # noqa: BLE001 - a publish after Ctrl-C shut the context down
            pass
        super().destroy_node()

    def realtime_tick(self, now: float) -> None:
        """Realtime: the first tick publishes the initial state, every later one integrates first."""
        self.on_silence(now)
        if self.stopped:  # the watchdog aborted
            return
        if self.health is not None and now - self.diag_at >= self.p.diagnostics_period:
            self.report_health()
        if now < self.next_tick:
            return
        if self.ticked:
            if self.health is not None and self.step < self.steps:
                self.health.integrated(self.step, now, self.next_tick,
                                       None if self.delta_ns < 0 else round(self.delta_ns / self.dt_ns))
            if self.step >= self.steps:
                self.stopped = True
                self.get_logger().info(f'duration {self.p.duration} s reached; waiting to be stopped')
                return
            delta = self.delta
            if self.watchdog == 'centre':
                delta = 0.0
                self.watchdog_log['centred_steps'] += 1
            if self.plant is not None:
                self.step3d(delta, self.held[STERN_ANSWER][0], self.held[SPEED_ANSWER][0])
            else:
                before = self.x
                self.x, self.memory = self.stepper(self.x, self.memory, self.applied(delta))
                self.navigate(before)
            self.step += 1
        self.ticked = True
        self.publish_state()
        period = self.p.dt / self.p.rate
        self.next_tick += period
        if now - self.next_tick > 1.0:
            self.get_logger().warning(f'{now - self.next_tick:.1f} s behind the wall clock; re-anchoring')
            self.next_tick = now + period

    def missing_peers(self) -> list[str]:
        """What the first step still waits for (empty: start)."""
        missing = []
        matched = self.ned_pub.get_subscription_count()
        known = self.count_subscribers(self.ned_pub.topic_name)
        if matched < 1:
            missing.append(f'a subscriber on {self.ned_pub.topic_name} (remus-sonar / remus-autopilot)')
        elif matched < known:  # a reader seen in the graph that this writer has not matched yet:
            # its first states would be lost, and realtime re-sends none
            missing.append(f'{known - matched} of the {known} subscribers on '
                           f'{self.ned_pub.topic_name} to be matched')
        if self.nav_pub is not None:  # the autopilot steers on the estimate: match it first too
            nav_matched = self.nav_pub.get_subscription_count()
            nav_known = self.count_subscribers(self.nav_pub.topic_name)
            if nav_matched < max(1, nav_known):
                missing.append(f'a subscriber on {self.nav_pub.topic_name} (remus-autopilot, '
                               'state_input:=estimate) to be matched')
        if self.count_publishers(self.rudder_sub.topic_name) < 1:
            missing.append(f'a rudder publisher on {self.rudder_sub.topic_name} (remus-autopilot)')
        if self.vertical:
            for sub in (self.stern_sub, self.speed_sub):
                if self.count_publishers(sub.topic_name) < 1:
                    missing.append(f'a publisher on {sub.topic_name} (remus-autopilot, 3-D)')
        everyone = self.participants | self.lagging_names
        if everyone:  # realtime too: start only once every participant is present
            have = self.count_publishers(self.ack_sub.topic_name)
            if have < len(everyone):
                missing.append(f'{len(everyone)} ack publishers on {self.ack_sub.topic_name} '
                               f'(participants {sorted(everyone)}), found {have}')
        return missing

    def silence_message(self, aw: Await, waited: float) -> str:
        parts = []
        if RUDDER_ANSWER in aw.pending:
            parts.append(f'no rudder command on {self.rudder_sub.topic_name} (remus-autopilot; it '
                         'waits for the sonar contacts when a ping is due)')
        for name, sub in ((STERN_ANSWER, 'stern_sub'), (SPEED_ANSWER, 'speed_sub')):
            if name in aw.pending:
                parts.append(f'no {name.replace("_", " ")} command on '
                             f'{getattr(self, sub).topic_name} (remus-autopilot)')
        acks = sorted(aw.pending - set(self.answers))
        if acks:
            parts.append(f'no ack on {self.ack_sub.topic_name} from {", ".join(acks)}')
        behind = self.lagging_behind() if aw.done else []
        if behind:
            parts.append(f'{", ".join(behind)} (lagging up to {self.p.lockstep.lag} steps) did not '
                         f'ack t={max(0, self.step - self.p.lockstep.lag) * self.p.dt} s on '
                         f'{self.ack_sub.topic_name}')
        return (f'lockstep stalled at t={self.t()} s (step {self.step}) for {waited:.1f} s: '
                + '; '.join(parts))


def main(args: list[str] | None = None) -> NoReturn:
    """Console script ``remus-dynamics``."""
    node_main(DynamicsNode, args)
