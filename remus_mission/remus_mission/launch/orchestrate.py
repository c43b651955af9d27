"""One run of the node suite: write the run folder, start every process, watch, stop, report.

The launcher is not a ROS participant. It learns the outcome from the files the mission node
writes into the run folder (``progress.json`` while running, ``trajectory.csv`` and
``mission.json`` at the end) and from its children's exit codes: the run succeeds when
``mission.json`` appears, and fails as soon as any required process exits before that (unless
it is one of ``RunPlan.restart``, in realtime: then it is started again with the same command).
A failed run's message starts with its root cause when the launcher can tell it
(:func:`root_cause`: a process that is stopped, or the topic the failed node's last error names).

Process faults (``NODE:kill=T``, ``NODE:stop=T0:T1``, :mod:`remus_mission.faults`) are the
launcher's: it reads the simulated time from ``progress.json`` (written every 0.5 s wall) and
signals the process group at the first reading at or after T.
"""
from __future__ import annotations

import json
import os
import re
import shlex
import signal
import shutil
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Collection, Literal, Sequence

from remus_msgs_py.params import dump_yaml

from ..faults import ProcessState, process_actions
from ..metrics import RunMetrics
from ..metrics3d import RunMetrics3D
from ..results import read_csv, summarize_columns, summarize_columns3d
from ..scenario import Scenario, resolved_mapping
from .fork import console_main, preload, warm
from .node_params import NODE_NAMES, node_parameters, write_params_files
from .procs import (Child, DiscoveryRange, EventLog, ProcessSpec, child_env, is_stopped, last_error, pin,
                    signal_child, start, stop_all, tail)

__all__ = ['CLOCK_PERIOD', 'RunPlan', 'RunResult', 'console_command', 'execute', 'node_specs',
           'run_clock_period', 'summarize_run']

Mode = Literal['lockstep', 'realtime']
Spawn = Literal['exec', 'fork']

PREFIXABLE = (*NODE_NAMES, 'recorder', 'foxglove')
"""The processes of a ``remus-sim run`` that ``--prefix NODE:CMD`` may name."""

CLOCK_PERIOD: dict[Mode, float] = {'lockstep': 1.0, 'realtime': 0.0}
"""Default simulated seconds between /clock messages (0: every step). In lockstep every node
answers stamped states and /clock only sets the node clocks (logs, tools), so once per simulated
second; in realtime an onboard autopilot may run timers on the sim clock, so every step."""


@dataclass(frozen=True)
class RunPlan:
    """What to run. ``nodes`` are the suite's nodes to start (a subset of NODE_NAMES); ``extra``
    are further processes (the recorder, a user's replacement node) whose ``participant`` names
    the dynamics waits for in lockstep. ``cpus`` pins every child once it is up
    (:func:`pin_when_up`); ``wall_limit`` [s] fails a
    run that takes longer. ``clock_period`` [s of simulated time] between /clock messages, None
    for the mode's :data:`CLOCK_PERIOD`. ``spawn``: ``exec`` runs each process's command;
    ``fork`` forks the suite's console scripts (remus-dynamics ... remus-recorder) from this
    process, which imports their modules once (:mod:`.fork`), and execs any other command.
    ``stop_deadlines`` [s]: how long each child gets after SIGINT, then after SIGTERM, at the end
    (:func:`~.procs.stop_all`), before SIGKILL. ``prefix``: by process name, a command that
    process is started under as ``CMD <its argv>`` (:func:`launch_specs`; always exec'd, never
    forked), e.g. ``ip netns exec host_b``. ``discovery_range``: every child's
    ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (:func:`~.procs.child_env`)."""

    scenario: Scenario
    run_dir: Path
    domain_id: int
    mode: Mode = 'lockstep'
    rate: float = 1.0
    nodes: tuple[str, ...] = NODE_NAMES
    extra: tuple[ProcessSpec, ...] = ()
    timeout: float = 10.0
    cpus: tuple[int, ...] | None = None
    wall_limit: float | None = None
    node_args: dict[str, tuple[str, ...]] = field(default_factory=dict)
    clock_period: float | None = None
    spawn: Spawn = 'exec'
    stop_deadlines: tuple[float, float] = (5.0, 3.0)
    prefix: dict[str, tuple[str, ...]] = field(default_factory=dict)
    discovery_range: DiscoveryRange = 'LOCALHOST'
    restart: tuple[str, ...] = ()
    """Processes started again, with the same command, when they exit before the mission ends
    (realtime runs; at most :data:`MAX_RESTARTS` times each)."""


