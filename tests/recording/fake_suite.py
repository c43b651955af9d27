"""A stand-in for the remus-sim nodes: publishes every per-step contract topic from its own
publisher, in lockstep with named participants or free-running at a fixed rate, and prints
how many messages it published per topic (JSON on the last stdout line).

Used to test the recorder alone (tests/recording/test_recorder_live.py) and by
bench/bench_recorder.py; the real suite is tested in test_run_recording.py.

    python fake_suite.py --steps N [--dt S] [--rate HZ | --lockstep NAME ...] [--points K]
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--steps', type=int, required=True)
    parser.add_argument('--dt', type=float, default=0.0625)
    parser.add_argument('--rate', type=float, default=0.0,
                        help='steps per wall second when not in lockstep (0: as fast as possible)')
    parser.add_argument('--lockstep', action='append', default=[],
                        help='participant whose ack of each state is awaited (repeatable)')
    parser.add_argument('--points', type=int, default=20, help='sonar returns per ping')
    parser.add_argument('--wait-subscribers', type=float, default=10.0)
    parser.add_argument('--subscribers', type=int, default=1,
                        help='subscriptions every topic must have matched before the first step')
    parser.add_argument('--resend', type=float, default=0.5)
    parser.add_argument('--settle', type=float, default=0.3,
                        help='seconds after the matches before the first step')
    parser.add_argument('--linger', type=float, default=0.5,
                        help='seconds to stay up after the last step (late matches deliver)')
    parser.add_argument('--give-up', type=float, default=10.0,
                        help='lockstep: stop when no ack came for this many seconds')
    args = parser.parse_args()

    import rclpy
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray, Header
    from nav_msgs.msg import Odometry
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState, LaserScan, PointCloud2
    from diagnostic_msgs.msg import DiagnosticStatus
    from remus_msgs_py import contract as c
    from remus_msgs_py.ros import convert as cv
    from remus_msgs_py.ros.qos import topic_profile

    rclpy.init()
    node = Node('fake_suite')
    types = {c.CLOCK: Clock, c.STATE: Odometry, c.STATE_NED: Float64MultiArray,
             c.POSE: PoseStamped, c.POINTS: PointCloud2, c.SCAN: LaserScan,
             c.RUDDER: JointState, c.DEBUG: Float64MultiArray, c.ACK: Header,
             c.STATUS: DiagnosticStatus}
    pubs = {t.name: node.create_publisher(m, t.name, topic_profile(t)) for t, m in types.items()}
    counts = {name: 0 for name in pubs}
    acks: set[tuple[str, int]] = set()

    def on_ack(msg: Header) -> None:
        acks.add((msg.frame_id, cv.ns_of(msg.stamp)))

    if args.lockstep:
        node.create_subscription(Header, c.ACK.name, on_ack, topic_profile(c.ACK))

    def publish(name: str, msg: object) -> None:
        pubs[name].publish(msg)
        counts[name] += 1

    deadline = time.monotonic() + args.wait_subscribers
    while time.monotonic() < deadline and any(
            p.get_subscription_count() < args.subscribers for n, p in pubs.items()
            if not (n == c.ACK.name and not args.lockstep)):
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(args.settle)  # the subscribers' side of discovery
    rng = np.random.default_rng(7)
    publish(c.STATUS.name, cv.status_msg('running', 0, 4, 0.0))
    t0 = time.perf_counter()
    for i in range(args.steps):
        t = i * args.dt
        ns = c.stamp_ns(t)
        x = (float(i), 2.0 * i, 0.01 * i, 0.0, 0.001)
        publish(c.CLOCK.name, cv.clock_msg(ns))
        publish(c.STATE_NED.name, cv.state_ned_msg(t, x))
        publish(c.STATE.name, cv.odometry_msg(ns, x, 1.5))
        publish(c.POSE.name, cv.pose_msg(ns, x))
        r = rng.uniform(5.0, 100.0, args.points)
        b = rng.uniform(-1.0, 1.0, args.points)
        publish(c.POINTS.name, cv.pointcloud_from_contacts(ns, r, b))
        publish(c.SCAN.name, cv.laserscan_from_contacts(ns, r, b, max_range=110.0,
                                                        half_fov=1.0472))
        publish(c.RUDDER.name, cv.rudder_msg(ns, 0.001 * i))
        publish(c.DEBUG.name, cv.debug_msg([t] + [0.5] * (len(c.DEBUG_FIELDS) - 1)))
        publish(c.ACK.name, cv.ack_msg(ns, 'mission'))
        if args.lockstep:
            sent = last_send = time.monotonic()
            while not all((name, ns) in acks for name in args.lockstep):
                rclpy.spin_once(node, timeout_sec=0.01)
                if time.monotonic() - last_send > args.resend:
                    publish(c.STATE_NED.name, cv.state_ned_msg(t, x))
                    last_send = time.monotonic()
                if time.monotonic() - sent > args.give_up:
                    break
            else:
                continue
            print(json.dumps({'counts': counts, 'gave_up_at_step': i,
                              'acked_steps_per_s': i / (sent - t0)}), flush=True)
            return 3
        elif args.rate > 0.0:
            while time.perf_counter() < t0 + (i + 1) / args.rate:
                pass
    elapsed = time.perf_counter() - t0
    publish(c.STATUS.name, cv.status_msg('complete', 3, 4, (args.steps - 1) * args.dt))
    time.sleep(args.linger)
    print(json.dumps({'counts': counts, 'elapsed': elapsed}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
