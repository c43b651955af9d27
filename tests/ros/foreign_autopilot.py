"""A minimal heading-hold autopilot written only against the topic contract (no remus core).

Reads the mission Path and the REP-105 Odometry, steers for the last waypoint with a PD law on
ENU yaw, and answers every state with a JointState rudder stamped like that state, which is all
lockstep needs. Run as its own process: ``python foreign_autopilot.py``.
"""
import math
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState

from remus_msgs_py import contract as c

LIMIT = math.radians(9.0)


def qos(spec: c.QosSpec) -> QoSProfile:
    return QoSProfile(depth=spec.depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if spec.durability == 'transient_local'
                      else DurabilityPolicy.VOLATILE)


class HeadingHold(Node):
    def __init__(self) -> None:
        super().__init__('heading_hold')
        self.goal = None
        self.pub = self.create_publisher(JointState, c.RUDDER.name, qos(c.RUDDER.qos))
        self.create_subscription(Path, c.PATH.name, self.on_path, qos(c.PATH.qos))
        self.create_subscription(Odometry, c.STATE.name, self.on_odom, qos(c.STATE.qos))

    def on_path(self, msg: Path) -> None:
        p = msg.poses[-1].pose.position
        self.goal = (p.x, p.y)  # ENU

    def on_odom(self, msg: Odometry) -> None:
        if self.goal is None:
            return
        p = msg.pose.pose.position
        q = msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        want = math.atan2(self.goal[1] - p.y, self.goal[0] - p.x)
        err = math.atan2(math.sin(want - yaw), math.cos(want - yaw))
        # contract: positive rudder yaws to port = positive ENU yaw rate
        rudder = max(-LIMIT, min(LIMIT, 1.0 * err - 1.0 * msg.twist.twist.angular.z))
        out = JointState()
        out.header.stamp = msg.header.stamp
        out.name = [c.RUDDER_JOINT]
        out.position = [rudder]
        self.pub.publish(out)


def main() -> int:
    rclpy.init(args=sys.argv)
    node = None
    try:
        node = HeadingHold()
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
