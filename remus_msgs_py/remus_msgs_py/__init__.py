"""The remus-sim contract: frames, parameter records and (in ``contract``) the topics.

``frames`` and ``params`` are numpy/pyyaml only; modules that build ROS messages import rclpy
message packages and are imported explicitly by the nodes.
"""
from .params import ConfigError

__all__ = ['ConfigError']
