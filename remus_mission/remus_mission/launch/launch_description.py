"""The node table of ``ros2 launch remus_mission sim.launch.py``, made by ``remus-sim run``'s own
functions, so the launch file and the launcher cannot drift.

:func:`launch_plan` builds the same :class:`~.orchestrate.RunPlan` as ``remus-sim run`` for the
same inputs and calls :func:`~.orchestrate.node_specs` and
:func:`~.recorder_spec.recorder_process`, which write the resolved scenario and every params file
into the run folder exactly as the run does; each resulting :class:`~.procs.ProcessSpec` becomes
a :class:`LaunchEntry` (package, executable, the ``--ros-args`` tail verbatim, env, lockstep
participant). The launch file turns the entries into ``launch_ros`` nodes; nothing here imports
launch or rclpy. ``python -m remus_mission.launch.launch_description --wait RUN_DIR`` is the
launch's mission watcher (:func:`wait_for_mission`): it writes ``summary.json`` once the mission
node has written ``mission.json``, and its exit ends the launch.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterator, Mapping, Sequence

from ..metrics3d import RunMetrics3D
from ..results import format_summary, format_summary3d, json_ready
from ..scenario import Scenario, find_scenario, load_scenario
from .domain import DomainLock, acquire_domain
from .node_params import NODE_NAMES
from .orchestrate import Mode, RunPlan, node_specs, participants, summarize_run
from .procs import ProcessSpec, child_env
from .recorder_spec import recorder_process, recorder_remaps
from .runfolder import make_run_dir

__all__ = ['ARGUMENTS', 'LaunchArgument', 'LaunchArgumentError', 'LaunchEntry', 'LaunchInputs',
           'LaunchPlan', 'PACKAGE_OF', 'entry_of', 'inputs_from_arguments', 'launch_plan', 'main',
           'prepare', 'wait_for_mission']

PACKAGE_OF: dict[str, str] = {
    'remus-dynamics': 'remus_dynamics', 'remus-sonar': 'remus_sonar', 'remus-sonar-detector': 'remus_sonar',
    'remus-autopilot': 'remus_autopilot', 'remus-mission': 'remus_mission',
    'remus-recorder': 'remus_mission', 'remus-foxglove': 'remus_mission', 'remus-sim': 'remus_mission'}
"""The ament package of each console script (the setup.py entry points; tested against them)."""


@dataclass(frozen=True)
class LaunchArgument:
    """One ``name:=value`` argument of sim.launch.py and the ``remus-sim run`` option it mirrors."""

    name: str
    default: str
    description: str


ARGUMENTS: tuple[LaunchArgument, ...] = (
    LaunchArgument('scenario', 'appendix_a', 'built-in scenario name or YAML file (run SCENARIO)'),
    LaunchArgument('scenario_mode', '', "thesis | corrected; empty: the scenario's own (run --scenario-mode)"),
    LaunchArgument('mode', 'lockstep', 'lockstep | realtime (run --mode)'),
    LaunchArgument('rate', '1.0', 'realtime rate factor (run --rate)'),
    LaunchArgument('timeout', '10.0', 'seconds a participant may stay silent (run --timeout)'),
    LaunchArgument('clock_period', '', 'simulated s between /clock messages; empty: the mode\'s default '
                                       '(run --clock-period)'),
    LaunchArgument('record', 'true', 'record the run to <run_dir>/run.mcap (false: run --no-record)'),
    *(LaunchArgument(n, 'true', f'start remus-{n} (false: run --no-{n})') for n in NODE_NAMES),
    LaunchArgument('domain_id', '', 'ROS domain id; empty: a free one, held for the launch (run --domain-id)'),
    LaunchArgument('run_dir', '', 'run folder; empty: runs/<time>-<scenario>/ (run --run-dir)'),
    LaunchArgument('force', 'false', 'reuse a non-empty run_dir (run --force)'),
)
"""Every launch argument, in the order ``ros2 launch --show-args`` lists them."""


class LaunchArgumentError(ValueError):
    """A launch argument's value is not what it must be; the message names the argument."""


