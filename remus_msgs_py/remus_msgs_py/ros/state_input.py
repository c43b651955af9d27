"""The vehicle-state subscription every lockstep participant makes, by its ``state_input``.

``ned`` reads :data:`~remus_msgs_py.contract.STATE_NED` as CDR bytes (the model's doubles,
bit-exact: the hot path of lockstep); ``odometry`` reads any REP-105 Odometry on
:data:`~remus_msgs_py.contract.STATE` (a foreign navigation filter), its heading unwrapped to
the nearest turn of the previous one so psi stays continuous; ``estimate`` reads
:data:`~remus_msgs_py.contract.NAV_STATE_NED`, the same layout with the navigation estimate's
position (what an onboard autopilot steers on, issue 12). What to do with a state (answer,
repeat, drop: :class:`remus_msgs_py.lockstep.Answered`) is the caller's. With ``vertical``
(a 3-D run) the state is the 3-D one (:func:`.convert3d.state3d_from_ned_cdr`, ``ned`` only).
"""
from __future__ import annotations

from typing import Any, Callable, Literal, get_args

from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray

from .. import contract as c
from ..params import ConfigError
from .convert import ConvertError, NedState, state_from_ned_cdr, state_from_odometry
from .convert3d import state3d_from_ned_cdr
from .nodes import BadMessages
from .qos import topic_profile

__all__ = ['STATE_INPUTS', 'StateInput', 'StateInputKind']

StateInputKind = Literal['ned', 'odometry', 'estimate']
STATE_INPUTS: tuple[str, ...] = get_args(StateInputKind)

StateCallback = Callable[[float, int, NedState], None]
"""Called with ``(t [s], stamp [ns], (north, east, psi, v, r))`` for every well-formed state."""


class StateInput:
    """Subscribes ``node`` to the state per ``kind`` and calls ``on_state`` for each good message;
    a malformed one is counted in ``bad`` and dropped. A bad ``kind`` raises
    :class:`~remus_msgs_py.params.ConfigError` naming ``source`` and ``state_input``."""

    def __init__(self, node: Any, kind: str, on_state: StateCallback, bad: BadMessages, *,
                 source: str, vertical: bool = False) -> None:
        if kind not in STATE_INPUTS:
            raise ConfigError(source, 'state_input', f'expected one of {STATE_INPUTS}, got {kind!r}')
        if vertical and kind != 'ned':
            raise ConfigError(source, 'state_input', f"a 3-D (vertical) run reads the state from "
                              f"{c.STATE_NED.name} only ('ned'), got {kind!r}")
        self.read_ned = state3d_from_ned_cdr if vertical else state_from_ned_cdr
        self.kind = kind
        self.on_state = on_state
        self.bad = bad
        self.psi_prev: float | None = None  # the last heading read: what Odometry's is unwrapped to
        if kind in ('ned', 'estimate'):
            topic = c.STATE_NED if kind == 'ned' else c.NAV_STATE_NED
            self.subscription = node.create_subscription(
                Float64MultiArray, topic.name, self.on_ned, topic_profile(topic), raw=True)
        else:
            self.subscription = node.create_subscription(
                Odometry, c.STATE.name, self.on_odometry, topic_profile(c.STATE))

    def on_ned(self, data: bytes) -> None:
        try:
            t, x = self.read_ned(data)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        self.on_state(t, c.stamp_ns(t), x)

    def on_odometry(self, msg: Odometry) -> None:
        try:
            ns, x = state_from_odometry(msg, self.psi_prev)
        except ConvertError as exc:
            self.bad.drop(exc)
            return
        self.psi_prev = x[2]
        self.on_state(ns * 1e-9, ns, x)
