"""Avoidance autopilot of Fodrea (2002), Chapters III-IV: a pure numpy core.

``node`` (the ROS 2 autopilot node) is the only module that imports rclpy.
"""
from .autopilot import Autopilot, AutopilotState, Command, build_autopilot, initial_state, step
from .params import AutopilotParams, load_autopilot

__all__ = ['Autopilot', 'AutopilotParams', 'AutopilotState', 'Command', 'build_autopilot',
           'initial_state', 'load_autopilot', 'step']