@dataclass(frozen=True)
class LaunchEntry:
    """One process of the launch: the console script ``executable`` of ament ``package``, started
    with ``--ros-args`` and then ``ros_arguments`` (the launcher's argv after ``--ros-args``,
    verbatim: params files, then ``-p`` and ``-r`` rules, in that order, so later ones win as
    they do in the run), with ``env`` on top of the plan's. ``name`` is the launcher's name of it
    (log ``<name>.log`` in the run). ``participant``, ``required``, ``stop_first``: as in
    :class:`~.procs.ProcessSpec`."""

    name: str
    package: str
    executable: str
    ros_arguments: tuple[str, ...]
    env: Mapping[str, str] = field(default_factory=dict)
    participant: str | None = None
    required: bool = True
    stop_first: bool = False

    def _pairs(self, flag: str) -> list[str]:
        args = self.ros_arguments
        return [args[i + 1] for i in range(len(args) - 1) if args[i] == flag]

    @property
    def params_files(self) -> tuple[str, ...]:
        return tuple(self._pairs('--params-file'))

    @property
    def remaps(self) -> tuple[tuple[str, str], ...]:
        """``-r FROM:=TO`` rules as (FROM, TO)."""
        return tuple((a, b) for a, _, b in (r.partition(':=') for r in self._pairs('-r')))

    @property
    def parameters(self) -> tuple[tuple[str, str], ...]:
        """``-p NAME:=VALUE`` settings as (NAME, VALUE)."""
        return tuple((a, b) for a, _, b in (r.partition(':=') for r in self._pairs('-p')))


@dataclass(frozen=True)
class LaunchPlan:
    """What the launch starts, in start order (the dynamics, which owns time, last, as in the run).
    ``env`` is every process's environment (:func:`~.procs.child_env`: the launch's own plus the
    run's domain id and localhost-only discovery); ``participants`` the lockstep ack names the
    dynamics waits for."""

    scenario: Scenario
    run_dir: Path
    domain_id: int
    mode: Mode
    entries: tuple[LaunchEntry, ...]
    env: Mapping[str, str]
    participants: tuple[str, ...]
    bag: Path | None

    def entry(self, name: str) -> LaunchEntry:
        (found,) = [e for e in self.entries if e.name == name]
        return found

    def watcher_argv(self) -> tuple[str, ...]:
        """The mission watcher's command (:func:`main`), or () when no mission node is started
        (the launch then ends with Ctrl-C or a node's exit, as the run does)."""
        if 'mission' not in {e.name for e in self.entries}:
            return ()
        return (sys.executable, '-m', 'remus_mission.launch.launch_description', '--wait', str(self.run_dir),
                '--domain-id', str(self.domain_id), '--mode', self.mode)


def entry_of(spec: ProcessSpec) -> LaunchEntry:
    """The launch entry of one of the launcher's process specs (a suite console script started
    as ``<script> --ros-args ...``); ValueError for any other command."""
    exe = Path(spec.argv[0]).name
    if exe not in PACKAGE_OF or spec.argv[1:2] != ('--ros-args',):
        raise ValueError(f'{spec.name}: {" ".join(spec.argv[:2])!r} is no remus-sim node started with --ros-args')
    return LaunchEntry(spec.name, PACKAGE_OF[exe], exe, tuple(spec.argv[2:]), dict(spec.env),
                       spec.participant, spec.required, spec.stop_first)


def launch_plan(scenario: Scenario, run_dir: Path, *, domain_id: int, mode: Mode = 'lockstep',
                record: bool = True, nodes: Sequence[str] = NODE_NAMES, rate: float = 1.0,
                timeout: float = 10.0, clock_period: float | None = None,
                node_args: Mapping[str, tuple[str, ...]] | None = None,
                base_env: Mapping[str, str] | None = None) -> LaunchPlan:
    """Write the run folder's scenario and params files as ``remus-sim run`` does for the same
    options (``record`` False: ``--no-record``; ``nodes``: those without ``--no-<node>``;
    ``node_args``: ``--remap`` / ``--param``) and return what to launch. ``run_dir`` must exist."""
    node_args = dict(node_args or {})
    nodes = tuple(n for n in NODE_NAMES if n in nodes)
    bag = (run_dir / 'run.mcap') if record else None
    with _ament_scripts_on_path():
        extra = (recorder_process(scenario, run_dir, bag, mode=mode, clock_period=clock_period,
                                  timeout=timeout, own_autopilot='autopilot' in nodes,
                                  remaps=recorder_remaps(node_args),
                                  absent=[f'remus-{n}' for n in NODE_NAMES if n not in nodes]),
                 ) if bag is not None else ()
        plan = RunPlan(scenario=scenario, run_dir=run_dir, domain_id=domain_id, mode=mode, rate=rate,
                       nodes=nodes, extra=extra, timeout=timeout, node_args=node_args,
                       clock_period=clock_period)
        specs = node_specs(plan)
    ordered = [*[s for s in specs if s.name != 'dynamics'], *extra,  # orchestrate.execute's order
               *[s for s in specs if s.name == 'dynamics']]
    acks = tuple(participants(plan))  # the mission node is one by name, not by its spec
    entries = tuple(replace(e, participant=e.name) if e.participant is None and e.name in acks else e
                    for e in map(entry_of, ordered))
    return LaunchPlan(scenario, run_dir, domain_id, mode, entries, child_env(domain_id, base_env), acks, bag)


