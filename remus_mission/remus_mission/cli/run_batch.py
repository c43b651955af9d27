"""``remus-sim run-batch``: many runs through the ROS 2 node suite, K suites at a time.

Runs are scenarios (``SCENARIO...``, one run each) or ``--fields N`` seeded random fields (and
``--sweep`` s) on one scenario, exactly the rows ``remus-sim batch --runs N`` simulates. Each
run is a ``remus-sim run`` of its own (own ROS domain, own CPU in lockstep, own folder under
``--run-dir``); ``--autopilot-cmd CMD`` flies each with a foreign autopilot in place of
remus-autopilot. Writes ``batch``'s CSV (one row per run, plus an ``error`` column) and summary.

Exit codes: 0 every run ran (whatever its outcome); 3 some run failed (its row says why); 2 bad
input; 130 interrupted.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from ..analysis.fields import FieldError, FieldSpec, parse_field
from ..results import json_ready
from ..scenario import Scenario, require_planar
from .common import check_writable, scenario_from_args
from .errors import UsageError

__all__ = ['HELP', 'add_arguments', 'main']

HELP = 'run many scenarios or seeded random fields through the ROS 2 node suite, K at a time, to batch CSV'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('scenarios', nargs='*', metavar='SCENARIO',
                        help='built-in scenario names or YAML files, one run each (with --fields: '
                             'the one base scenario; default appendix_a)')
    parser.add_argument('--scenario-mode', dest='scenario_mode', choices=('thesis', 'corrected'),
                        default=None, help="the scenarios' fidelity mode (default: their own)")
    parser.add_argument('--set', dest='overrides', action='append', default=[], metavar='KEY=VALUE',
                        help='override one scenario field in every run (VALUE is YAML; repeatable)')
    parser.add_argument('--fields', type=int, default=None, metavar='N',
                        help='run N seeded random fields per combination, as remus-sim batch --runs N')
    parser.add_argument('--seed', type=int, default=0, help='base seed of the fields (default 0)')
    parser.add_argument('--field', default=FieldSpec().describe(), metavar='SPEC',
                        help="random field, as remus-sim batch --field (default "
                             f"{FieldSpec().describe()})")
    parser.add_argument('--sweep', action='append', default=[], metavar='KEY=VALUES',
                        help='with --fields: sweep a scenario field, as remus-sim batch --sweep')
    parser.add_argument('--jobs', type=int, default=1, metavar='K',
                        help='suites run at once, each on its own ROS domain and CPU (default 1; '
                             'at most the CPUs no other remus-sim run holds)')
    parser.add_argument('--autopilot-cmd', default=None, metavar='CMD',
                        help="a foreign autopilot: each run leaves remus-autopilot out and starts "
                             "'/bin/sh -c CMD' with the run's ROS_DOMAIN_ID (and REMUS_SIM_RUN_DIR); "
                             'it is stopped when the run ends, and its exit before then fails the run')
    parser.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep',
                        help='as remus-sim run --mode (default lockstep: deterministic)')
    parser.add_argument('--timeout', type=float, default=10.0, metavar='S',
                        help='seconds a participant may stay silent before its run fails (default 10)')
    parser.add_argument('--wall-limit', type=float, default=None, metavar='S',
                        help='fail a run after S wall-clock seconds')
    parser.add_argument('--no-pin', action='store_true', help='do not pin each suite to a CPU')
    parser.add_argument('--spawn', choices=('fork', 'exec'), default='fork',
                        help='as remus-sim run --spawn (default fork)')
    parser.add_argument('--record', action='store_true',
                        help='record each run to run.mcap in its folder (default: no bag)')
    parser.add_argument('--run-dir', type=Path, default=None, metavar='DIR',
                        help='one sub-folder per run in DIR (default runs/<timestamp>-batch/)')
    parser.add_argument('--out', type=Path, required=True, metavar='FILE.csv', help='one row per run (CSV)')
    parser.add_argument('--summary', type=Path, metavar='FILE.json', help='also write the summary as JSON')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--force', action='store_true', help='overwrite the outputs, reuse --run-dir')


def _scenario(args: argparse.Namespace, name: str | None) -> Scenario:
    one = argparse.Namespace(scenario=name, overrides=args.overrides, scenario_mode=args.scenario_mode,
                             _scenario_mode_dest='scenario_mode')
    s = scenario_from_args(one)
    require_planar(s, 'run-batch')  # the nodes are planar (issue 11)
    return s


def _plan(args: argparse.Namespace) -> tuple[Any, list[Any]]:
    from ..analysis.batch import make_plan
    from ..analysis.run_batch import fields_jobs, scenario_jobs
    from ..analysis.sweep import SweepError, parse_sweep
    try:
        if args.fields is None:
            if args.sweep:
                raise UsageError('--sweep needs --fields N (sweeps vary random-field runs)')
            return scenario_jobs([_scenario(args, n) for n in args.scenarios or [None]])
        if len(args.scenarios) > 1:
            raise UsageError(f'--fields takes one base scenario, got {len(args.scenarios)}')
        field = None if args.field.strip().lower() == 'none' else parse_field(args.field)
        plan = make_plan(_scenario(args, (args.scenarios or [None])[0]),
                         [parse_sweep(s) for s in args.sweep], field, runs=args.fields, seed=args.seed)
        return plan, fields_jobs(plan)
    except (SweepError, FieldError) as exc:
        raise UsageError(str(exc)) from None


def _run_root(args: argparse.Namespace) -> Path:
    root = args.run_dir
    if root is None:
        root = Path('runs') / f"{time.strftime('%Y%m%d-%H%M%S')}-batch"
        k = 1
        while root.exists():
            k += 1
            root = Path('runs') / f"{time.strftime('%Y%m%d-%H%M%S')}-batch-{k}"
    elif root.exists() and any(root.iterdir()) and not args.force:
        raise UsageError(f'{root} exists and is not empty (use --force to reuse it)')
    root.mkdir(parents=True, exist_ok=True)
    return root


def main(args: argparse.Namespace) -> int:
    from ..analysis.run_batch import (clamp_jobs, failed_row, format_run_summary, job_request,
                                      row_from_run, summarize_run_rows, write_run_rows)
    from ..launch.batch_runs import SuiteRequest, free_cpus, run_suites
    from ..results import read_csv
    if args.jobs < 1:
        raise UsageError(f'--jobs must be >= 1, got {args.jobs}')
    if args.timeout <= 0.0:
        raise UsageError(f'--timeout must be > 0 s, got {args.timeout}')
    if args.autopilot_cmd is not None and not args.autopilot_cmd.strip():
        raise UsageError('--autopilot-cmd is empty')
    plan, jobs = _plan(args)
    check_writable(args.out, args.force)
    if args.summary is not None:
        check_writable(args.summary, args.force)
    root = _run_root(args)
    k, note = clamp_jobs(args.jobs, free_cpus())
    if note:
        print(f'remus-sim run-batch: {note}', file=sys.stderr)
    requests = []
    for job in jobs:
        run_dir = root / job.folder
        if run_dir.exists() and any(run_dir.iterdir()) and not args.force:
            raise UsageError(f'{run_dir} exists and is not empty (use --force to reuse it)')
        for stale in ('mission.json', 'trajectory.csv', 'summary.json', 'batch_result.json', 'run.mcap'):
            (run_dir / stale).unlink(missing_ok=True)
        requests.append(SuiteRequest(**job_request(job), run_dir=run_dir, mode=args.mode,
                                     timeout=args.timeout, wall_limit=args.wall_limit,
                                     autopilot_cmd=args.autopilot_cmd, record=args.record,
                                     pin=not args.no_pin, spawn=args.spawn))
    print(f'run-batch: {len(jobs)} run(s), {k} at a time, into {root}', file=sys.stderr)
    count = [0]

    def done(i: int, res: dict[str, Any]) -> None:
        count[0] += 1
        what = 'ran' if res.get('ok') else f"FAILED: {res.get('message')}"
        print(f"[{count[0]}/{len(jobs)}] {jobs[i].folder}: {what} (domain {res.get('domain_id')}, "
              f"cpus {res.get('cpus')}, {res.get('wall', 0.0):.1f} s)", file=sys.stderr)

    start = time.perf_counter()
    results = run_suites(requests, jobs=k, done=done)
    elapsed = time.perf_counter() - start
    if any(r.get('interrupted') for r in results):
        raise KeyboardInterrupt
    rows = []
    for job, req, res in zip(jobs, requests, results):
        if res.get('ok') and res.get('outcome') is not None:
            rows.append(row_from_run(job, read_csv(req.run_dir / 'trajectory.csv'), res['outcome']))
        else:
            rows.append(failed_row(job, str(res.get('message') or 'the run failed')))
    write_run_rows(args.out, rows, plan.sweeps)
    summary = summarize_run_rows(rows, plan)
    steps = int(sum(r['steps'] for r in rows if r['outcome'] != 'failed'))
    doc = json_ready({'scenario': plan.base['name'], 'mode': plan.base['mode'], 'seed': plan.seed,
                      'runs': len(rows), 'field': plan.field.describe() if plan.field else None,
                      'jobs': k, 'run_dir': str(root), 'elapsed_s': elapsed, 'vehicle_steps': steps,
                      'autopilot_cmd': args.autopilot_cmd, 'combinations': summary})
    if args.summary is not None:
        args.summary.write_text(json.dumps(doc, indent=1) + '\n', encoding='utf-8')
    print(json.dumps(doc) if args.json else format_run_summary(summary, plan, elapsed, steps))
    return 3 if any(r['outcome'] == 'failed' for r in rows) else 0

