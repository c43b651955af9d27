"""The degraded-mode policy (issue 13): what the autopilot does while its sonar contacts are lost.

A ping is *lost* when it was due and the sonar said so (remus-sonar's lost-ping cloud, the
runner's ``remus_sonar.faults.ping_lost``). Until the next ping the autopilot has no contacts
it can trust. ``autopilot.on_sonar_loss`` says what then:

* ``keep_track`` (the default): steer the track without avoidance (no contacts into psi_oa);
  the mission goes on, reported as degraded with :data:`SONAR_LOST`;
* ``abort``: the same answer for that state, and the mission aborts there;
* ``slow`` (3-D runs only: they have speed control): as ``keep_track``, and the speed command
  is the leg's cruise speed times ``autopilot.speed.slow_fraction`` (:func:`lost_speed`), back
  to the law's own at the next good ping. A planar scenario refuses it
  (:func:`check_sonar_loss`).

Real silence (no message at all) is not a lost ping: in lockstep it still stalls the run with
an error naming the sonar. :func:`degraded_intervals` turns the per-step flags into the
``degraded`` list of a run's summary and mission.json, for the runner and the mission node alike.
"""
from __future__ import annotations

from typing import Any, Literal, NamedTuple, Sequence

__all__ = ['SONAR_LOST', 'SonarLossPolicy', 'Degraded', 'check_sonar_loss', 'degraded_intervals',
           'lost_speed', 'on_ping', 'slows']

SonarLossPolicy = Literal['keep_track', 'abort', 'slow']
SONAR_LOST = 'sonar_lost'
"""The reason reported while the contacts of a lost ping are held."""


class Degraded(NamedTuple):
    """The decision for a state answered with a ``lost`` ping held: avoid (use the contacts),
    the ``reason`` it is degraded ('' when not) and whether the mission must ``abort``
    (whether the speed is slowed: :func:`slows`)."""

    avoid: bool
    reason: str
    abort: bool


_OK = Degraded(True, '', False)


def on_ping(policy: SonarLossPolicy, lost: bool) -> Degraded:
    """The policy's decision for a state whose held ping is ``lost`` (or not)."""
    if not lost:
        return _OK
    return Degraded(False, SONAR_LOST, policy == 'abort')


def slows(policy: SonarLossPolicy, lost: bool) -> bool:
    """Whether a state whose held ping is ``lost`` gets the slowed speed (:func:`lost_speed`):
    only under ``slow``, only while lost."""
    return lost and policy == 'slow'


def lost_speed(u_cruise: float, slow_fraction: float) -> float:
    """[m/s] The speed command under ``slow`` while a lost ping is held: the leg's cruise speed
    ``u_cruise`` [m/s] times ``slow_fraction`` (``autopilot.speed.slow_fraction``, in (0, 1]:
    the speed the avoidance slow-down reaches at full avoidance, the natural "careful" speed)."""
    return u_cruise * slow_fraction


def check_sonar_loss(policy: SonarLossPolicy, *, vertical: bool) -> str:
    """'' when ``policy`` fits the run, else why not (the caller names the field
    ``autopilot.on_sonar_loss``): ``slow`` needs a 3-D scenario, the only one with speed control."""
    if policy == 'slow' and not vertical:
        return ("'slow' needs a 3-D scenario with speed control (vertical: true); a planar run "
                "takes keep_track or abort")
    return ''


def degraded_intervals(t: Sequence[float], reasons: Sequence[str]) -> list[dict[str, Any]]:
    """``[{reason, t_start, t_end}]`` from each logged step's time ``t`` [s] and degraded
    ``reason`` ('' when not): t_start the first step degraded, t_end the first step after it
    that is not (a good ping came), or the last logged step when the run ended degraded."""
    out: list[dict[str, Any]] = []
    open_: dict[str, Any] | None = None
    for ti, why in zip(t, reasons):
        if open_ is not None and why != open_['reason']:
            open_['t_end'] = float(ti)
            out.append(open_)
            open_ = None
        if why and open_ is None:
            open_ = {'reason': why, 't_start': float(ti), 't_end': None}
    if open_ is not None:
        open_['t_end'] = float(t[-1])
        out.append(open_)
    return out
