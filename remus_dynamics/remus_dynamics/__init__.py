"""REMUS 100 planar steering model (Fodrea 2002, Chapter II): a pure numpy core.

``node`` (the ROS 2 dynamics node) is the only module that imports rclpy.
"""
from .derived import open_loop_poles, steady_turn
from .integrators import euler_step, make_stepper, rk4_step
from .model import (Current, LinearSteering, VehicleState, linear_steering, state_derivative,
                    steering_matrices)
from .params import ConfigError, VehicleParams, load_vehicle

__all__ = ['ConfigError', 'Current', 'LinearSteering', 'VehicleParams', 'VehicleState',
           'euler_step', 'linear_steering', 'make_stepper', 'load_vehicle', 'open_loop_poles',
           'rk4_step', 'state_derivative', 'steady_turn', 'steering_matrices']
