"""``remus-sim scenarios``: list the built-in scenarios."""
from __future__ import annotations

import argparse
import textwrap

from ..scenario import builtin_scenarios, load_scenario

HELP = 'list the built-in scenarios'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--paths', action='store_true', help='also print each file path')


def main(args: argparse.Namespace) -> int:
    for name, path in builtin_scenarios().items():
        s = load_scenario(path)
        first = textwrap.shorten(s.description, 90, placeholder=' ...')
        print(f'{name:28s} {first}' + (f'\n{"":28s} {path}' if args.paths else ''))
    return 0
