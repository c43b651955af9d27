"""Feeds remus-sonar-detector malformed images on IMAGE_TOPIC between two good ones and reports
whether both good ones were answered with their contacts.

    python image_feeder.py IMAGE_TOPIC

A good image is answered first (so both sides have matched and nothing after it is lost), then
the bad images go out, then a second good image. Prints one JSON line: {"answered": <both good
images were>, "bad": <images sent that the node must drop>, "contacts": <ranges of the second>}.
"""
from __future__ import annotations

import json
import sys
import time

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Image, PointCloud2

import remus_msgs_py.contract as c
from remus_msgs_py.ros import convert as cv
from remus_msgs_py.ros.qos import topic_profile
from remus_sonar.image import ImageGeometry, image_cdr, render
from remus_sonar.sonar import load_sonar

STEP = 62_500_000


def bad_images(geometry: ImageGeometry) -> list[bytes]:
    """Each wrong in one field: encoding, height, step, data size; then truncated bytes."""
    def image(**fields: object) -> bytes:
        msg = Image(height=geometry.beams, width=geometry.bins, encoding='mono8', step=geometry.bins,
                    data=bytes(geometry.beams * geometry.bins))
        msg.header.stamp.sec = 5
        for k, v in fields.items():
            setattr(msg, k, v)
        return serialize_message(msg)
    good = image()
    return [image(encoding='bgr8'), image(height=3, data=bytes(3 * geometry.bins)),
            image(step=geometry.bins - 1), image(data=bytes(17)), good[:40]]


def main() -> int:
    topic = sys.argv[1]
    rclpy.init()
    node = Node('image_feeder')
    got: dict[int, list[float]] = {}
    pub = node.create_publisher(Image, topic, topic_profile(c.SONAR_IMAGE))

    def on_points(data: bytes) -> None:
        ns, rng, _ = cv.contacts_from_cdr(data)
        got[ns] = rng.tolist()
    node.create_subscription(PointCloud2, c.POINTS.name, on_points, topic_profile(c.POINTS), raw=True)
    geometry = ImageGeometry.from_params(load_sonar())
    pixels = render(geometry, np.array([30.0, 30.0, 31.0]), np.radians([10.0, 11.0, 10.0]))

    def answered(ns: int) -> bool:
        deadline = time.monotonic() + 20.0
        while ns not in got and time.monotonic() < deadline:
            pub.publish(image_cdr(ns, c.FRAME_SONAR, pixels, 'mono8'))
            end = time.monotonic() + 0.5
            while ns not in got and time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.05)
        return ns in got

    first = answered(0)
    bad = bad_images(geometry)
    for data in bad:
        pub.publish(data)
    second = answered(STEP)
    print(json.dumps({'answered': first and second, 'bad': len(bad), 'contacts': got.get(STEP)}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