@dataclass(frozen=True)
class RunResult:
    """How a run ended. ``failed`` names the process that died or stalled (None: none did).

    ``warnings`` name processes that hung at the end of a completed run and were killed, which
    does not fail it (every one is named; ``failed`` is the first other bad exit): the mission node had written its files and the recorder (a ``stop_first``
    process, whose hang does fail the run) had closed its bag before they were signalled.
    """

    ok: bool
    outcome: dict[str, Any] | None
    failed: str | None
    message: str
    exit_codes: dict[str, int | None]
    wall: float
    interrupted: bool = False
    warnings: tuple[str, ...] = ()
    events: tuple[dict[str, Any], ...] = ()
    """Process faults signalled and restarts made: ``{event, node, t, wall}`` (``t`` the
    simulated time last reported, ``wall`` [s] since the start; a restart adds ``code``)."""


def run_clock_period(mode: Mode, requested: float | None) -> float:
    """The dynamics' ``clock_period`` [s] for a run: ``requested``, else the mode's default."""
    return CLOCK_PERIOD[mode] if requested is None else requested


def console_command(name: str) -> str:
    """The console script ``name`` next to this Python (the venv), else from PATH."""
    local = Path(sys.executable).parent / name
    if local.exists():
        return str(local)
    found = shutil.which(name)
    if found is None:
        raise FileNotFoundError(f'console command {name!r} not found next to {sys.executable} or on PATH')
    return found


def participants(plan: RunPlan) -> list[str]:
    """Lockstep ack names the dynamics waits for (realtime: only for them to be present, so a
    recorder has matched before the first state; the mission node is no participant there)."""
    if plan.mode != 'lockstep':
        return [p.participant for p in plan.extra if p.participant]
    names = ['mission'] if 'mission' in plan.nodes else []
    return names + [p.participant for p in plan.extra if p.participant]


def lagging(plan: RunPlan) -> tuple[list[str], int]:
    """Participants that may lag (lockstep only) and the lag the dynamics allows them: the
    smallest they asked for."""
    specs = [p for p in plan.extra if p.participant and p.lag > 0] if plan.mode == 'lockstep' else []
    return [p.participant for p in specs if p.participant], min((p.lag for p in specs), default=0)


def cpus_for(spec: ProcessSpec, plan: RunPlan) -> tuple[int, ...] | None:
    """The CPUs a child is pinned to: ``plan.cpus``, except that a lagging lockstep participant
    and an observer get every other CPU this process may use, when there is one.

    In lockstep only one process of the ring computes at a time and a wake-up across cores
    costs more than the work, so the ring shares its CPUs; a lagging recorder works through its
    queues in parallel, so it belongs elsewhere (measured: docs/performance.md).
    """
    if plan.cpus is None:
        return None
    if spec.observer or (plan.mode == 'lockstep' and spec.participant and spec.lag > 0):
        others = tuple(sorted(os.sched_getaffinity(0) - set(plan.cpus)))
        if others:
            return others
    return plan.cpus


def node_specs(plan: RunPlan) -> list[ProcessSpec]:
    """Write the resolved scenario and the params files; the suite's process specs (dynamics last)."""
    scenario_file = plan.run_dir / 'scenario.yaml'
    scenario_file.write_text(dump_yaml(resolved_mapping(plan.scenario), sort_keys=False),
                             encoding='utf-8')
    params = node_parameters(plan.scenario, scenario_file=scenario_file, run_dir=plan.run_dir,
                             mode=plan.mode, rate=plan.rate, participants=participants(plan),
                             lagging=lagging(plan), timeout=plan.timeout, own_autopilot='autopilot' in plan.nodes,
                             clock_period=run_clock_period(plan.mode, plan.clock_period))
    files = write_params_files(params, plan.run_dir)
    order = [n for n in ('mission', 'autopilot', 'sonar', 'dynamics') if n in plan.nodes]
    return [ProcessSpec(n, (console_command(f'remus-{n}'), '--ros-args', '--params-file', str(files[n]),
                            *plan.node_args.get(n, ())))
            for n in order]


