"""``remus-sim batch``: Monte Carlo over seeded random obstacle fields and parameter sweeps.

Runs the in-process batch core on all cores (or, with ``--executor dask``, on a Dask cluster:
docs/cluster.md), writes one CSV row per run and prints a summary table per parameter
combination; the rows are the same wherever they ran. ``--export-run N FILE.yaml`` writes row N's scenario (its
random field included) instead, for ``remus-sim local FILE.yaml``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from ..analysis.fields import FieldError, FieldSpec, parse_field
from ..results import json_ready
from ..scenario import require_ideal_sonar, require_true_navigation
from .common import add_scenario_arguments, check_writable, scenario_from_args
from .errors import UsageError

if TYPE_CHECKING:
    from ..analysis.executors import Executor

HELP = 'Monte Carlo over seeded random obstacle fields and parameter sweeps, to CSV and a summary'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario_arguments(parser)
    parser.add_argument('--runs', type=int, default=100, metavar='N',
                        help='random fields (replicates) per parameter combination (default 100)')
    parser.add_argument('--seed', type=int, default=0, help='base seed of the fields (default 0)')
    parser.add_argument('--field', default=FieldSpec().describe(), metavar='SPEC',
                        help="random field, KEY=VALUE,...: clusters, width, length as MIN:MAX "
                             "(points), corridor, keep_clear, spacing [m]; 'none' keeps the "
                             f"scenario's obstacles (default {FieldSpec().describe()})")
    parser.add_argument('--sweep', action='append', default=[], metavar='KEY=VALUES',
                        help='sweep a scenario field over a YAML list or START:STOP:STEP, e.g. '
                             'autopilot.avoidance.range_breakpoints=[[11,20],[15,40]] '
                             '(repeatable: Cartesian product)')
    parser.add_argument('--workers', type=int, default=None,
                        help='worker processes on this machine (default: all cores; with '
                             '--executor dask, the local cluster\'s size); results do not depend on it')
    parser.add_argument('--executor', choices=('local', 'dask'), default='local',
                        help="where the chunks run: 'local' processes (default) or a Dask "
                             "cluster ('dask', the extra remus_mission[cluster]); same results")
    parser.add_argument('--scheduler', metavar='tcp://HOST:8786', default=None,
                        help='with --executor dask: the scheduler to use (default: start a '
                             'local cluster on this machine\'s cores)')
    parser.add_argument('--scheduler-timeout', type=float, default=10.0, metavar='S',
                        help='seconds to wait for the scheduler and its first worker (default 10)')
    parser.add_argument('--chunk', type=int, default=None,
                        help='runs simulated together by one worker call (default: a quarter of '
                             '--runs, between 100 and 1000); results do not depend on it')
    parser.add_argument('--out', type=Path, metavar='FILE.csv', help='one row per run (CSV)')
    parser.add_argument('--summary', type=Path, metavar='FILE.json',
                        help='also write the summary as JSON')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--no-progress', dest='progress', action='store_false',
                        help='no progress bar on stderr')
    parser.add_argument('--export-run', nargs=2, metavar=('N', 'FILE.yaml'), default=None,
                        help="write row N's scenario (with its field) to FILE.yaml and exit")
    parser.add_argument('--force', action='store_true', help='overwrite output files')


def main(args: argparse.Namespace) -> int:
    from ..analysis.batch import (ProgressBar, format_summary_table, make_plan, run_batch,
                                  summarize_rows, write_rows)
    from ..analysis.executors import ExecutorError
    from ..analysis.sweep import SweepError, parse_sweep
    try:
        executor = _executor(args)
        field = None if args.field.strip().lower() == 'none' else parse_field(args.field)
        sweeps = [parse_sweep(s) for s in args.sweep]
        scenario = scenario_from_args(args)
        require_ideal_sonar(scenario, 'batch')  # issue 12: and its sonar is the ideal one
        require_true_navigation(scenario, 'batch')
        plan = make_plan(scenario, sweeps, field, runs=args.runs, seed=args.seed)
        if args.export_run is not None:
            return _export(args, plan)
        if args.out is None:
            raise UsageError('--out FILE.csv is required (one row per run)')
        check_writable(args.out, args.force)
        if args.summary is not None:
            check_writable(args.summary, args.force)
        progress = ProgressBar(sys.stderr) if args.progress else None
        start = time.perf_counter()
        rows = run_batch(plan, workers=_workers(args), chunk=args.chunk,
                         progress=progress, executor=executor)
        elapsed = time.perf_counter() - start
    except (SweepError, FieldError, ExecutorError) as exc:
        raise UsageError(str(exc)) from None
    write_rows(args.out, rows, plan.sweeps)
    summary = summarize_rows(rows, plan)
    steps = sum(r['steps'] for r in rows)
    doc = json_ready({'scenario': plan.base['name'], 'mode': plan.base['mode'], 'seed': plan.seed,
                      'runs': plan.total, 'field': field.describe() if field else None,
                      'elapsed_s': elapsed, 'vehicle_steps': steps, 'combinations': summary})
    if args.summary is not None:
        args.summary.write_text(json.dumps(doc, indent=1) + '\n', encoding='utf-8')
    print(json.dumps(doc) if args.json else format_summary_table(summary, plan, elapsed, steps))
    return 0


def _workers(args: argparse.Namespace) -> int:
    return args.workers if args.workers is not None else os.cpu_count() or 1


def _executor(args: argparse.Namespace) -> Executor | None:
    """The executor ``args`` ask for, checked before any work; ``None`` is the local default.

    Dask itself is imported only when the chunks are submitted, and only for ``dask``.
    """
    from ..analysis.executors import DaskExecutor, check_timeout
    if args.executor != 'dask':
        if args.scheduler is not None:
            raise UsageError('--scheduler needs --executor dask')
        return None
    if args.scheduler is not None and args.workers is not None:
        raise UsageError('--workers sets the size of a local cluster; with --scheduler the '
                         "workers are the cluster's own (start them with dask worker)")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f'--workers must be >= 1, got {args.workers}')
    return DaskExecutor(scheduler=args.scheduler, workers=args.workers,
                        timeout=check_timeout(args.scheduler_timeout))


def _export(args: argparse.Namespace, plan: object) -> int:
    from ..analysis.batch import export_run
    raw, target = args.export_run
    try:
        row = int(raw)
    except ValueError:
        raise UsageError(f'--export-run: N must be an integer, got {raw!r}') from None
    path = Path(target)
    check_writable(path, args.force)
    data = export_run(plan, row)  # type: ignore[arg-type]
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding='utf-8')
    print(path)
    return 0
