"""``remus-sim metrics RUN``: the metrics of a recorded (MCAP) or in-process (CSV) run.

A planar bag's metrics are streamed (:mod:`..analysis.bagmetrics`): the bag is read a block of
rows at a time, so a 10-hour bag needs 16 bytes a row beyond a short one's memory (the terms of
three pairwise sums), and the figures equal the whole run's to the bit. A CSV and a 3-D bag
are read whole."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..analysis.report import format_metrics, metrics_document
from ..analysis.runs import Run, RunLoadError, load_run, run_metrics
from ..metrics import RunMetrics
from ..scenario import find_scenario, load_scenario
from .errors import UsageError

HELP = 'metrics of a run: a bag (.mcap) or a CSV from remus-sim local --out'


def add_run_argument(parser: argparse.ArgumentParser, name: str = 'run', nargs: str | None = None) -> None:
    """``RUN`` and ``--scenario``, shared by metrics, plot and compare."""
    parser.add_argument(name, type=Path, nargs=nargs, metavar='RUN',
                        help='run file: .mcap bag (or rosbag2 directory) or .csv with its '
                             '.scenario.yaml sidecar')
    parser.add_argument('--scenario', default=None, metavar='SCENARIO',
                        help='scenario name or YAML for a CSV without a sidecar (replaces the '
                             "run's own)")


def read_run(path: Path, scenario_arg: str | None) -> Run:
    """load_run with ``--scenario`` resolved; RunLoadError becomes a one-line usage error."""
    scenario = load_scenario(find_scenario(scenario_arg)) if scenario_arg else None
    try:
        return load_run(path, scenario=scenario)
    except RunLoadError as exc:
        raise UsageError(str(exc)) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_run_argument(parser)
    parser.add_argument('--json', action='store_true', help='print one JSON object')


def main(args: argparse.Namespace) -> int:
    streamed = _streamed(args.run, args.scenario)
    if streamed is None:
        run = read_run(args.run, args.scenario)
        if run.scenario.vertical:
            return _main3d(args, run)
        m = run_metrics(run)
    else:
        run, m = streamed
    health = _realtime(args.run)
    if args.json:
        doc = metrics_document(run, m)
        if health is not None:
            doc['realtime'] = health
        print(json.dumps(doc))
    else:
        print(format_metrics(run, m) + ('' if health is None else '\n' + format_realtime(health)))
    return 0


def _streamed(path: Path, scenario_arg: str | None) -> tuple[Run, RunMetrics] | None:
    """A planar bag's run and metrics, streamed; None for a CSV or a 3-D bag (read whole)."""
    p = Path(path)
    if not p.exists() or not (p.is_dir() or p.suffix.lower() == '.mcap'):
        return None  # load_run names the problem
    from ..analysis.bagmetrics import stream_bag_metrics
    from ..analysis.bagrun import bag_scenario
    from ..recording.bag import BagError, bag_file
    scenario = load_scenario(find_scenario(scenario_arg)) if scenario_arg else None
    try:
        bag = bag_file(p) if p.is_dir() else p
        scenario = bag_scenario(bag, scenario)
        if scenario.vertical:
            return None
        return stream_bag_metrics(bag, scenario)
    except (BagError, RunLoadError) as exc:
        raise UsageError(str(exc)) from None


def _realtime(path: Path) -> dict | None:
    """A realtime bag's health (issue 13), None for a CSV or a bag without it."""
    from ..analysis.bagrun import realtime_health
    if Path(path).suffix != '.mcap':
        return None
    try:
        return realtime_health(Path(path))
    except RunLoadError as exc:
        raise UsageError(str(exc)) from None


def format_realtime(h: dict) -> str:
    """The realtime health as the text report's last lines."""
    def ms(key: str) -> str:
        v = h.get(key) or {}
        return ' / '.join('-' if v.get(k) is None else f'{v[k]:.2f}' for k in ('p50', 'p99', 'max'))
    return (f"realtime:      {h.get('steps')} steps at {h.get('period_ms', 0):.2f} ms each\n"
            f"  lateness p50/p99/max:       {ms('lateness_ms')} ms\n"
            f"  command age p50/p99/max:    {ms('command_age_ms')} ms\n"
            f"  answer latency p50/p99/max: {ms('answer_latency_ms')} ms\n"
            f"  held steps {h.get('held_steps')}, late steps {h.get('late_steps')}, "
            f"late commands {h.get('late_commands')}, dropped {h.get('dropped_commands')}")


def _main3d(args: argparse.Namespace, run: Run) -> int:
    """A 3-D run: the planar report of :func:`run_metrics`' keys with the 3-D clearances, plus
    the vertical plane's (the same keys as ``remus-sim local --json``)."""
    from ..results import format_summary3d, json_ready, summarize_columns3d
    m = summarize_columns3d(run.scenario, dict(run.columns), run.reached, run.completed)
    if args.json:
        doc = {**metrics_document(run, m.planar), 'vertical': True, **m.as_json()}
        print(json.dumps(json_ready(doc)))
    else:
        print(f'run {run.source}\n' + format_summary3d(run.scenario, m))
    return 0