def parse_prefixes(items: Sequence[str], started: Collection[str]) -> dict[str, tuple[str, ...]]:
    """``NODE:CMD`` items (``--prefix``) as the command each process is started under, by name;
    ValueError naming the item when NODE is not one of :data:`PREFIXABLE`, is not in
    ``started`` (the processes this run starts), is given twice, or CMD is empty or not found."""
    out: dict[str, tuple[str, ...]] = {}
    for item in items:
        name, sep, cmd = item.partition(':')
        if not sep or name not in PREFIXABLE:
            raise ValueError(f"--prefix {item!r}: expected NODE:CMD with NODE one of {', '.join(PREFIXABLE)}")
        if name not in started:
            raise ValueError(f'--prefix {item!r}: this run does not start the {name}')
        if name in out:
            raise ValueError(f'--prefix {item!r}: a second prefix for the {name}')
        try:
            argv = tuple(shlex.split(cmd))
        except ValueError as exc:
            raise ValueError(f'--prefix {item!r}: {exc}') from None
        if not argv:
            raise ValueError(f'--prefix {item!r}: empty command')
        if shutil.which(argv[0]) is None:
            raise ValueError(f'--prefix {item!r}: command {argv[0]!r} not found')
        out[name] = argv
    return out


def launch_specs(plan: RunPlan) -> list[ProcessSpec]:
    """Every process of the run in start order (the nodes, the plan's extras, the dynamics last),
    each under its :attr:`RunPlan.prefix` command; writes the params files (:func:`node_specs`)."""
    nodes = node_specs(plan)
    specs = [*[s for s in nodes if s.name != 'dynamics'], *plan.extra,
             *[s for s in nodes if s.name == 'dynamics']]
    return [replace(s, argv=(*plan.prefix[s.name], *s.argv)) if s.name in plan.prefix else s
            for s in specs]


def forked_mains(specs: list[ProcessSpec], exclude: Collection[str] = ()) -> dict[str, str]:
    """``module:function`` of each spec that runs one of this Python's console scripts
    (:func:`.fork.console_main`), by spec name, but for the names in ``exclude`` (prefixed
    processes): with ``spawn='fork'`` those are forked, the others exec'd."""
    return {s.name: e for s in specs if s.name not in exclude
            for e in [console_main(s.argv[0])] if e is not None}


def preload_main(entry: str, events: Callable[[str], None]) -> Callable[[], Any]:
    """Import ``entry`` here (:func:`.fork.preload`) and :func:`.fork.warm` what it loaded."""
    main = preload(entry)
    events(f'preloaded {entry} ({warm()} message types)')
    return main


PIN_AFTER = 5.0
"""Seconds after its start at which a child that has written nothing yet is pinned anyway."""


def pin_when_up(children: list[Child], plan: RunPlan, events: Callable[[str], None]) -> None:
    """Pin each child that is up (has written its first log line: a remus-sim node once it is
    built) or has run :data:`PIN_AFTER` s, to its :func:`cpus_for`; the run's children are
    started unpinned, so their start-up uses every CPU."""
    now = time.monotonic()
    for ch in children:
        cpus = cpus_for(ch.spec, plan)
        if ch.pinned or cpus is None or ch.returncode() is not None:
            continue
        if ch.has_written() or now - ch.started_at > PIN_AFTER:
            threads = pin(ch, cpus)
            events(f'pinned {ch.name} ({threads} threads) to CPU {",".join(map(str, cpus))}')


