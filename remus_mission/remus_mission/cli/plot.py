"""``remus-sim plot RUN``: the thesis's track plot and rudder/heading/psi_oa time plot as PNG."""
from __future__ import annotations

import argparse
from pathlib import Path

from .common import check_writable
from .errors import UsageError
from .metrics import add_run_argument, read_run

HELP = 'plot a run (track with sonar fans, rudder/heading/psi_oa vs time) to a PNG'


def add_plot_options(parser: argparse.ArgumentParser, fans: int, zoom_help: str) -> None:
    """``-o``, ``--kind``, ``--fans``, ``--zoom``, ``--title``, ``--force`` (plot and compare)."""
    parser.add_argument('-o', '--out', type=Path, default=None, metavar='FILE.png',
                        help='output image (default: RUN with the suffix .png; for compare RUN_A_vs_RUN_B.png)')
    parser.add_argument('--kind', choices=('both', 'track', 'time', 'profile'), default='both',
                        help='track plot, time plot, or both side by side (default; a 3-D run '
                             'adds its depth profile below); profile: the 3-D depth profile alone')
    parser.add_argument('--fans', type=int, default=fans, metavar='N',
                        help=f'sonar fans drawn per run, at the start of avoidance episodes (default {fans})')
    parser.add_argument('--zoom', action='store_true', help=zoom_help)
    parser.add_argument('--title', default=None, help='figure title')
    parser.add_argument('--force', action='store_true', help='overwrite the output if it exists')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_run_argument(parser)
    add_plot_options(parser, 4, 'limit the track plot to the obstacles and 25 m around them')
    parser.add_argument('--x', default=None, metavar='PARAM',
                        help='a batch CSV (remus-sim batch / run-batch --out): the swept column '
                             'on the x axis (default: the first one that varies); the plot is '
                             'the success rate with its Wilson 95 %% interval and the clearance '
                             'against it')


def main(args: argparse.Namespace) -> int:
    from ..analysis.compare import is_batch_csv
    out = args.out if args.out is not None else args.run.with_suffix('.png')
    check_writable(out, args.force)
    if is_batch_csv(args.run):
        return _sweep(args, out)
    if args.x is not None:
        raise UsageError(f'--x {args.x}: only for a batch CSV; {args.run} is a run')
    from ..analysis.plots import PlotError, run_figure, save_figure
    if args.fans < 0:
        raise UsageError(f'--fans must be >= 0, got {args.fans}')
    run = read_run(args.run, args.scenario)
    try:
        save_figure(run_figure(run, kind=args.kind, fans=args.fans, zoom=args.zoom,
                               title=args.title), out)
    except PlotError as exc:
        raise UsageError(str(exc)) from None
    print(out)
    return 0


def _sweep(args: argparse.Namespace, out: Path) -> int:
    """A batch CSV: success rate and clearance against a swept parameter."""
    from ..analysis.compare import read_batch_csv
    from ..analysis.plots import save_figure
    from ..analysis.sweep_plot import SweepError, sweep_figure, sweep_series, x_name
    try:
        table = read_batch_csv(args.run)
        series = sweep_series(table, args.x)
    except (SweepError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    save_figure(sweep_figure(series, x_name(table, args.x), title=args.title), out)
    print(out)
    return 0