@contextlib.contextmanager
def _ament_scripts_on_path() -> Iterator[None]:
    """The suite's ``lib/<package>`` folders of every ``AMENT_PREFIX_PATH`` prefix appended to
    PATH for the block: under ``ros2 launch`` from a colcon install the console scripts are there,
    neither next to the interpreter nor on PATH, where :func:`~.orchestrate.console_command`
    looks. Only this process's PATH, restored after."""
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    extra = [str(d) for p in prefixes for pkg in sorted(set(PACKAGE_OF.values()))
             for d in [Path(p) / 'lib' / pkg] if d.is_dir()]
    before = os.environ.get('PATH')
    if extra:
        os.environ['PATH'] = os.pathsep.join([*([before] if before else []), *extra])
    try:
        yield
    finally:
        if extra:
            if before is None:
                os.environ.pop('PATH', None)
            else:
                os.environ['PATH'] = before


@dataclass(frozen=True)
class LaunchInputs:
    """The launch arguments, parsed (:func:`inputs_from_arguments`)."""

    scenario: str = 'appendix_a'
    scenario_mode: str | None = None
    mode: Mode = 'lockstep'
    rate: float = 1.0
    timeout: float = 10.0
    clock_period: float | None = None
    record: bool = True
    nodes: tuple[str, ...] = NODE_NAMES
    domain_id: int | None = None
    run_dir: Path | None = None
    force: bool = False


def _flag(values: Mapping[str, str], name: str) -> bool:
    raw = values.get(name, next(a.default for a in ARGUMENTS if a.name == name)).strip().lower()
    if raw not in ('true', 'false'):
        raise LaunchArgumentError(f'{name}:={raw}: expected true or false')
    return raw == 'true'


def _number(values: Mapping[str, str], name: str, *, low: float, strict: bool) -> float | None:
    raw = values.get(name, next(a.default for a in ARGUMENTS if a.name == name)).strip()
    if raw == '':
        return None
    try:
        value = float(raw)
    except ValueError:
        raise LaunchArgumentError(f'{name}:={raw}: expected a number') from None
    if not (value > low if strict else value >= low):
        raise LaunchArgumentError(f'{name}:={raw}: must be {">" if strict else ">="} {low:g}')
    return value


def inputs_from_arguments(values: Mapping[str, str]) -> LaunchInputs:
    """Parse the launch arguments (strings, as ``LaunchConfiguration`` gives them; a missing one
    takes its :data:`ARGUMENTS` default) with ``remus-sim run``'s checks; LaunchArgumentError
    naming the argument."""
    unknown = sorted(set(values) - {a.name for a in ARGUMENTS})
    if unknown:
        raise LaunchArgumentError(f'unknown launch argument {unknown[0]!r} '
                                  f'(known: {", ".join(a.name for a in ARGUMENTS)})')
    mode = values.get('mode', 'lockstep')
    if mode not in ('lockstep', 'realtime'):
        raise LaunchArgumentError(f'mode:={mode}: expected lockstep or realtime')
    scenario_mode = values.get('scenario_mode', '') or None
    if scenario_mode not in (None, 'thesis', 'corrected'):
        raise LaunchArgumentError(f'scenario_mode:={scenario_mode}: expected thesis or corrected')
    domain = values.get('domain_id', '').strip()
    if domain and not (domain.isdigit() and 0 <= int(domain) <= 232):
        raise LaunchArgumentError(f'domain_id:={domain}: expected an integer in 0..232')
    rate = _number(values, 'rate', low=0.0, strict=True)
    timeout = _number(values, 'timeout', low=0.0, strict=True)
    run_dir = values.get('run_dir', '').strip()
    return LaunchInputs(
        scenario=values.get('scenario', 'appendix_a') or 'appendix_a', scenario_mode=scenario_mode,
        mode='realtime' if mode == 'realtime' else 'lockstep',
        rate=1.0 if rate is None else rate, timeout=10.0 if timeout is None else timeout,
        clock_period=_number(values, 'clock_period', low=0.0, strict=False),
        record=_flag(values, 'record'), nodes=tuple(n for n in NODE_NAMES if _flag(values, n)),
        domain_id=int(domain) if domain else None, run_dir=Path(run_dir) if run_dir else None,
        force=_flag(values, 'force'))