def execute(plan: RunPlan, *, progress: Callable[[dict[str, Any], float], None] | None = None,
            poll: float = 0.01) -> RunResult:
    """Run ``plan`` to its end; always stops every child before returning. Its events go to
    ``launcher.log`` in the run folder."""
    events = EventLog(plan.run_dir / 'launcher.log')
    events('writing the params files')
    specs = launch_specs(plan)
    env = child_env(plan.domain_id, discovery_range=plan.discovery_range)
    forked = forked_mains(specs, exclude=plan.prefix) if plan.spawn == 'fork' else {}
    children: list[Child] = []
    t0 = time.monotonic()
    mission_file = plan.run_dir / 'mission.json'
    progress_file = plan.run_dir / 'progress.json'
    failed: str | None = None
    message = ''
    outcome: dict[str, Any] | None = None
    interrupted = False
    next_progress = 0.0
    faults = Faulting(plan)
    try:
        for spec in specs:
            # each node is imported just before its fork: it starts while the next one imports
            main = preload_main(forked[spec.name], events) if spec.name in forked else None
            children.append(start(spec, env, plan.run_dir, main=main))
            how = ', forked' if main is not None else ''
            events(f'started {spec.name} (pid {children[-1].popen.pid}{how}): {shlex.join(spec.argv)}')
        while True:
            pin_when_up(children, plan, events)
            if mission_file.exists():
                try:  # the mission node replaces it whole; another writer may be half-way
                    outcome = json.loads(mission_file.read_text(encoding='utf-8'))
                except (OSError, ValueError):
                    outcome = None
                if outcome is not None:
                    events('read mission.json')
                    break
            now = time.monotonic()
            faults.signal(children, now - t0, events)
            dead = [ch for ch in children if ch.spec.required and ch.returncode() is not None]
            for ch in [ch for ch in dead if faults.may_restart(ch)]:
                main = preload_main(forked[ch.name], events) if ch.name in forked else None
                again = start(ch.spec, env, plan.run_dir, main=main)
                children[children.index(ch)] = faults.restart(ch, again, now - t0, events)
                dead.remove(ch)
            if dead:
                ch = dead[0]
                failed = ch.name
                message = (faults.cause(ch) or root_cause(children, ch)) + (
                    f'{ch.name} exited with code {ch.returncode()} before the mission ended')
                break
            if plan.wall_limit is not None and now - t0 > plan.wall_limit:
                failed = 'launcher'
                message = f'the run took longer than {plan.wall_limit:g} s'
                break
            if progress is not None and now >= next_progress:
                next_progress = now + 0.5
                try:
                    progress(json.loads(progress_file.read_text(encoding='utf-8')), now - t0)
                except (OSError, ValueError):
                    pass
            time.sleep(poll)
    except KeyboardInterrupt:
        interrupted = True
        message = 'interrupted'
    finally:
        faults.resume(children, events)  # a stopped child would not stop on SIGINT
        stop_all(children, int_deadline=plan.stop_deadlines[0], term_deadline=plan.stop_deadlines[1],
                 log=events)
        events('every child stopped')
        events.close()
    wall = time.monotonic() - t0
    codes = {ch.name: ch.returncode() for ch in children}
    warnings: list[str] = []
    if failed is None and not interrupted:
        for ch in children:
            if ch.returncode() == 0:
                continue
            if ch.hung and outcome is not None and not ch.spec.stop_first:
                warnings.append(stop_failure(ch))
            elif failed is None:
                failed, message = ch.name, stop_failure(ch)
    ok = failed is None and not interrupted and outcome is not None
    return RunResult(ok, outcome, failed, message, codes, wall, interrupted, tuple(warnings),
                     tuple(faults.events))


MAX_RESTARTS = 3
"""How many times ``--restart`` starts one process again in a run."""

_SIGNALS = {'kill': signal.SIGKILL, 'stop': signal.SIGSTOP, 'cont': signal.SIGCONT}


class Faulting:
    """A run's process faults and restarts, as the launcher's loop meets them: it reads the
    simulated time from ``progress.json`` (:func:`remus_mission.faults.process_actions` decides),
    signals the children and records what it did in :attr:`events`."""

    def __init__(self, plan: RunPlan) -> None:
        self.faults = plan.scenario.faults.process
        self.state = ProcessState.start(len(self.faults))
        self.rate = plan.rate if plan.mode == 'realtime' else 1.0
        self.restartable = set(plan.restart) if plan.mode == 'realtime' else set()
        self.progress_file = plan.run_dir / 'progress.json'
        self.mission_file = plan.run_dir / 'mission.json'
        self.t = 0.0
        self.restarts: dict[str, int] = {}
        self.stopped: set[str] = set()
        self.events: list[dict[str, Any]] = []

    def sim_time(self) -> float:
        """The simulated time the mission node last reported (the previous one if unreadable)."""
        try:
            self.t = float(json.loads(self.progress_file.read_text(encoding='utf-8')).get('t', self.t))
        except (OSError, ValueError, AttributeError):
            pass
        return self.t

    def signal(self, children: list[Child], wall: float, events: Callable[[str], None]) -> None:
        """Send the signals due now."""
        if not self.faults or all(self.state.over):
            return
        actions, self.state = process_actions(self.faults, self.state, self.sim_time(), wall, self.rate)
        for a in actions:
            f = self.faults[a.fault]
            for ch in [ch for ch in children if ch.name == a.node]:
                signal_child(ch, _SIGNALS[a.action])
            if a.action == 'stop':
                self.stopped.add(a.node)
            else:
                self.stopped.discard(a.node)
            events(f'fault {f.node}:{f.kind}: {_SIGNALS[a.action].name} to {a.node} at t={self.t:g} s')
            self.events.append({'event': a.action, 'node': a.node, 't': self.t, 'wall': wall})

    def cause(self, child: Child) -> str:
        """'' or, for a child a fault killed, the start of the run's message saying so."""
        kills = [e for e in self.events if e['event'] == 'kill' and e['node'] == child.name]
        if not kills:
            return ''
        return f"{child.name} killed by the fault {child.name}:kill (SIGKILL at t={kills[-1]['t']:g} s); "

    def may_restart(self, child: Child) -> bool:
        return (child.name in self.restartable and not self.mission_file.exists()
                and self.restarts.get(child.name, 0) < MAX_RESTARTS)

    def restart(self, old: Child, new: Child, wall: float, events: Callable[[str], None]) -> Child:
        """Record that ``old`` exited and ``new`` (its spec started again) took its place."""
        self.restarts[old.name] = self.restarts.get(old.name, 0) + 1
        code = old.returncode()
        old.log.close()
        events(f'restarted {old.name} (exit code {code}) as pid {new.popen.pid} at t={self.sim_time():g} s')
        self.events.append({'event': 'restart', 'node': old.name, 't': self.t, 'wall': wall, 'code': code})
        return new

    def resume(self, children: list[Child], events: Callable[[str], None]) -> None:
        """SIGCONT to every child a fault left stopped."""
        for ch in [ch for ch in children if ch.name in self.stopped]:
            signal_child(ch, signal.SIGCONT)
            events(f'SIGCONT to {ch.name} (stopped by a fault) before stopping the run')
        self.stopped.clear()


