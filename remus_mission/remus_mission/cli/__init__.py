"""``remus-sim``: one argparse command with a subcommand per module; the top floor, nothing imports it.

Each subcommand module has ``HELP`` (one line), ``add_arguments(parser)`` and
``main(args) -> int``; the functions it calls live in importable modules, so everything a
subcommand does can be done from Python too. Errors a user can fix are printed as one line
``remus-sim <cmd>: error: ...`` with exit code 2; nothing is overwritten without ``--force``.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from types import ModuleType
from typing import Sequence

from remus_msgs_py.params import ConfigError

from .errors import UsageError

__all__ = ['SUBCOMMANDS', 'UsageError', 'build_parser', 'main', 'subcommand']

SUBCOMMANDS = {'local': 'local', 'scenarios': 'scenarios', 'run': 'run', 'metrics': 'metrics',
               'plot': 'plot', 'compare': 'compare', 'batch': 'batch', 'run-batch': 'run_batch',
               'record': 'record', 'replay': 'replay', 'info': 'info', 'bag': 'bag'}
"""Subcommand name -> its module in this package, in the order ``remus-sim --help`` lists them.
Each module's top level imports only what its parser needs; the rest is imported by its
``main``. A command line that names its subcommand imports that module alone (a run starts
sooner: issue 16); ``remus-sim --help`` imports them all."""


def subcommand(name: str) -> ModuleType:
    """The module of subcommand ``name``."""
    return importlib.import_module(f'.{SUBCOMMANDS[name]}', __name__)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``remus-sim`` parser with every subcommand, or with subcommand ``only`` alone."""
    parser = argparse.ArgumentParser(
        prog='remus-sim',
        description='REMUS 100 obstacle-avoidance simulation (Fodrea 2002) in-process and as ROS 2 nodes.')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', required=True)
    for name in SUBCOMMANDS if only is None else (only,):
        module = subcommand(name)
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_main=module.main)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``remus-sim`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv and argv[0] in SUBCOMMANDS else None)
    args = parser.parse_args(argv)
    try:
        return int(args._main(args))
    except (ConfigError, UsageError) as exc:
        print(f'remus-sim {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'remus-sim {args.command}: interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:  # `remus-sim local --json | head`: the reader left, nothing to say
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so the interpreter's final flush cannot fail
        return 141  # 128 + SIGPIPE, as a shell reports a command a closed pipe ended