def prepare(inputs: LaunchInputs, *, root: Path = Path('runs'),
            base_env: Mapping[str, str] | None = None) -> tuple[LaunchPlan, DomainLock]:
    """Load the scenario, make the run folder (:func:`~.runfolder.make_run_dir`), hold a domain
    id (:func:`~.domain.acquire_domain`: release it when the launch ends) and write the plan.
    Raises ConfigError (scenario), FileExistsError (run folder) or RuntimeError (domain id)."""
    scenario = load_scenario(find_scenario(inputs.scenario),
                             {'mode': inputs.scenario_mode} if inputs.scenario_mode else None)
    run_dir = make_run_dir(scenario.name, inputs.run_dir, root=root, force=inputs.force)
    lock = acquire_domain(inputs.domain_id)
    try:
        if inputs.record:
            (run_dir / 'run.mcap').unlink(missing_ok=True)  # a reused folder (force): as run does
        plan = launch_plan(scenario, run_dir, domain_id=lock.domain_id, mode=inputs.mode,
                           record=inputs.record, nodes=inputs.nodes, rate=inputs.rate,
                           timeout=inputs.timeout, clock_period=inputs.clock_period, base_env=base_env)
    except BaseException:
        lock.release()
        raise
    return plan, lock


def wait_for_mission(run_dir: Path, *, domain_id: int, mode: str, poll: float = 0.05) -> int:
    """Wait for the mission node's ``mission.json``, then write ``summary.json`` (the summary
    ``remus-sim run`` writes, its ``run`` block saying the launch ran it) and print the summary.
    0: mission completed without collision; 1: not completed or a collision."""
    mission = run_dir / 'mission.json'
    while not mission.exists():
        time.sleep(poll)
    outcome = json.loads(mission.read_text(encoding='utf-8'))
    scenario = load_scenario(run_dir / 'scenario.yaml')
    metrics = summarize_run(scenario, run_dir, outcome)
    run_info = {'run_dir': str(run_dir), 'domain_id': domain_id, 'mode': mode,
                'launcher': 'ros2 launch remus_mission sim.launch.py', 'states': int(outcome.get('states', 0))}
    doc = {'scenario': scenario.name, 'mode': scenario.mode,
           **({'vertical': True} if scenario.vertical else {}), **metrics.as_json(), 'run': run_info}
    tmp = run_dir / 'summary.json.tmp'
    tmp.write_text(json.dumps(json_ready(doc), indent=2), encoding='utf-8')
    os.replace(tmp, run_dir / 'summary.json')
    print(format_summary3d(scenario, metrics) if isinstance(metrics, RunMetrics3D)
          else format_summary(scenario, metrics), flush=True)
    planar = metrics.planar if isinstance(metrics, RunMetrics3D) else metrics
    return 0 if planar.completed and not planar.collision else 1


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m remus_mission.launch.launch_description --wait RUN_DIR``: the launch's watcher."""
    parser = argparse.ArgumentParser(prog='remus-launch-watcher', description=wait_for_mission.__doc__)
    parser.add_argument('--wait', type=Path, required=True, metavar='RUN_DIR')
    parser.add_argument('--domain-id', type=int, default=-1)
    parser.add_argument('--mode', default='lockstep')
    args = parser.parse_args(argv)
    try:
        return wait_for_mission(args.wait, domain_id=args.domain_id, mode=args.mode)
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
