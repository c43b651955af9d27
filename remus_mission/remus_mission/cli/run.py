"""``remus-sim run``: run a scenario through the ROS 2 node suite, one OS process per node.

Starts remus-mission, remus-autopilot, remus-sonar and remus-dynamics (``--no-<node>`` leaves
one out so you can start your own), on a domain id of its own with localhost-only discovery,
waits for the mission to end, stops everything, and prints the same summary as ``remus-sim
local`` (the same JSON with ``--json``). Everything goes into the run folder. Each node is forked
from this command, which imports the nodes once (``--spawn fork``, the default: a run starts
about a second sooner); ``--spawn exec`` starts each node's console script as an interpreter of
its own. Either way each node is its own process, session and log (docs/performance.md).
``--restart NODE`` (realtime) starts a node again, with the same parameters, when it exits
before the mission ends (a ``NODE:kill=T`` fault, or a crash); the summary's ``run.events``
lists the process faults and restarts.
``--prefix NODE:CMD`` starts one process as ``CMD <its command>`` (as ros2 launch's ``prefix``),
e.g. in another network namespace; with ``--discovery-range subnet`` the nodes find each other
across hosts (docs/two-hosts.md).

Exit codes: 0 mission completed without collision; 1 mission not completed (also aborted, e.g.
by the dynamics' command watchdog in realtime: the summary's ``outcome`` says why) or collision;
3 a process failed (the tail of its log is printed); 130 interrupted; 2 bad input.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import math
import os
import shlex
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..faults import PROCESS_TARGETS
from ..launch.node_params import NODE_NAMES, node_args
from ..metrics3d import RunMetrics3D
from ..results import degraded_json, format_summary, format_summary3d, json_ready
from ..scenario import Scenario
from .common import (add_fault_arguments, add_scenario_arguments, apply_fault_args, check_writable,
                     scenario_from_args)
from .errors import UsageError

if TYPE_CHECKING:
    from ..launch.procs import ProcessSpec

__all__ = ['HELP', 'add_arguments', 'main', 'recorder_processes']

HELP = 'run a scenario through the ROS 2 nodes (one process each) and print its summary'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario_arguments(parser, mode_flag='--scenario-mode')
    add_fault_arguments(parser)
    parser.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep',
                        help='lockstep: deterministic, as fast as the middleware allows (default); '
                             'realtime: paced by the wall clock')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='realtime rate factor, 1.0 = real time (default 1.0)')
    parser.add_argument('--domain-id', type=int, default=None, metavar='N',
                        help='ROS domain id (default: a free one, held for the run)')
    parser.add_argument('--json', action='store_true', help='print the summary as one JSON object')
    parser.add_argument('--run-dir', type=Path, default=None, metavar='DIR',
                        help='run folder (default: runs/<timestamp>-<scenario>/)')
    parser.add_argument('--force', action='store_true', help='reuse a non-empty --run-dir')
    parser.add_argument('--timeout', type=float, default=10.0, metavar='S',
                        help='seconds a participant may stay silent before the run fails (default 10)')
    pin = parser.add_mutually_exclusive_group()
    pin.add_argument('--cpu', type=int, action='append', default=None, metavar='N',
                     help='pin every node to CPU N (repeatable); a lagging participant (the recorder '
                          'in lockstep) goes to the other CPUs, if any. Default in lockstep: the '
                          'least busy CPU no other remus-sim run holds; in realtime: no pinning')
    pin.add_argument('--no-pin', action='store_true',
                     help='do not pin the nodes to a CPU (lockstep pins them by default)')
    parser.add_argument('--clock-period', type=float, default=None, metavar='S',
                        help='simulated seconds between /clock messages, 0 = every step (default: '
                             '1 in lockstep, where every node answers stamped states, 0 in realtime)')
    parser.add_argument('--spawn', choices=('fork', 'exec'), default='fork',
                        help='fork: import the nodes once in this process and fork one child per '
                             'node (default; each still its own process, session and log); exec: '
                             'start each node\'s console script as its own interpreter, as before '
                             '(docs/performance.md)')
    parser.add_argument('--prefix', action='append', default=[], metavar='NODE:CMD',
                        help='start NODE (a node, recorder or foxglove) as CMD followed by its usual '
                             'command, exec\'d, never forked (repeatable), e.g. '
                             '"sonar:ip netns exec host_b" or "recorder:nice -n 10"')
    parser.add_argument('--discovery-range', choices=('localhost', 'subnet'), default='localhost',
                        help='ROS_AUTOMATIC_DISCOVERY_RANGE of every node: localhost (default: runs '
                             'never see another host) or subnet, for nodes on other hosts; '
                             'ROS_STATIC_PEERS and FASTDDS_BUILTIN_TRANSPORTS are passed on '
                             '(docs/two-hosts.md)')
    parser.add_argument('--restart', action='append', default=[], metavar='NODE',
                        choices=PROCESS_TARGETS,
                        help='realtime: start NODE again (same parameters) when it exits before the '
                             'mission ends, e.g. after --fault autopilot:kill=100 (repeatable; at '
                             'most 3 times each; docs/faults.md)')
    parser.add_argument('--wall-limit', type=float, default=None, metavar='S',
                        help='fail the run after S wall-clock seconds')
    parser.add_argument('--remap', action='append', default=[], metavar='NODE:FROM:=TO',
                        help='remap a topic of one node, e.g. autopilot:/remus/sonar/points:=/driver/points')
    parser.add_argument('--param', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='set one ROS parameter of one node, e.g. autopilot:contacts_input:=scan')
    for name in NODE_NAMES:
        parser.add_argument(f'--no-{name}', dest=f'no_{name}', action='store_true',
                            help=f'do not start remus-{name} (start your own in its place)')
    parser.add_argument('--foxglove', type=int, nargs='?', const=8765, default=None, metavar='PORT',
                        help='serve the run live over the Foxglove WebSocket protocol on PORT '
                             '(default 8765): every contract topic and /tf (remus-foxglove; needs '
                             'foxglove-sdk, the remus_mission[foxglove] extra)')
    parser.add_argument('--sonar-image', nargs='?', const='blobs', default=None, metavar='MODE',
                        choices=('blobs', 'returns'),
                        help='the sonar publishes each ping as a polar image (/remus/sonar/image) '
                             'instead of contacts, and remus-sonar-detector makes the contacts from '
                             'it: MODE blobs (default) one per blob, as from a real driver\'s image; '
                             'returns every return back, the ideal path (docs/sonar-image.md)')
    group = parser.add_mutually_exclusive_group()
    group.add_argument('--record', type=Path, default=None, metavar='BAG.mcap',
                       help='record the run to this MCAP bag (default: <run folder>/run.mcap)')
    group.add_argument('--no-record', dest='no_record', action='store_true',
                       help='do not record the run')


def _progress_printer(stream: Any, run_dir: Path) -> Any:
    """The live progress line: simulated time, real-time factor, waypoint, nearest contact and,
    in realtime, the timing health so far (the dynamics' ``realtime.json``, about once a second)."""
    def show(p: dict[str, Any], wall: float) -> None:
        t = float(p.get('t', 0.0))
        rtf = t / wall if wall > 0 else 0.0
        near = p.get('nearest_contact')
        near_s = f'{near:.1f} m' if isinstance(near, (int, float)) and math.isfinite(near) else '-'
        stream.write(f"\r  t={t:8.2f} s  {rtf:6.1f}x real time  waypoint {int(p.get('waypoint', 0)) + 1} "
                     f"of {p.get('waypoints', '?')}  nearest contact {near_s}{health_line(run_dir)}   ")
        stream.flush()
    return show


def health_line(run_dir: Path) -> str:
    """``  lateness p99 X ms, H held, L late`` from the run's ``realtime.json``; '' without one."""
    try:
        h = json.loads((run_dir / 'realtime.json').read_text(encoding='utf-8'))
        p99 = h['lateness_ms']['p99']
        return (f"  lateness p99 {p99 or 0.0:.1f} ms, {int(h['held_steps'])} held, "
                f"{int(h['late_steps'])} late")
    except (OSError, ValueError, KeyError, TypeError):
        return ''


def main(args: argparse.Namespace) -> int:
    # the launcher is imported here, not for the parser: `remus-sim local` stays quick to start
    from ..launch.domain import acquire_domain
    from ..launch.orchestrate import RunPlan, execute, failure_report, summarize_run
    from ..launch.runfolder import make_run_dir
    # A shell starts a background job with SIGINT ignored, and an ignored signal stays ignored
    # through exec: the nodes would then not stop on the SIGINT this launcher ends them with (a
    # handled signal is reset on exec), and every stop would wait out the SIGTERM deadline.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    scenario = apply_fault_args(scenario_from_args(args), args)
    if args.rate <= 0.0:
        raise UsageError(f'--rate must be > 0, got {args.rate}')
    if args.timeout <= 0.0:
        raise UsageError(f'--timeout must be > 0 s, got {args.timeout}')
    if args.clock_period is not None and not args.clock_period >= 0.0:
        raise UsageError(f'--clock-period must be >= 0 s, got {args.clock_period}')
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        raise UsageError(f'--domain-id must be in 0..232, got {args.domain_id}')
    prefix = _prefixes(args)
    if args.restart and args.mode != 'realtime':
        raise UsageError(f'--restart {args.restart[0]}: only in realtime (--mode realtime); a '
                         'lockstep run cannot go on without a node of its ring')
    with contextlib.ExitStack() as claims:  # the CPU and domain claims, released however this ends
        cpus = _pinning(args, claims)  # (a bad --cpu fails before the run folder is made)
        try:
            run_dir = make_run_dir(scenario.name, args.run_dir, force=args.force)
        except FileExistsError as exc:
            raise UsageError(str(exc)) from None
        try:
            lock = acquire_domain(args.domain_id)
        except RuntimeError as exc:
            raise UsageError(str(exc)) from None
        claims.callback(lock.release)
        if args.mode == 'lockstep' and args.rate != 1.0:
            print(f'remus-sim run: warning: --rate {args.rate:g} only paces realtime runs; lockstep '
                  'runs as fast as the nodes answer (add --mode realtime)', file=sys.stderr)
        nodes = tuple(n for n in NODE_NAMES if not getattr(args, f'no_{n}'))
        detector = detector_processes(args, run_dir, scenario)  # --sonar-image: refused first too
        viewer = foxglove_processes(args)  # refused before the recorder touches an old bag
        extra = recorder_processes(args, run_dir, scenario) + viewer + detector
        plan = RunPlan(scenario=scenario, run_dir=run_dir, domain_id=lock.domain_id, mode=args.mode,
                       rate=args.rate, nodes=nodes, extra=tuple(extra), timeout=args.timeout,
                       cpus=cpus, wall_limit=args.wall_limit,
                       node_args=_node_args(args), clock_period=args.clock_period,
                       spawn=args.spawn, prefix=prefix, restart=tuple(args.restart),
                       discovery_range='SUBNET' if args.discovery_range == 'subnet' else 'LOCALHOST')
        tty = sys.stderr.isatty()
        if not args.json:
            print(f'run folder {run_dir} (ROS domain {lock.domain_id}, {args.mode}'
                  + (f' at {args.rate}x' if args.mode == 'realtime' else '')
                  + (f", nodes on CPU {','.join(map(str, cpus))}" if cpus else '') + ')', file=sys.stderr)
        if 'mission' not in nodes:
            print('no mission node: the run ends with Ctrl-C or when a node exits', file=sys.stderr)
        result = execute(plan, progress=_progress_printer(sys.stderr, plan.run_dir) if tty else None)
    if tty:
        sys.stderr.write('\r' + ' ' * 78 + '\r')
    run_info = {'run_dir': str(run_dir), 'domain_id': lock.domain_id, 'mode': args.mode,
                'rate': args.rate, 'cpus': list(cpus) if cpus else None, 'wall': result.wall,
                'discovery_range': args.discovery_range, 'prefix': {k: shlex.join(v) for k, v in prefix.items()},
                'exit_codes': result.exit_codes,
                'failed': result.failed, 'message': result.message, 'warnings': list(result.warnings),
                **({'events': list(result.events)} if result.events else {})}
    for warning in result.warnings:
        print(f'remus-sim run: warning: {warning}', file=sys.stderr)
    if result.interrupted or not result.ok or result.outcome is None:
        _write_summary(run_dir, {'run': run_info})
        if args.json:  # a script reads the same document as summary.json, failed or not
            print(json.dumps(json_ready({'run': run_info})))
        if result.interrupted:
            print('remus-sim run: interrupted; every node stopped', file=sys.stderr)
            return 130
        print(failure_report(result, run_dir), file=sys.stderr)
        return 3
    metrics = summarize_run(scenario, run_dir, result.outcome)
    doc = {'scenario': scenario.name, 'mode': scenario.mode,
           **({'vertical': True} if scenario.vertical else {}), **metrics.as_json()}
    doc.update(degraded_json(scenario, result.outcome.get('degraded', [])))
    states = int(result.outcome.get('states', 0))
    run_info['steps_per_s'] = states / result.wall if result.wall > 0 else None
    health = _realtime_health(run_dir)  # realtime runs only: how well the loop kept up (issue 13)
    if health is not None:
        doc['realtime'] = health
    outcome = _aborted(args.mode, result.outcome)
    doc.update(outcome)
    _write_summary(run_dir, {**doc, 'run': run_info})
    if args.json:
        print(json.dumps(json_ready(doc)))
    else:
        print(format_summary3d(scenario, metrics) if isinstance(metrics, RunMetrics3D)
              else format_summary(scenario, metrics))
        if health is not None:
            from .metrics import format_realtime
            print(format_realtime(health))
        if outcome:
            print(f"mission aborted: {outcome['outcome']['reason']}")
        print(f'{states} states in {result.wall:.1f} s wall; run folder {run_dir}', file=sys.stderr)
    planar = metrics.planar if isinstance(metrics, RunMetrics3D) else metrics
    return 0 if planar.completed and not planar.collision else 1


def _pinning(args: argparse.Namespace, claims: contextlib.ExitStack) -> tuple[int, ...] | None:
    """The nodes' CPUs (:func:`..launch.cpu.pin_nodes`); their claims go on ``claims``."""
    from ..launch.cpu import pin_nodes
    try:
        pinning = pin_nodes(args.cpu, pin=not args.no_pin, lockstep=args.mode == 'lockstep')
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    for held in pinning.claims:
        claims.callback(held.release)
    if pinning.shared:
        print(f'remus-sim run: CPU {", ".join(map(str, pinning.shared))} is also in use by another '
              'remus-sim run', file=sys.stderr)
    return pinning.cpus


def _node_args(args: argparse.Namespace) -> dict[str, tuple[str, ...]]:
    """``--remap`` / ``--param`` as extra ``--ros-args`` per node (:func:`..launch.node_params.node_args`)."""
    try:
        out = node_args(args.remap, args.param)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if getattr(args, 'sonar_image', None):  # the image only; a --param sonar:... still overrides
        from ..launch.detector_spec import SONAR_IMAGE_ARGS
        out['sonar'] = (*SONAR_IMAGE_ARGS, *out.get('sonar', ()))
    return out


def _prefixes(args: argparse.Namespace) -> dict[str, tuple[str, ...]]:
    """``--prefix`` by process name (:func:`..launch.orchestrate.parse_prefixes`), checked against
    the processes this run starts."""
    from ..launch.orchestrate import parse_prefixes
    started = [n for n in NODE_NAMES if not getattr(args, f'no_{n}')]
    started += [] if args.no_record else ['recorder']
    started += [] if args.foxglove is None else ['foxglove']
    try:
        return parse_prefixes(args.prefix, started)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def recorder_processes(args: argparse.Namespace, run_dir: Path, scenario: Scenario) -> list[ProcessSpec]:
    """The recorder process of this run (none with ``--no-record``), into ``--record BAG`` or
    ``<run folder>/run.mcap`` (:func:`..launch.recorder_spec.recorder_process`)."""
    from ..launch.recorder_spec import recorder_process, recorder_remaps
    remaps = recorder_remaps(_node_args(args))  # a bad --remap fails first, as without recording
    if args.no_record:
        return []
    bag = args.record if args.record is not None else run_dir / 'run.mcap'
    if args.record is not None:
        if Path(bag).is_dir():
            raise UsageError(f'--record {bag}: is a directory; name the .mcap file to write')
        check_writable(bag, args.force)
    if Path(bag).exists():  # only with --force (checked above, or the run folder's --force)
        Path(bag).unlink()
    spec = recorder_process(scenario, run_dir, bag, mode=args.mode, clock_period=args.clock_period,
                            timeout=float(args.timeout), own_autopilot=not args.no_autopilot,
                            remaps=remaps, image=bool(getattr(args, 'sonar_image', None)),
                            absent=[f'remus-{n}' for n in NODE_NAMES if getattr(args, f'no_{n}')])
    print(f'recording to {bag}', file=sys.stderr)
    return [spec]


def detector_processes(args: argparse.Namespace, run_dir: Path, scenario: Scenario) -> list[ProcessSpec]:
    """remus-sonar-detector of ``--sonar-image MODE`` (none without it;
    :func:`..launch.detector_spec.detector_process`)."""
    if not getattr(args, 'sonar_image', None):
        return []
    from ..launch.detector_spec import detector_process
    try:
        return [detector_process(scenario, run_dir, clustering=args.sonar_image,
                                 skip_unsubscribed=args.no_record)]
    except ValueError as exc:
        raise UsageError(f'--sonar-image: {exc}') from None


def foxglove_processes(args: argparse.Namespace) -> list[ProcessSpec]:
    """The Foxglove bridge of ``--foxglove PORT`` (none without it). Not required: the run goes
    on if a viewer's bridge ends. In realtime it is present for the dynamics (the first state
    waits for its subscriptions); in lockstep it is no participant, so it never holds a step,
    and a bridge that matches late misses the run's first steps (docs/foxglove.md)."""
    from ..launch.orchestrate import console_command
    from ..launch.procs import ProcessSpec
    if args.foxglove is None:
        return []
    if not 0 <= args.foxglove <= 65535:
        raise UsageError(f'--foxglove {args.foxglove}: expected a TCP port (0-65535)')
    if importlib.util.find_spec('foxglove') is None:
        raise UsageError('--foxglove needs the foxglove-sdk package: pip install foxglove-sdk '
                         '(or the remus_mission[foxglove] extra)')
    present = args.mode == 'realtime'
    argv = (console_command('remus-foxglove'), '--ros-args', '-p', f'port:={args.foxglove}',
            '-p', f'presence:={str(present).lower()}')
    return [ProcessSpec('foxglove', argv, participant='foxglove' if present else None,
                        required=False, observer=True)]


def _realtime_health(run_dir: Path) -> dict[str, Any] | None:
    """The dynamics' ``realtime.json`` of a realtime run (remus_dynamics.health), else None."""
    path = run_dir / 'realtime.json'
    if not path.exists():
        return None
    try:
        return dict(json.loads(path.read_text(encoding='utf-8')))
    except (OSError, ValueError) as exc:
        print(f'remus-sim run: warning: {path}: unreadable ({exc}); no realtime figures', file=sys.stderr)
        return None


def _aborted(mode: str, mission: dict[str, Any]) -> dict[str, Any]:
    """A realtime run's ``outcome`` when its mission was aborted (mission.json's state and
    reason, e.g. the command watchdog's); nothing otherwise, so a lockstep summary stays
    ``remus-sim local``'s."""
    if mode != 'realtime' or mission.get('state') != 'aborted':
        return {}
    return {'outcome': {'state': 'aborted', 'reason': str(mission.get('reason', ''))}}


def _write_summary(run_dir: Path, doc: dict[str, Any]) -> None:
    tmp = run_dir / 'summary.json.tmp'
    tmp.write_text(json.dumps(json_ready(doc), indent=2), encoding='utf-8')
    os.replace(tmp, run_dir / 'summary.json')
