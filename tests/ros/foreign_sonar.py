"""A stand-in for a real forward-look sonar driver, written only against the contract.

It knows a few obstacle points (NED, from the command line), reads the REP-105 Odometry and
publishes what a driver would: a LaserScan and a PointCloud2 (x, y, z float32 only, no range or
bearing fields) in the ``sonar`` frame, stamped with the state, on the topic names given on the
command line (the autopilot is remapped to them). No remus core is imported.

    python foreign_sonar.py SCAN_TOPIC POINTS_TOPIC north,east [north,east ...]
"""
import math
import struct
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan, PointCloud2, PointField

RANGE = 110.0
HALF_FOV = math.radians(60.0)
STEP = math.radians(1.0)


class Driver(Node):
    def __init__(self, scan_topic: str, points_topic: str, points: list) -> None:
        super().__init__('fake_sonar_driver')
        self.points = points
        q = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.scan_pub = self.create_publisher(LaserScan, scan_topic, q)
        self.cloud_pub = self.create_publisher(PointCloud2, points_topic, q)
        self.create_subscription(Odometry, '/remus/state', self.on_odom, q)

    def on_odom(self, msg: Odometry) -> None:
        p = msg.pose.pose.position
        o = msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (o.w * o.z + o.x * o.y), 1.0 - 2.0 * (o.y * o.y + o.z * o.z))
        n = int(round(2 * HALF_FOV / STEP)) + 1
        ranges = [math.inf] * n
        xyz = []
        for north, east in self.points:
            dx, dy = east - p.x, north - p.y  # ENU
            r = math.hypot(dx, dy)
            a = math.atan2(math.sin(math.atan2(dy, dx) - yaw), math.cos(math.atan2(dy, dx) - yaw))
            if r > RANGE or abs(a) > HALF_FOV:
                continue
            k = int(round((a + HALF_FOV) / STEP))
            ranges[k] = min(ranges[k], r)
            xyz.append((r * math.cos(a), r * math.sin(a), 0.0))
        scan = LaserScan()
        scan.header.stamp = msg.header.stamp
        scan.header.frame_id = 'sonar'
        scan.angle_min, scan.angle_increment = -HALF_FOV, STEP
        scan.angle_max = -HALF_FOV + (n - 1) * STEP
        scan.range_min, scan.range_max = 0.0, RANGE
        scan.ranges = ranges
        cloud = PointCloud2()
        cloud.header = scan.header
        cloud.height, cloud.width = 1, len(xyz)
        cloud.fields = [PointField(name=f, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                        for i, f in enumerate('xyz')]
        cloud.point_step, cloud.row_step = 12, 12 * len(xyz)
        cloud.data = b''.join(struct.pack('<fff', *v) for v in xyz)
        cloud.is_dense = True
        self.scan_pub.publish(scan)
        self.cloud_pub.publish(cloud)


def main() -> int:
    args = rclpy.utilities.remove_ros_args(sys.argv)
    points = [tuple(float(v) for v in a.split(',')) for a in args[3:]]
    rclpy.init(args=sys.argv)
    node = None
    try:
        node = Driver(args[1], args[2], points)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
