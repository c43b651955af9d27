"""Listens on /tf and /tf_static (raw bytes, tf2's QoS) until SIGINT/SIGTERM, then prints what
it received as JSON: each message decoded by remus_msgs_py.tf.read_tf_message. Run with a
``tf2_msgs`` on PYTHONPATH (tests/ros/test_live_tf.py puts a stand-in there)."""
from __future__ import annotations

import json
import signal
import sys


def main() -> int:
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from tf2_msgs.msg import TFMessage

    import remus_msgs_py.tf as tf
    from remus_msgs_py.ros.qos import profile

    stop: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('tf_listener')
    got: dict[str, list] = {tf.TF: [], tf.TF_STATIC: []}
    for topic in got:
        node.create_subscription(TFMessage, topic, lambda data, t=topic: got[t].append(
            [list(x) for x in tf.read_tf_message(data)]), profile(tf.QOS[topic]), raw=True)
    print('listening', flush=True)
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps(got), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
