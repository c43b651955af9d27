"""Declaring a nested parameter mapping on a node as flat, dotted ROS parameters.

The names and the ``--params-file`` layout are pure and live in :mod:`remus_msgs_py.paramfile`
(re-exported here for the nodes); this module adds what needs a live node and
``rcl_interfaces``. No rclpy import at module level.
"""
from __future__ import annotations

from typing import Any, Mapping

from ..paramfile import flatten, params_file, unflatten

__all__ = ['declare_mapping', 'flatten', 'params_file', 'unflatten']


def declare_mapping(node: Any, defaults: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    """Declare every leaf of ``defaults`` under ``prefix`` on ``node``; return the nested values.

    Parameters are dynamically typed, so ``3`` where ``3.0`` was expected is accepted here and
    checked by :func:`remus_msgs_py.params.build`, whose errors name the dotted field.
    An empty list from a params file arrives as ``None`` and is returned as ``[]``.
    """
    from rcl_interfaces.msg import ParameterDescriptor
    desc = ParameterDescriptor(dynamic_typing=True)
    flat = flatten(defaults, keep_none=True)  # a None default is declared unset, so a file can set it
    values: dict[str, Any] = {}
    for name, default in flat.items():
        full = f'{prefix}.{name}' if prefix else name
        value = node.declare_parameter(full, default, desc).value
        if value is None and isinstance(default, list):
            value = []
        values[name] = list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') else value
    return unflatten(values)
