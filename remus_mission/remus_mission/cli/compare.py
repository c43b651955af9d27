"""``remus-sim compare RUN_A RUN_B``: two runs overlaid (Figure 21) and their metrics side by side.

Given two batch CSVs (``remus-sim batch --out`` / ``run-batch --out``, told by their header)
it compares the batches instead: success rate per combination with B - A's Newcombe 95 %
interval, clearance percentiles, and a figure of both (:func:`..analysis.compare.compare_batches`).
"""
from __future__ import annotations

import argparse
import json

from ..analysis.runs import run_metrics
from ..results import json_ready
from .common import check_writable
from .errors import UsageError
from .metrics import add_run_argument, read_run
from .plot import add_plot_options

HELP = ('overlay two runs (tracks and rudder/heading/psi_oa) and compare their metrics, or '
        'compare two batch CSVs (success rates with intervals, clearances)')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_run_argument(parser, 'runs', nargs='+')
    add_plot_options(parser, 0, 'limit the track plot to the obstacles and 25 m around them '
                                '(on by default here; --no-zoom for the whole mission)')
    parser.add_argument('--no-zoom', dest='zoom', action='store_false')
    parser.set_defaults(zoom=True)
    parser.add_argument('--json', action='store_true', help='print the comparison as JSON')


def main(args: argparse.Namespace) -> int:
    from ..analysis.compare import compare_table, format_comparison, is_batch_csv
    batches = [is_batch_csv(p) for p in args.runs]
    if any(batches):
        if not all(batches) or len(args.runs) != 2:
            raise UsageError('compare takes two batch CSVs (remus-sim batch --out), or runs; got '
                             + ', '.join(f"{p} ({'batch' if b else 'run'})"
                                         for p, b in zip(args.runs, batches)))
        return _batches(args)
    if len(args.runs) < 2:
        raise UsageError(f'compare needs at least two runs, got {len(args.runs)}')
    out = args.out
    if out is None:
        first = args.runs[0]
        out = first.with_name(f"{first.stem}_vs_{'_vs_'.join(p.stem for p in args.runs[1:])}.png")
    check_writable(out, args.force)
    runs = [read_run(p, args.scenario) for p in args.runs]
    table = compare_table(runs, [run_metrics(r) for r in runs])
    print(json.dumps(json_ready(table)) if args.json else format_comparison(table))
    from ..analysis.plots import PlotError, compare_figure, save_figure
    try:
        save_figure(compare_figure(runs, kind=args.kind, fans=args.fans, zoom=args.zoom,
                                   title=args.title), out)
    except PlotError as exc:
        raise UsageError(str(exc)) from None
    if not args.json:
        print(f'figure: {out}')
    return 0


def _batches(args: argparse.Namespace) -> int:
    """Two batch CSVs: the comparison table (or JSON) and its figure."""
    from ..analysis.compare import (batch_compare_figure, compare_batches, format_batch_comparison,
                                    read_batch_csv)
    from ..analysis.plots import PlotError, save_figure
    a_path, b_path = args.runs
    out = args.out if args.out is not None else a_path.with_name(f'{a_path.stem}_vs_{b_path.stem}.png')
    check_writable(out, args.force)
    try:
        a, b = read_batch_csv(a_path), read_batch_csv(b_path)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    doc = compare_batches(a, b)
    if not doc['combinations']:
        raise UsageError(f'{a_path} and {b_path} have no parameter combination in common')
    print(json.dumps(json_ready(doc)) if args.json else format_batch_comparison(doc))
    try:
        save_figure(batch_compare_figure(doc, a, b, title=args.title), out)
    except PlotError as exc:
        raise UsageError(str(exc)) from None
    if not args.json:
        print(f'figure: {out}')
    return 0
