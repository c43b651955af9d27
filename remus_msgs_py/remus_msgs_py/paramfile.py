"""Nested parameter mappings <-> flat, dotted ROS parameter names, and ``--params-file`` documents.

The launcher writes a scenario's blocks into a ``--params-file`` as dotted names
(``vehicle.hydrodynamics.Y_v``, ``autopilot.heading.poles``); a node declares the same names with
its package defaults (:func:`remus_msgs_py.ros.rosparams.declare_mapping`), so it also starts by
hand with ``--ros-args -p name:=value``, and rebuilds the nested mapping for
:func:`remus_msgs_py.params.build`. Pure: plain mappings in, plain mappings out.
"""
from __future__ import annotations

from typing import Any, Mapping

__all__ = ['flatten', 'params_file', 'unflatten']


def flatten(data: Mapping[str, Any], prefix: str = '', *, keep_none: bool = False) -> dict[str, Any]:
    """``{'a': {'b': 1}}`` -> ``{'a.b': 1}``; tuples become lists; ``None`` leaves are dropped
    (a params file has no null), or kept with ``keep_none`` (a node must still declare them, so
    a params file can set a field whose default is "none", e.g. a fin's ``limit``)."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f'{prefix}.{key}' if prefix else str(key)
        if isinstance(value, Mapping):
            out.update(flatten(value, name, keep_none=keep_none))
        elif value is None:
            if keep_none:
                out[name] = None
        elif isinstance(value, (list, tuple)):
            out[name] = list(value)
        else:
            out[name] = value
    return out


def unflatten(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Inverse of :func:`flatten`."""
    out: dict[str, Any] = {}
    for name, value in flat.items():
        node = out
        parts = name.split('.')
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return out


def params_file(node_name: str, params: Mapping[str, Any]) -> dict[str, Any]:
    """The YAML document of a ``--params-file`` for ``node_name`` (use ``'/**'`` for every node).

    Empty lists are left out: the ROS parameter file parser cannot type them, and every node
    declares them with an empty default.
    """
    flat = {k: v for k, v in flatten(params).items() if not (isinstance(v, list) and not v)}
    return {node_name: {'ros__parameters': flat}}
