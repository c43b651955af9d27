"""remus-dynamics' run parameters (everything but the vehicle): step, duration, start, mode,
pacing, the lockstep handshake and the realtime watchdog. Pure records, so the launcher and the
tests build and check them without rclpy; the node declares them as ROS parameters
(:func:`remus_msgs_py.ros.rosparams.declare_mapping`)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import remus_msgs_py.contract as c
from remus_msgs_py.lockstep import clock_interval

__all__ = ['CurrentParams', 'LockstepParams', 'RunParams', 'StartParams', 'WatchdogParams']


@dataclass(frozen=True)
class StartParams:
    """Initial state: NED position [m], heading [deg], sway [m/s], yaw rate [rad/s]; depth [m]
    (3-D runs only)."""

    north: float = 0.0
    east: float = 0.0
    psi_deg: float = 0.0
    v: float = 0.0
    r: float = 0.0
    depth: float = 0.0


@dataclass(frozen=True)
class CurrentParams:
    """Water current, NED [m/s]."""

    north: float = 0.0
    east: float = 0.0


@dataclass(frozen=True)
class LockstepParams:
    """Lockstep handshake: extra ack ``participants``, of which ``lagging`` ones may be up to
    ``lag`` steps behind (:mod:`remus_msgs_py.lockstep`); wall-clock ``timeout`` per step [s],
    ``startup_timeout`` for the peers to appear [s], ``resend_period`` [s]."""

    participants: tuple[str, ...] = ()
    lagging: tuple[str, ...] = ()
    lag: int = 0
    timeout: float = 10.0
    startup_timeout: float = 60.0
    resend_period: float = 0.5

    def __post_init__(self) -> None:
        stray = sorted(set(self.lagging) - set(self.participants))
        if stray:
            raise ValueError(f'lockstep.lagging names {stray}, which are not in lockstep.participants')
        if not 0 <= self.lag <= c.MAX_LAG:
            raise ValueError(f'lockstep.lag must be 0..{c.MAX_LAG} steps, got {self.lag}')


@dataclass(frozen=True)
class WatchdogParams:
    """Realtime command watchdog: ``centre_after`` [s, wall] without a rudder command, the rudder
    is centred rather than held (negative: held until the ``silence_timeout`` abort)."""

    centre_after: float = 1.0


@dataclass(frozen=True)
class RunParams:
    """Everything this node takes besides the vehicle: step, duration, start, mode and pacing."""

    dt: float = 0.0625
    duration: float = 1800.0
    mode: Literal['lockstep', 'realtime'] = 'lockstep'
    rate: float = 1.0
    silence_timeout: float = 10.0
    start: StartParams = StartParams()
    current: CurrentParams = CurrentParams()
    lockstep: LockstepParams = LockstepParams()
    publish_clock: bool = True
    clock_period: float = 0.0
    skip_unsubscribed: bool = True
    publish_tf: bool = True
    """``/tf`` and ``/tf_static`` live where ``tf2_msgs`` is importable (remus_msgs_py.ros.live_tf)."""
    vertical: bool = False
    run_dir: str = ''
    """Realtime: the folder ``realtime.json`` (:meth:`RealtimeHealth.summary`) is written to
    when the mission ends and when the node stops; empty: not written."""
    start_settle: float = 0.2
    """Realtime: [s, wall] from every peer present to the first state. A node that has just
    matched then holds its mission first (the autopilot answers no state before the mission's
    path reaches it, and realtime re-sends none). Lockstep needs none: its gate waits."""
    diagnostics_period: float = 1.0
    """[s, wall] between realtime ``/diagnostics`` messages."""
    seed: int = 0
    """The scenario's seed: the navigation estimate's draws are keyed on it and the step."""
    watchdog: WatchdogParams = WatchdogParams()

    def __post_init__(self) -> None:
        if self.dt <= 0.0 or self.duration <= 0.0 or self.rate <= 0.0:
            raise ValueError(f'dt, duration and rate must be > 0, got {self.dt}, {self.duration}, {self.rate}')
        if not self.clock_period >= 0.0:
            raise ValueError(f'clock_period must be >= 0 s (0: every step), got {self.clock_period}')

    @property
    def clock_interval(self) -> float:
        """Simulated time [s] between /clock messages: ``clock_period`` in whole steps, >= 1.

        /clock sets every ``use_sim_time`` node's clock; no lockstep participant needs it (each
        answers the stamped state), and each /clock costs a delivery to every node, about a
        quarter of a lockstep step's middleware work (docs/performance.md). A simulator's
        clock may be coarser than its step: gazebo_ros (Gazebo classic) publishes it at 10 Hz.
        """
        return clock_interval(self.clock_period, self.dt)
