"""``remus-sim local``: run a scenario in-process (no ROS) and print its summary."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..results import (degraded_json, format_degraded, format_summary, format_summary3d, json_ready,
                       summarize, summarize3d, write_csv)
from ..runner import compile_scenario, run
from ..analysis.runs import sidecar_path, write_sidecar
from ..scenario import Scenario
from .common import (add_fault_arguments, add_scenario_arguments, apply_fault_args, check_writable,
                     scenario_from_args)

HELP = 'run a scenario in-process (no ROS processes) and print its summary'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario_arguments(parser)
    add_fault_arguments(parser)
    parser.add_argument('--out', type=Path, metavar='FILE.csv', help='write the time series as CSV, and the resolved scenario beside it '
                             'as FILE.scenario.yaml (what remus-sim metrics/plot read)')
    parser.add_argument('--json', action='store_true', help='print the summary as one JSON object')
    parser.add_argument('--force', action='store_true', help='overwrite --out if it exists')


def main(args: argparse.Namespace) -> int:
    scenario = apply_fault_args(scenario_from_args(args), args)
    if args.out is not None:
        check_writable(args.out, args.force)
        check_writable(sidecar_path(args.out), args.force)
    if scenario.vertical:
        return _main3d(args, scenario)
    log = run(compile_scenario(scenario))
    if args.out is not None:
        write_csv(args.out, log.data)
        write_sidecar(args.out, scenario)
    metrics = summarize(scenario, log)
    if args.json:
        doc = {'scenario': scenario.name, 'mode': scenario.mode, **metrics.as_json(),
               **degraded_json(scenario, log.degraded)}
        print(json.dumps(json_ready(doc)))
    else:
        print(format_summary(scenario, metrics))
        if log.degraded:
            print(format_degraded(log.degraded))
    return 0 if log.completed and not metrics.collision else 1


def _main3d(args: argparse.Namespace, scenario: Scenario) -> int:
    """A ``vertical: true`` scenario: the 3-D runner, its columns and metrics."""
    from ..runner3d import COLUMNS3D, compile_scenario3d, run3d
    log = run3d(compile_scenario3d(scenario))
    if args.out is not None:
        write_csv(args.out, log.data, COLUMNS3D)
        write_sidecar(args.out, scenario)
    metrics = summarize3d(scenario, log)
    if args.json:
        doc = {'scenario': scenario.name, 'mode': scenario.mode, 'vertical': True,
               **metrics.as_json(), **degraded_json(scenario, log.degraded)}
        print(json.dumps(json_ready(doc)))
    else:
        print(format_summary3d(scenario, metrics))
        if log.degraded:
            print(format_degraded(log.degraded))
    return 0 if log.completed and not metrics.planar.collision else 1
