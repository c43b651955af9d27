"""``remus-sonar``: the synthetic forward-look sonar of Chapter IV.B as a ROS node.

Answers each state with a ping when one is due (``sonar.ping_period``, the runner's rule): the
detected points as PointCloud2 and the LaserScan view, both stamped with the state pinged and in
the ``sonar`` frame. Obstacles are the parameters ``obstacles.north`` / ``obstacles.east``
(double arrays, NED [m], all clusters' points in scenario order). A repeated state stamp (the
lockstep resend) gets the cached answer again.

With ``vertical:=true`` (a 3-D scenario) it pings the 3-D fan at the vehicle's depth and pitch
(:func:`remus_sonar.gated3d.gated_ping`, as ``remus_mission.runner3d`` does) over the points
``obstacles.north|east|depth`` and the seabed ``seabed`` (the scenario's seabed mapping as JSON,
a grid's file absolute; empty: open water), every ping cut to ``reach`` [m]; the cloud then has
``contract.POINT_FIELDS_3D`` (elevation, seabed flag).

Faults (issue 13, :mod:`remus_sonar.faults`, parameters ``faults.blackout`` (flat pairs t0, t1
[s]) and ``faults.dropout`` (P), keyed on ``seed`` and the step t / ``dt``): a lost ping is not
computed; in lockstep it is answered with the lost-ping cloud (``contract.LOST_PING_HEIGHT``)
and an empty LaserScan, so the autopilot is not stalled; in realtime nothing is published. A
3-D run loses its pings the same way, with the same (planar-layout) lost-ping cloud: the
height, not the fields, marks it.

Moving obstacles (issue 12, item 7): ``obstacles.motion`` (JSON of
:func:`remus_sonar.motion.motion_json`; empty: none moves) moves some of the points; each ping
places them at the state's step time round(t / ``dt``) ``dt``, as the runner does.

Sonar image (issue 12, item 6, docs/sonar-image.md): with ``image.publish`` it also publishes
each ping as a polar intensity image (``contract.SONAR_IMAGE``, :mod:`remus_sonar.image`), before
the contacts; with ``image.contacts`` false only the image (remus-sonar-detector then makes the
contacts). A lost ping's image is ``contract.LOST_IMAGE_HEIGHT`` high. Off by default.
"""
from __future__ import annotations

import json
import math

import numpy as np
from rclpy.node import Node

from remus_msgs_py import contract as c
from remus_msgs_py.lockstep import Answered, ping_due
from remus_msgs_py.params import ConfigError, build, to_mapping
from remus_msgs_py.ros.convert import NedState, laserscan_cdr, lost_ping_cdr, pointcloud_cdr
from remus_msgs_py.ros.convert3d import pointcloud3d_cdr
from remus_msgs_py.ros.nodes import BadMessages, node_main, older_state
from remus_msgs_py.ros.qos import topic_profile
from remus_msgs_py.ros.rosparams import declare_mapping
from remus_msgs_py.ros.state_input import StateInput
from sensor_msgs.msg import Image, LaserScan, PointCloud2

from .faults import SonarFaults, ping_lost
from .gated3d import NOT_QUIET, Fan3D, compile_fan3d, gated_ping
from .image import ImageGeometry, ImageParams, image_cdr, lost_image_cdr, render
from .motion import moving_from_json
from .sonar import (NO_QUIET_ZONE, Sonar, SonarParams, default_sonar_data, ping_moving, ping_quiet,
                    ping_real)
from .world import seabed_from_mapping

__all__ = ['SonarNode', 'main']

Pinged = tuple[bytes | None, bytes | None, bytes | None]
"""A ping's messages as published: the PointCloud2, the LaserScan and the image (None: not
published: nobody listened to the scan, no image, or only the image)."""


