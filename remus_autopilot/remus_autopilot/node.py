"""``remus-autopilot``: LOS guidance, sliding-mode heading control and fuzzy avoidance over topics.

Consumes only topics: the mission Path (transient-local), the vehicle state and the sonar
contacts (PointCloud2, or the LaserScan view with ``contacts_input:=scan``). Answers every
state with a rudder command and the debug vector, both stamped with the state answered.

* ``mode:=lockstep``: when a ping is due at a state (``ping_period``, the runner's rule) the
  answer waits for the contacts stamped with that state; otherwise the last ping's contacts are
  held, exactly as :func:`remus_mission.runner.run` does. Silence longer than
  ``contacts_timeout`` ends the node with exit code 3 naming the contacts topic.
* ``mode:=realtime``: answers at once with the latest contacts (zero-order hold), until the
  sonar has been silent for ``sonar_silence`` seconds of simulation time (1.0; at least three
  ping periods; 0: hold forever): then as after a lost ping, under ``autopilot.on_sonar_loss``.

A lost ping (the sonar's lost-ping cloud, ``contract.LOST_PING_HEIGHT``) answers a due ping: the
state is answered under ``autopilot.on_sonar_loss`` (:mod:`remus_autopilot.degraded`) and the
debug vector's ``nearest_contact`` is NaN until the next ping; in a 3-D run too (the cloud is
the same; ``on_sonar_loss: slow``, 3-D only, also slows the speed command).

``latency:=S`` (the sonar's, in whole steps: ``remus_sonar.latency``): a ping's contacts are used
from the first state S after it, in both modes, as the runner does.

Parameters: ``autopilot.*`` (the package's YAML keys, dotted), ``vehicle.*`` (the controller is
designed on this model), ``watch_radius`` (per-waypoint W_R [m], negative = the default).

With ``vertical:=true`` (a 3-D scenario) it runs :func:`remus_autopilot.autopilot3d.step3d`, as
``remus_mission.runner3d`` does, on the 3-D state and the 3-D cloud (elevation, seabed flag),
and answers with the stern plane and the speed command too (``contract.STERN_PLANE``,
``contract.SPEED_COMMAND``) and the 3-D debug vector. Per waypoint ``waypoint_depth``,
``waypoint_altitude`` and ``waypoint_speed`` (negative: none, or U_o); ``seabed`` the
scenario's seabed mapping as JSON (empty: none) for the altimeter (seabed depth - z).
"""
from __future__ import annotations

import json
import math
import time

from rclpy.node import Node

from remus_dynamics.diving import DivingState
from remus_dynamics.model import VehicleState
from remus_dynamics.params import VehicleParams, default_vehicle_data
from remus_msgs_py import contract as c
from remus_msgs_py.ros.convert import (ConvertError, NedState, contacts_from_laserscan, debug_cdr, ns_of,
                                       ping_from_cdr, rudder_cdr, waypoints_from_path)
from remus_msgs_py.ros.nodes import BadMessages, NodeExit, node_main, older_state
from remus_msgs_py.params import ConfigError, build
from remus_msgs_py.ros.qos import topic_profile
from remus_msgs_py.ros.rosparams import declare_mapping
from remus_msgs_py.ros.state_input import StateInput
from remus_msgs_py.ros.convert3d import contacts3d_from_cdr, speed_command_cdr, stern_plane_cdr
from remus_sonar.gated3d import seabed_depth_function
from remus_sonar.world import seabed_from_mapping
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState, LaserScan, PointCloud2
from std_msgs.msg import Float64MultiArray

from .autopilot import build_autopilot
from .autopilot3d import build_autopilot3d
from .gate import (Action, AnswerGate, GatePlan, Older, Overdue, Returns3D, State3D, gate_contacts,
                   gate_lost, gate_mission, gate_returns3d, gate_state, overdue)
from .degraded import check_sonar_loss
from .params import AutopilotParams, default_autopilot_data

__all__ = ['AutopilotNode', 'main']


