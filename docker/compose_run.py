"""The compose suite's two helper steps, run inside the image (docker/compose.yaml).

``params``: write a run folder exactly as ``remus-sim run`` does before it starts any node (the
resolved ``scenario.yaml`` and every ``<node>.params.yaml``, the recorder's included), from the
same arguments (``SCENARIO``, ``--scenario-mode``, ``--set``, ``--mode``, ``--timeout``,
``--clock-period``, ``--no-<node>``, ``--record``), with paths as the containers see them. It
uses the launcher's own functions, so each node service, started with its
``--ros-args --params-file``, gets the parameters the launcher would give it. ``--remap`` and
``--param`` are printed as the extra ``--ros-args`` of that node's command, which is what the
launcher appends; put them in that service's ``command:``.

``wait``: wait for the mission node's ``mission.json`` in the run folder, then print the summary
``remus-sim run`` prints (``--json``: the same JSON object) and write ``summary.json``; exit 0
when the mission was completed without collision, 1 when not, 3 when the mission node reported
nothing within ``--wall-limit`` seconds. ``docker compose up --exit-code-from summary`` then
stops the other services (SIGINT, as the launcher does).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from remus_mission.cli import run as run_cli
from remus_mission.cli.common import scenario_from_args
from remus_mission.cli.errors import UsageError
from remus_mission.launch.node_params import NODE_NAMES
from remus_mission.launch.orchestrate import RunPlan, node_specs, summarize_run
from remus_mission.launch.runfolder import make_run_dir
from remus_mission.metrics3d import RunMetrics3D
from remus_mission.results import format_summary, format_summary3d, json_ready
from remus_mission.scenario import load_scenario

__all__ = ['main']


def write_params(args: argparse.Namespace) -> int:
    """The ``params`` step: the run folder as the launcher writes it, and each node's command."""
    scenario = scenario_from_args(args)
    run_dir = make_run_dir(scenario.name, args.run_dir, force=args.force)
    extra = run_cli.recorder_processes(args, run_dir, scenario)
    nodes = tuple(n for n in NODE_NAMES if not getattr(args, f'no_{n}'))
    node_args = run_cli._node_args(args)
    domain = int(os.environ.get('ROS_DOMAIN_ID', '0'))
    plan = RunPlan(scenario=scenario, run_dir=run_dir, domain_id=domain, mode=args.mode,
                   rate=args.rate, nodes=nodes, extra=tuple(extra), timeout=args.timeout,
                   node_args=node_args, clock_period=args.clock_period)
    specs = node_specs(plan)
    lines = [' '.join([Path(s.argv[0]).name, *s.argv[1:]]) for s in [*specs, *extra]]
    (run_dir / 'commands.txt').write_text('\n'.join(lines) + '\n', encoding='utf-8')
    print(f'run folder {run_dir} ({scenario.name}, {args.mode}, ROS domain {domain}); '
          'the nodes\' commands:', file=sys.stderr)
    for line in lines:
        print(f'  {line}', file=sys.stderr)
    return 0


def wait_summary(args: argparse.Namespace) -> int:
    """The ``wait`` step: the run's summary once the mission node has written its outcome."""
    run_dir: Path = args.run_dir
    mission_file = run_dir / 'mission.json'
    t0 = time.monotonic()
    while not mission_file.exists():
        if time.monotonic() - t0 > args.wall_limit:
            print(f'compose_run wait: no {mission_file} after {args.wall_limit:g} s', file=sys.stderr)
            return 3
        time.sleep(0.1)
    wall = time.monotonic() - t0
    outcome = json.loads(mission_file.read_text(encoding='utf-8'))
    scenario = load_scenario(run_dir / 'scenario.yaml')
    metrics = summarize_run(scenario, run_dir, outcome)
    doc = {'scenario': scenario.name, 'mode': scenario.mode,
           **({'vertical': True} if scenario.vertical else {}), **metrics.as_json()}
    states = int(outcome.get('states', 0))
    summary = {**doc, 'run': {'run_dir': str(run_dir), 'compose': True, 'wall': wall,
                              'steps_per_s': states / wall if wall > 0 else None}}
    (run_dir / 'summary.json').write_text(json.dumps(json_ready(summary), indent=2), encoding='utf-8')
    if args.json:
        print(json.dumps(json_ready(doc)), flush=True)
    else:
        print(format_summary3d(scenario, metrics) if isinstance(metrics, RunMetrics3D)
              else format_summary(scenario, metrics), flush=True)
    planar = metrics.planar if isinstance(metrics, RunMetrics3D) else metrics
    if args.linger > 0:  # let a lagging recorder take the last states before compose stops it
        time.sleep(args.linger)
    return 0 if planar.completed and not planar.collision else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='compose_run', description=__doc__.split('\n\n')[0])
    sub = parser.add_subparsers(dest='step', required=True)
    p = sub.add_parser('params', help='write the run folder and the params files (remus-sim run arguments)')
    run_cli.add_arguments(p)
    w = sub.add_parser('wait', help='wait for the mission to end and print its summary')
    w.add_argument('run_dir', type=Path, metavar='RUN_DIR')
    w.add_argument('--json', action='store_true', help='print the summary as one JSON object')
    w.add_argument('--wall-limit', type=float, default=600.0, metavar='S',
                   help='give up after S s without mission.json (default 600)')
    w.add_argument('--linger', type=float, default=2.0, metavar='S',
                   help='seconds to stay up after the summary (default 2)')
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.step == 'params':
            if args.run_dir is None:
                raise UsageError('--run-dir is required (a folder every service mounts)')
            return write_params(args)
        return wait_summary(args)
    except (UsageError, ValueError, OSError) as exc:
        print(f'compose_run {args.step}: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
