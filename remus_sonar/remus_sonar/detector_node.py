"""``remus-sonar-detector``: a polar sonar image stream in, the contract's contacts out.

Subscribes to ``contract.SONAR_IMAGE`` (remap it to a real FLS driver's image topic, e.g.
``-r /remus/sonar/image:=/oculus/image``) and answers each image with the contacts of
:func:`remus_sonar.detector.detect` on ``contract.POINTS`` and, when someone listens (always
without ``skip_unsubscribed``), the LaserScan view on ``contract.SCAN``, stamped with the image's
stamp: to the autopilot it is remus-sonar. The grid (beams, bins, their steps) comes from the
``sonar.*`` parameters, as remus-sonar's own image does (:class:`remus_sonar.image.ImageGeometry`);
the detector's from ``detector.*`` (:class:`remus_sonar.detector.DetectorParams`).

An image whose size does not match its width, height, step and encoding, or that is not the
grid the parameters give, is dropped with a warning naming the topic and the field (the first
five, then counted), and the node goes on. A lost ping's image (``contract.LOST_IMAGE_HEIGHT``)
is answered with the lost-ping cloud. A repeated stamp (the lockstep resend) gets the cached
answer again; an older one is ignored with a warning.
"""
from __future__ import annotations

import math

import numpy as np
from rclpy.node import Node

from remus_msgs_py import contract as c
from remus_msgs_py.lockstep import Answered
from remus_msgs_py.params import ConfigError, build, to_mapping
from remus_msgs_py.ros.convert import laserscan_cdr, lost_ping_cdr, pointcloud_cdr
from remus_msgs_py.ros.nodes import BadMessages, node_main, older_state
from remus_msgs_py.ros.qos import topic_profile
from remus_msgs_py.ros.rosparams import declare_mapping
from sensor_msgs.msg import Image, LaserScan, PointCloud2

from .detector import DetectorParams, detect
from .image import ImageError, ImageGeometry, read_image
from .sonar import SonarParams, default_sonar_data

__all__ = ['DetectorNode', 'main']

_NONE = np.empty(0)
Answer = tuple[bytes, bytes | None]
"""The contacts as published: the PointCloud2 and the LaserScan (None: nobody listened)."""


class DetectorNode(Node):
    """The detector process; see the module docstring."""

    def __init__(self) -> None:
        super().__init__('remus_sonar_detector')
        source = f'ROS parameters of {self.get_fully_qualified_name()}'
        sonar = build(SonarParams, declare_mapping(self, default_sonar_data(), 'sonar'), source, 'sonar')
        self.params = build(DetectorParams, declare_mapping(self, to_mapping(DetectorParams()), 'detector'),
                            source, 'detector')
        try:
            self.geometry = ImageGeometry.from_params(sonar)
        except ValueError as exc:
            raise ConfigError(source, 'sonar', str(exc)) from None
        opts = declare_mapping(self, {'scan_increment_deg': 1.0, 'skip_unsubscribed': True}, '')
        self.increment = math.radians(float(opts['scan_increment_deg']))
        self.skip_unsubscribed = bool(opts['skip_unsubscribed'])
        self.max_range = sonar.max_range
        self.half_fov = math.radians(sonar.field_of_view_deg) / 2.0 if sonar.apply_field_of_view else None
        self.last: Answered[Answer] = Answered()
        self.bad = BadMessages(self.get_logger())
        self.points_pub = self.create_publisher(PointCloud2, c.POINTS.name, topic_profile(c.POINTS))
        self.scan_pub = self.create_publisher(LaserScan, c.SCAN.name, topic_profile(c.SCAN))
        self.image_sub = self.create_subscription(Image, c.SONAR_IMAGE.name, self.on_image,
                                                  topic_profile(c.SONAR_IMAGE), raw=True)
        g = self.geometry
        self.get_logger().info(f'images from {self.image_sub.topic_name}: {g.beams} beams x {g.bins} '
                               f'bins ({math.degrees(g.bearing_step):g} deg, {g.range_step:g} m), '
                               f'{self.params.clustering}, threshold {self.params.threshold:g}')

    def on_image(self, data: bytes) -> None:
        """Answer one image (see the module docstring)."""
        try:
            view = read_image(data, self.geometry)
            kind = self.last.stamp(view.ns)
            if kind == 'repeat' and self.last.answer is not None:
                self.publish(*self.last.answer)
                return
            if kind == 'older':
                self.bad.drop(older_state(view.ns, self.last.ns))
                return
            if view.lost:
                self.last = Answered(view.ns, self.publish(lost_ping_cdr(view.ns),
                                                           self.scan(view.ns, _NONE, _NONE)))
                return
            rng, brg = detect(self.geometry, view.pixels, self.params)
        except ImageError as exc:
            self.bad.drop(ValueError(f'{self.image_sub.topic_name}: {exc}'))
            return
        self.last = Answered(view.ns, self.publish(pointcloud_cdr(view.ns, rng, brg),
                                                   self.scan(view.ns, rng, brg)))

    def scan(self, ns: int, rng: np.ndarray, brg: np.ndarray) -> bytes | None:
        """The LaserScan view of the contacts, when someone listens."""
        if self.skip_unsubscribed and not self.scan_pub.get_subscription_count():
            return None
        return laserscan_cdr(ns, rng, brg, max_range=self.max_range, half_fov=self.half_fov,
                             increment=self.increment)

    def publish(self, points: bytes, scan: bytes | None) -> Answer:
        """The cloud first (the autopilot waits for it), then the scan."""
        self.points_pub.publish(points)
        if scan is not None:
            self.scan_pub.publish(scan)
        return points, scan


def main(args: list[str] | None = None) -> None:
    """Console script ``remus-sonar-detector``."""
    node_main(DetectorNode, args)
