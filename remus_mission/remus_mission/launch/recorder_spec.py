"""The recorder process of a ``remus-sim run``: its parameters file and its :class:`ProcessSpec`.

In lockstep the recorder is a lockstep participant named :data:`RECORDER_PARTICIPANT`, so the
dynamics waits for it and nothing can be lost (see ``docs/recording.md``); in realtime it is only
present and takes everything through keep-all queues. The run command calls
:func:`recorder_process` with the run's options and adds the spec to the plan's ``extra``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

from remus_msgs_py import contract as c
from remus_msgs_py.lockstep import clock_interval
from remus_msgs_py.paramfile import params_file
from remus_msgs_py.params import dump_yaml, to_mapping

from ..recording.recorder import LockstepParams, RecorderParams
from ..scenario import Scenario
from .node_params import startup_timeout
from .orchestrate import Mode, console_command, run_clock_period
from .procs import ProcessSpec

__all__ = ['RECORDER_LAG', 'RECORDER_PARTICIPANT', 'recorder_process', 'recorder_remaps', 'start_topics']

RECORDER_PARTICIPANT = 'recorder'
"""The lockstep ack name of the recorder that ``remus-sim run`` starts."""
RECORDER_LAG = 32
"""Steps that recorder may fall behind in lockstep (the dynamics' ``lockstep.lag``): enough for it
to work through its queues on the other core while the ring runs, far inside the contract's
``MAX_LAG``."""


def recorder_remaps(node_args: Mapping[str, Sequence[str]]) -> tuple[str, ...]:
    """The autopilot's topic remaps of a run (its ``-r`` rules in ``node_args``, see
    :func:`.node_params.node_args`) as the recorder's own ``-r`` rules: the bag then holds what
    the autopilot took (a sonar driver's contacts on its own topic) under the contract's name,
    which is what a replay into an autopilot plays. Node-name rules (``__node``, ``__ns``) stay
    the autopilot's."""
    rules = tuple(node_args.get('autopilot', ()))
    out: list[str] = []
    for flag, rule in zip(rules[::2], rules[1::2]):
        if flag == '-r' and not rule.startswith('__'):
            out += ['-r', rule]
    return tuple(out)


def _join_timeout(timeout: float, own_autopilot: bool) -> float:
    """How long the recorder waits for every awaited topic's publisher before joining: with
    remus-autopilot in the run (which publishes debug and rudder) half the dynamics' startup
    timeout, so a slow start loses nothing; with the user's own autopilot, which may have no
    debug topic, the recorder's default."""
    if not own_autopilot:
        return LockstepParams().join_timeout
    return startup_timeout(timeout) / 2.0


def start_topics(absent: Sequence[str] = ()) -> tuple[str, ...]:
    """The mission node's once-at-start topics (transient local: path, obstacles, status), which
    the run's recorder awaits before it joins, unless the run does not start the mission node."""
    return tuple(t.name for t in c.TOPICS if t.publisher == 'remus-mission'
                 and t.qos.durability == 'transient_local' and t.publisher not in absent)


def recorder_process(scenario: Scenario, run_dir: Path, bag: Path, *, mode: Mode,
                     clock_period: float | None, timeout: float, own_autopilot: bool = True,
                     remaps: Sequence[str] = (), absent: Sequence[str] = (),
                     image: bool = False) -> ProcessSpec:
    """Write ``<run_dir>/recorder.params.yaml`` and return the recorder's process spec.

    Lockstep: the recorder acknowledges each state once it holds the state, the rudder, the
    debug vector, (when a ping is due, the scenario's ``sonar.ping_period``) the contacts and
    (when the dynamics sends one, its ``clock_period`` [s], None for the mode's default) the
    /clock. Realtime: it is only present (the dynamics starts once its ack publisher exists,
    which it creates after matching the state publishers). ``timeout`` [s] is the run's silence
    timeout; ``remaps`` are extra ``-r`` rules (:func:`recorder_remaps`); ``absent`` the suite's
    programs the run does not start (``remus-sonar``: the recorder's ``lockstep.absent``). The bag ``bag`` must
    not exist; it gets the run's resolved scenario (``<run_dir>/scenario.yaml``, written by the
    launcher before any process starts). ``image``: a sonar-image run (``--sonar-image``), whose
    image topic is recorded and awaited with the contacts.
    """
    lockstep = mode == 'lockstep'
    params = RecorderParams(
        output=str(Path(bag).resolve()), overwrite=False,  # the file is reused by hand later
        # a 3-D run adds its stern-plane and speed commands to the contract's topics
        topics=RecorderParams().topics + (tuple(t.name for t in c.TOPICS3D) if scenario.vertical else ())
        + (tuple(t.name for t in c.TOPICS_IMAGE) if image else ())
        + (tuple(t.name for t in c.TOPICS_NAV) if scenario.navigation.enabled else ()),
        scenario_file=str((run_dir / 'scenario.yaml').resolve()),
        lockstep=LockstepParams(name=RECORDER_PARTICIPANT, acknowledge=lockstep,
                                ping_period=scenario.sonar.ping_period if lockstep else -1.0,
                                per_step=LockstepParams().per_step  # issue 12: the estimate too
                                + (tuple(t.name for t in c.TOPICS_NAV) if scenario.navigation.enabled else ()),
                                per_ping=LockstepParams().per_ping
                                + (tuple(t.name for t in c.TOPICS_IMAGE) if image else ()),
                                clock_interval=clock_interval(run_clock_period(
                                    mode, clock_period), scenario.dt),
                                ack_every=max(1, RECORDER_LAG // 4) if lockstep else 1,
                                timeout=max(timeout / 2.0, 0.5),
                                join_timeout=_join_timeout(timeout, own_autopilot),
                                absent=tuple(absent), at_start=start_topics(absent)))
    files = run_dir / 'recorder.params.yaml'
    doc = params_file('/**', {**to_mapping(params), 'use_sim_time': True})
    files.write_text(dump_yaml(doc), encoding='utf-8')
    return ProcessSpec('recorder', (console_command('remus-recorder'), '--ros-args',
                                    '--params-file', str(files), *remaps),
                       participant=RECORDER_PARTICIPANT, lag=RECORDER_LAG if lockstep else 0,
                       stop_first=True)