class AutopilotNode(Node):
    """The autopilot process; see the module docstring. What to answer when is
    :mod:`remus_autopilot.gate`'s; this class decodes, publishes and logs."""

    def __init__(self) -> None:
        super().__init__('remus_autopilot')
        source = f'ROS parameters of {self.get_fully_qualified_name()}'
        self.params = build(AutopilotParams, declare_mapping(self, default_autopilot_data(), 'autopilot'),
                            source, 'autopilot')
        self.vehicle = build(VehicleParams, declare_mapping(self, default_vehicle_data(), 'vehicle'),
                             source, 'vehicle')
        opts = declare_mapping(self, {'mode': 'lockstep', 'ping_period': 0.0, 'latency': 0.0,
                                      'contacts_input': 'points',
                                      'state_input': 'ned', 'contacts_timeout': 5.0,
                                      'sonar_silence': 1.0,
                                      'watch_radius': [], 'vertical': False, 'waypoint_depth': [],
                                      'waypoint_altitude': [], 'waypoint_speed': [], 'seabed': ''}, '')
        for key, allowed in (('mode', ('lockstep', 'realtime')), ('contacts_input', ('points', 'scan'))):
            if opts[key] not in allowed:
                raise ConfigError(source, key, f'expected one of {allowed}, got {opts[key]!r}')
        self.vertical = bool(opts['vertical'])
        why = check_sonar_loss(self.params.on_sonar_loss, vertical=self.vertical)
        if why:
            raise ConfigError(source, 'autopilot.on_sonar_loss', why)
        if self.vertical:
            if opts['contacts_input'] != 'points':
                raise ConfigError(source, 'contacts_input', "a 3-D (vertical) run reads the 3-D cloud "
                                  f"('points'), got {opts['contacts_input']!r}")
            self.legs = {k: [None if v < 0.0 else float(v) for v in opts[f'waypoint_{k}']]
                         for k in ('depth', 'altitude', 'speed')}
            seabed = None
            if opts['seabed']:
                try:
                    seabed = seabed_from_mapping(json.loads(opts['seabed']), source, 'seabed')
                except ValueError as exc:
                    raise ConfigError(source, 'seabed', f'expected a seabed mapping as JSON ({exc})') from None
            self.seabed_at = seabed_depth_function(seabed)
        if not float(opts['latency']) >= 0.0:
            raise ConfigError(source, 'latency', f"expected a sonar latency >= 0 s, got {opts['latency']!r}")
        silence = float(opts['sonar_silence'])
        if not (math.isfinite(silence) and silence >= 0.0):
            raise ConfigError(source, 'sonar_silence', f'expected seconds >= 0 (0: hold the last '
                              f'contacts however old), got {opts["sonar_silence"]!r}')
        rr = self.params.range_rate
        self.plan = GatePlan(opts['mode'] == 'lockstep', float(opts['ping_period']),
                             float(opts['contacts_timeout']), self.params.on_sonar_loss,
                             c.stamp_ns(float(opts['latency'])),
                             rr if rr is not None and rr.enabled and not self.vertical else None,
                             self.vehicle.speed,
                             # at least three ping periods: a slow sonar's gaps are not silence
                             c.stamp_ns(max(silence, 3.0 * float(opts['ping_period']))) if silence else 0)
        self.watch_radius = [None if w < 0.0 else float(w) for w in opts['watch_radius']]
        self.gate = AnswerGate()
        self.bad = BadMessages(self.get_logger())

        self.rudder_pub = self.create_publisher(JointState, c.RUDDER.name, topic_profile(c.RUDDER))
        self.debug_pub = self.create_publisher(Float64MultiArray, c.DEBUG.name, topic_profile(c.DEBUG))
        if self.vertical:  # 3-D only: a planar run has no such topics
            self.stern_pub = self.create_publisher(JointState, c.STERN_PLANE.name,
                                                   topic_profile(c.STERN_PLANE))
            self.speed_pub = self.create_publisher(TwistStamped, c.SPEED_COMMAND.name,
                                                   topic_profile(c.SPEED_COMMAND))
        self.path_sub = self.create_subscription(Path, c.PATH.name, self.on_path, topic_profile(c.PATH))
        self.state_input = StateInput(self, opts['state_input'], self.on_state, self.bad, source=source,
                                      vertical=self.vertical)
        if self.vertical:
            self.contacts_sub = self.create_subscription(PointCloud2, c.POINTS.name, self.on_points3d,
                                                         topic_profile(c.POINTS), raw=True)
        elif opts['contacts_input'] == 'points':
            self.contacts_sub = self.create_subscription(PointCloud2, c.POINTS.name, self.on_points,
                                                         topic_profile(c.POINTS), raw=True)
        else:
            self.contacts_sub = self.create_subscription(LaserScan, c.SCAN.name, self.on_scan,
                                                         topic_profile(c.SCAN))
        self.get_logger().info(f"{opts['mode']}, contacts from {self.contacts_sub.topic_name}, "
                               f"state from {opts['state_input']}, ping period {self.plan.ping_period} s"
                               + (', 3-D (vertical)' if self.vertical else ''))

    # -- inputs --------------------------------------------------------------------------

    def on_path(self, msg: Path) -> None:
        try:
            start, waypoints = waypoints_from_path(msg)
            radii = self.radii(len(waypoints))
            if self.vertical:
                legs = self.legs_for(len(waypoints))
                ap = build_autopilot3d(self.params, self.vehicle, start, waypoints, radii,
                                       depths=legs['depth'], altitudes=legs['altitude'],
                                       speeds=legs['speed'])
            else:
                ap = build_autopilot(self.params, self.vehicle, start, waypoints, radii)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        except ValueError as exc:  # a mission the guidance cannot follow: keep the last one
            self.bad.drop(ConvertError(f'{self.path_sub.topic_name}: {exc}'))
            return
        self.get_logger().info(f'mission: {len(waypoints)} waypoints from {self.path_sub.topic_name}')
        self.act(gate_mission(self.plan, self.gate, ap))

    def radii(self, n: int) -> list[float | None] | None:
        """The per-waypoint ``watch_radius`` for ``n`` waypoints, or None (the default W_R)."""
        if len(self.watch_radius) == n:
            return self.watch_radius
        if self.watch_radius:
            self.get_logger().warning(f'watch_radius has {len(self.watch_radius)} entries for '
                                      f'{n} waypoints; using the default W_R')
        return None

    def legs_for(self, n: int) -> dict[str, list[float | None]]:
        """The per-waypoint depth, altitude and speed for ``n`` waypoints; ValueError (the mission
        is dropped) when a list does not have ``n`` entries."""
        for key, values in self.legs.items():
            if len(values) != n:
                raise ValueError(f'waypoint_{key} has {len(values)} entries for {n} waypoints')
        return self.legs

    def on_state(self, t: float, ns: int, x: NedState) -> None:
        if self.vertical:  # the 3-D state: contract.STATE_NED3D_FIELDS after t
            s3 = State3D(VehicleState(x[0], x[1], x[2], x[3], x[4]),
                         DivingState(x[7], x[8], x[6], x[5]), self.seabed_at(x[0], x[1]))
            self.act(gate_state(self.plan, self.gate, t, ns, s3, time.monotonic()))
            return
        self.act(gate_state(self.plan, self.gate, t, ns, VehicleState(*x), time.monotonic()))

    def on_points3d(self, data: bytes) -> None:
        try:
            ns, rng, brg, elev, seabed = contacts3d_from_cdr(data)
        except ConvertError as exc:  # not the 3-D layout: the lost-ping cloud, or a bad message
            try:
                ns, _, _, lost = ping_from_cdr(data)
            except ConvertError:
                lost = False
            if lost:  # contract.LOST_PING_HEIGHT: degraded, not silent (as on_points)
                self.act(gate_lost(self.plan, self.gate, ns))
            else:
                self.bad.drop(exc)
            return
        obstacle = ~seabed
        self.act(gate_returns3d(self.plan, self.gate, ns,
                                Returns3D(rng[obstacle], brg[obstacle], rng, brg, elev)))

    def on_points(self, data: bytes) -> None:
        try:
            ns, rng, brg, lost = ping_from_cdr(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        if lost:  # the sonar's lost-ping cloud (contract.LOST_PING_HEIGHT): degraded, not silent
            self.act(gate_lost(self.plan, self.gate, ns))
            return
        self.act(gate_contacts(self.plan, self.gate, ns, rng, brg))

    def on_scan(self, msg: LaserScan) -> None:
        try:
            rng, brg = contacts_from_laserscan(msg)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        self.act(gate_contacts(self.plan, self.gate, ns_of(msg.header.stamp), rng, brg))

    # -- outputs -------------------------------------------------------------------------

    def act(self, moved: tuple[AnswerGate, Action]) -> None:
        """Keep the new gate; publish its reply (new or repeated) or drop an older state."""
        self.gate, action = moved
        if isinstance(action, Older):
            self.bad.drop(older_state(action.ns, action.answered_ns))
        elif action is not None:
            d = action.debug
            self.debug_pub.publish(debug_cdr(d))
            if self.vertical:
                self.stern_pub.publish(stern_plane_cdr(action.ns, getattr(d, 'stern_plane')))
                self.speed_pub.publish(speed_command_cdr(action.ns, getattr(d, 'speed_command')))
            self.rudder_pub.publish(rudder_cdr(action.ns, d.rudder))

    def poll(self) -> None:
        late = overdue(self.plan, self.gate, time.monotonic())
        if late is not None:
            raise NodeExit(3, self.overdue_message(late))

    def overdue_message(self, late: Overdue) -> str:
        if late.missing == 'mission':
            return (f'no mission on {self.path_sub.topic_name} after {late.waited:.1f} s '
                    '(is remus-mission running?)')
        return (f'no sonar contacts on {self.contacts_sub.topic_name} for the state at t={late.t} s '
                f'after {late.waited:.1f} s (is remus-sonar or the sonar driver running?)')


def main(args: list[str] | None = None) -> None:
    """Console script ``remus-autopilot``."""
    node_main(AutopilotNode, args)