def root_cause(children: Sequence[Child], failed: Child) -> str:
    """What went silent first, as the start of a failed run's message ('' when unknown): a
    child that is stopped (SIGSTOP), else the process that publishes the topic named by the
    failed child's last error (remus_msgs_py.contract), when it is another child of the run."""
    stopped = [ch.name for ch in children if ch is not failed and is_stopped(ch)]
    if stopped:
        return f"the {', '.join(stopped)} went silent first (stopped: SIGSTOP); "
    error = last_error(failed)
    if not error:
        return ''
    from remus_msgs_py import contract as c
    names = {ch.name for ch in children}
    for topic in sorted(c.TOPICS, key=lambda tp: -len(tp.name)):
        if not re.search(re.escape(topic.name) + r'(?![\w/])', error):
            continue
        source = topic.publisher.removeprefix('remus-')
        if source in names and source != failed.name:
            return f'the {source} went silent first (nothing on {topic.name}); '
        return ''
    return ''


def stop_failure(child: Child) -> str:
    """Why a child's exit at the end of a run is a failure."""
    if child.hung:
        return (f'{child.name} did not stop on SIGINT or SIGTERM (exit code {child.returncode()}; '
                f'a remus-sim process writes its threads\' stacks at the end of {child.log_path.name})')
    return f'{child.name} exited with code {child.returncode()} when stopped'


def summarize_run(s: Scenario, run_dir: Path, outcome: dict[str, Any]) -> RunMetrics | RunMetrics3D:
    """The run's metrics from the mission node's trajectory, as ``remus-sim local`` computes them
    (a 3-D scenario's: :func:`~remus_mission.results.summarize_columns3d`)."""
    cols = read_csv(run_dir / 'trajectory.csv')
    reached = [(int(j), float(t)) for j, t in outcome['reached']]
    if s.vertical:
        return summarize_columns3d(s, cols, reached, bool(outcome['completed']))
    return summarize_columns(s, cols, reached, bool(outcome['completed']))


def failure_report(result: RunResult, run_dir: Path, lines: int = 20) -> str:
    """The failure line and the tail of the failed process's log."""
    out = [f'run failed: {result.message}']
    if result.failed and (run_dir / f'{result.failed}.log').exists():
        out.append(f'--- last lines of {run_dir / (result.failed + ".log")} ---')
        out.append(tail(run_dir / f'{result.failed}.log', lines))
    return '\n'.join(out)


__all__ += ['MAX_RESTARTS', 'Faulting', 'root_cause']
__all__ += ['PIN_AFTER', 'PREFIXABLE', 'Spawn', 'cpus_for', 'failure_report', 'forked_mains', 'lagging',
            'launch_specs', 'parse_prefixes', 'participants', 'pin_when_up', 'preload_main', 'stop_failure']

