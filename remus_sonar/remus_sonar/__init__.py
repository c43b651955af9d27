"""Synthetic 2-D forward-look sonar (Fodrea 2002, Chapter IV.B): a pure numpy core.

``node`` (the ROS 2 sonar node) is the only module that imports rclpy.
"""
from .sonar import Contacts, Sonar, SonarParams, load_sonar, ping

__all__ = ['Contacts', 'Sonar', 'SonarParams', 'load_sonar', 'ping']