class SonarNode(Node):
    """The sonar process; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('remus_sonar')
        source = f'ROS parameters of {self.get_fully_qualified_name()}'
        params = build(SonarParams, declare_mapping(self, default_sonar_data(), 'sonar'), source, 'sonar')
        obs = declare_mapping(self, {'north': [], 'east': [], 'depth': [], 'target_strength': [],
                                     'motion': ''}, 'obstacles')
        north = np.asarray(obs['north'], dtype=np.float64)
        east = np.asarray(obs['east'], dtype=np.float64)
        if north.shape != east.shape:
            raise ConfigError(source, 'obstacles', f'north and east need the same length, got '
                              f'{north.size} and {east.size}')
        opts = declare_mapping(self, {'state_input': 'ned', 'scan_increment_deg': 1.0,
                                      'skip_unsubscribed': True, 'vertical': False, 'seabed': '',
                                      'reach': 0.0, 'seed': 0, 'dt': 0.0, 'mode': 'lockstep'}, '')
        self.faults = build(SonarFaults, declare_mapping(self, {'blackout': [], 'dropout': 0.0},
                                                         'faults'), source, 'faults')
        self.lockstep = opts['mode'] != 'realtime'
        self.skip_unsubscribed = bool(opts['skip_unsubscribed'])
        self.increment = math.radians(float(opts['scan_increment_deg']))
        self.fan: Fan3D | None = None
        if opts['vertical']:
            self.fan = self.compile_fan(params, north, east, obs['depth'], opts, source)
            self.sonar = self.fan.sonar.planar
        else:
            ts = np.asarray(obs['target_strength'], dtype=np.float64) if obs['target_strength'] else None
            if ts is not None and ts.shape != north.shape:
                raise ConfigError(source, 'obstacles.target_strength', f'expected one per point '
                                  f'({north.size}), got {ts.size}')
            moving = None
            if obs['motion']:
                try:
                    moving = moving_from_json(obs['motion'], np.column_stack([north, east]))
                except ValueError as exc:
                    raise ConfigError(source, 'obstacles.motion', str(exc)) from None
            self.sonar = Sonar.from_params(params, np.column_stack([north, east]), target_strength=ts,
                                           moving=moving)
        self.real = params.realism.enabled  # the realistic sonar: draws keyed on seed and step
        self.seed, self.dt = int(opts['seed']), float(opts['dt'])
        if self.faults.enabled and not self.dt > 0.0:  # planar and 3-D alike
            raise ConfigError(source, 'dt', 'sonar faults need dt > 0 (the dropout is keyed on '
                              'the step)')
        if self.real and (self.fan is not None or not self.dt > 0.0):
            raise ConfigError(source, 'dt' if self.fan is None else 'vertical',
                              'the realistic sonar needs dt > 0 (its draws are keyed on the step) '
                              'and a planar run')
        self.moving = self.sonar.moving is not None
        if obs['motion'] and (self.fan is not None or not self.dt > 0.0):
            raise ConfigError(source, 'dt' if self.fan is None else 'vertical',
                              'moving obstacles need dt > 0 (each ping places them at its step '
                              'time) and a planar run')
        self.quiet3d = NOT_QUIET
        self.half_fov = self.sonar.half_fov if params.apply_field_of_view else None
        self.quiet = NO_QUIET_ZONE            # what the last empty ping proved (sonar.QuietZone)
        self.next_ping: float | None = None
        self.last: Answered[Pinged] = Answered()  # the last ping: a repeated stamp gets it again
        self.bad = BadMessages(self.get_logger())
        self.image, self.geometry = self.image_params(params, source)
        if self.geometry is not None:
            self.image_pub = self.create_publisher(Image, c.SONAR_IMAGE.name, topic_profile(c.SONAR_IMAGE))
        self.points_pub = self.create_publisher(PointCloud2, c.POINTS.name, topic_profile(c.POINTS))
        self.scan_pub = self.create_publisher(LaserScan, c.SCAN.name, topic_profile(c.SCAN))
        self.state_input = StateInput(self, opts['state_input'], self.answer, self.bad, source=source,
                                      vertical=self.fan is not None)
        self.get_logger().info(f'{north.size} obstacle points, range {params.max_range} m, '
                               f'field of view {params.field_of_view_deg} deg, ping period '
                               f"{params.ping_period} s, state from {opts['state_input']}"
                               + (f", 3-D fan to {self.fan.reach:g} m"
                                  + ('' if self.fan.sonar.seabed is None else ' with a seabed')
                                  if self.fan is not None else ''))

    def image_params(self, params: SonarParams, source: str) -> tuple[ImageParams, ImageGeometry | None]:
        """The ``image.*`` parameters and, when the image is published, its grid."""
        image = build(ImageParams, declare_mapping(self, to_mapping(ImageParams()), 'image'), source, 'image')
        if not image.publish:
            return image, None
        if self.fan is not None:
            raise ConfigError(source, 'image.publish', 'the sonar image is planar (not in a vertical run)')
        try:
            return image, ImageGeometry.from_params(params)
        except ValueError as exc:
            raise ConfigError(source, 'sonar', str(exc)) from None

    @staticmethod
    def compile_fan(params: SonarParams, north: np.ndarray, east: np.ndarray, depth: list[float],
                    opts: dict, source: str) -> Fan3D:
        """The 3-D fan from the parameters (see the module docstring)."""
        z = np.asarray(depth, dtype=np.float64)
        if z.shape != north.shape:
            raise ConfigError(source, 'obstacles.depth', f'needs one depth per point ({north.size}), '
                              f'got {z.size}')
        if not float(opts['reach']) > 0.0:
            raise ConfigError(source, 'reach', f"expected a reach > 0 m, got {opts['reach']!r}")
        seabed = None
        if opts['seabed']:
            try:
                spec = json.loads(opts['seabed'])
            except ValueError:
                raise ConfigError(source, 'seabed', 'expected a JSON mapping') from None
            seabed = seabed_from_mapping(spec, source, 'seabed')
        return compile_fan3d(params, np.column_stack([north, east, z]), seabed, float(opts['reach']))

    def answer(self, t: float, ns: int, x: NedState) -> None:
        """Ping at this state when due; a repeated stamp gets the cached answer."""
        kind = self.last.stamp(ns)
        if kind == 'repeat' and self.last.answer is not None:
            self.resend(*self.last.answer)
        elif kind == 'older':
            self.bad.drop(older_state(ns, self.last.ns))
        elif kind == 'new' and ping_due(t, self.next_ping):
            self.next_ping = t + self.sonar.ping_period
            if self.faults.enabled and ping_lost(self.faults, self.seed, round(t / self.dt), t):
                self.last = Answered(ns, self.lost_at(ns))
                return
            self.last = Answered(ns, self.ping_at(t, ns, x[0], x[1], x[2]) if self.fan is None
                                 else self.ping3d_at(ns, x))

    def ping_at(self, t: float, ns: int, north: float, east: float, psi: float) -> Pinged:
        """Ping, publish the PointCloud2 (first: the autopilot waits for it), then the LaserScan
        when someone listens (always without ``skip_unsubscribed``); both stamped ``ns``."""
        if self.real:  # step i of t = i dt, as the runner keys it (remus_msgs_py.draws)
            i = round(t / self.dt)
            contacts, self.quiet = ping_real(self.sonar, self.quiet, north, east, psi, self.seed, i,
                                             t=i * self.dt if self.moving else None)
        elif self.moving:  # moving obstacles where they are at the step's time, as the runner's
            contacts, self.quiet = ping_moving(self.sonar, self.quiet, north, east, psi,
                                               round(t / self.dt) * self.dt)
        else:
            contacts, self.quiet = ping_quiet(self.sonar, self.quiet, north, east, psi)
        return self.publish_ping(ns, contacts.range, contacts.bearing)

    def publish_ping(self, ns: int, rng: np.ndarray, bearing: np.ndarray) -> Pinged:
        """The image first when it is published (the detector answers it with contacts), then
        unless only the image is, the PointCloud2 and the LaserScan as :meth:`ping_at` says."""
        image = None
        if self.geometry is not None:
            pixels = render(self.geometry, rng, bearing, self.image.encoding)
            image = image_cdr(ns, c.SONAR_IMAGE.frame, pixels, self.image.encoding)
            self.image_pub.publish(image)
            if not self.image.contacts:
                return None, None, image
        points = pointcloud_cdr(ns, rng, bearing)
        self.points_pub.publish(points)
        scan = None
        if not self.skip_unsubscribed or self.scan_pub.get_subscription_count():
            scan = laserscan_cdr(ns, rng, bearing, max_range=self.sonar.max_range,
                                 half_fov=self.half_fov, increment=self.increment)
            self.scan_pub.publish(scan)
        return points, scan, image

    def lost_at(self, ns: int) -> Pinged | None:
        """A lost ping: in lockstep the lost-ping cloud and an empty scan (when someone listens),
        so nobody waits for it; in realtime nothing."""
        if not self.lockstep:
            return None
        image = None
        if self.geometry is not None:
            image = lost_image_cdr(ns, c.SONAR_IMAGE.frame, self.image.encoding)
            self.image_pub.publish(image)
            if not self.image.contacts:
                return None, None, image
        points = lost_ping_cdr(ns)
        self.points_pub.publish(points)
        scan = None
        if not self.skip_unsubscribed or self.scan_pub.get_subscription_count():
            scan = laserscan_cdr(ns, np.empty(0), np.empty(0), max_range=self.sonar.max_range,
                                 half_fov=self.half_fov, increment=self.increment)
            self.scan_pub.publish(scan)
        return points, scan, image

    def ping3d_at(self, ns: int, x: tuple[float, ...]) -> Pinged:
        """The 3-D ping at the 3-D state ``x`` (``contract.STATE_NED3D_FIELDS`` after t)."""
        assert self.fan is not None
        contacts, self.quiet3d = gated_ping(self.fan, self.quiet3d, x[0], x[1], x[5], x[2], x[6])
        points = pointcloud3d_cdr(ns, contacts.range, contacts.bearing, contacts.elevation,
                                  contacts.beam >= 0)
        self.points_pub.publish(points)
        scan = None
        if not self.skip_unsubscribed or self.scan_pub.get_subscription_count():
            scan = laserscan_cdr(ns, contacts.range, contacts.bearing, max_range=self.sonar.max_range,
                                 half_fov=self.half_fov, increment=self.increment)
            self.scan_pub.publish(scan)
        return points, scan, None

    def resend(self, points: bytes | None, scan: bytes | None, image: bytes | None) -> None:
        if image is not None:
            self.image_pub.publish(image)
        if points is not None:
            self.points_pub.publish(points)
        if scan is not None:
            self.scan_pub.publish(scan)


def main(args: list[str] | None = None) -> None:
    """Console script ``remus-sonar``."""
    node_main(SonarNode, args)
