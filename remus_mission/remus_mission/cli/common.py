"""Arguments and helpers shared by the subcommands that take a scenario."""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

import yaml

from remus_msgs_py.params import ConfigError

from ..faults import check_vertical, parse_fault_args, parse_faults
from ..scenario import Scenario, find_scenario, load_scenario
from .errors import UsageError

__all__ = ['add_fault_arguments', 'add_scenario_arguments', 'apply_fault_args', 'check_writable',
           'scenario_from_args']


def add_scenario_arguments(parser: argparse.ArgumentParser, *, mode_flag: str = '--mode') -> None:
    """``SCENARIO``, ``--mode`` and ``--set`` for every subcommand that runs a scenario.

    ``mode_flag`` renames the thesis/corrected flag where ``--mode`` means something else
    (``remus-sim run --scenario-mode``); :func:`scenario_from_args` reads it either way.
    """
    parser.add_argument('scenario', nargs='?', default=None, metavar='SCENARIO',
                        help='built-in scenario name or YAML file (default: appendix_a, the Appendix A mission)')
    dest = 'mode' if mode_flag == '--mode' else 'scenario_mode'
    parser.set_defaults(_scenario_mode_dest=dest)
    parser.add_argument(mode_flag, dest=dest, choices=('thesis', 'corrected'), default=None,
                        help="'thesis' reproduces Appendix A quirks included; 'corrected' fixes them "
                             "(default: the scenario's own mode, corrected if it names none)")
    parser.add_argument('--set', dest='overrides', action='append', default=[], metavar='KEY=VALUE',
                        help='override one scenario field, e.g. --set autopilot.guidance.look_ahead=12 '
                             '(VALUE is YAML; repeatable)')


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``a.b.c=VALUE`` strings to a nested mapping; VALUE is parsed as YAML."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition('=')
        if not sep or not key:
            raise UsageError(f'--set expects KEY=VALUE, got {item!r}')
        node = out
        parts = key.split('.')
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = yaml.safe_load(raw)
    return out


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """Resolve the scenario named on the command line with ``--mode`` and ``--set``."""
    overrides = parse_overrides(args.overrides)
    mode = getattr(args, getattr(args, '_scenario_mode_dest', 'mode'))
    if mode is not None:
        overrides['mode'] = mode
    path = find_scenario(args.scenario)
    try:
        return load_scenario(path, overrides)
    except ConfigError as exc:
        raise _blame_set(exc, args.overrides, lambda: load_scenario(path, {'mode': mode} if mode
                                                                    else {})) from None


def _blame_set(exc: ConfigError, settings: list[str], file_alone: Callable[[], Any]) -> ConfigError:
    """``exc`` re-addressed to the ``--set`` that caused it, when one did.

    A field error lies at or inside a ``--set`` key. A block's own check (a range in
    ``__post_init__``) names the block: the ``--set`` keys inside it are blamed only when the
    file loads without them.
    """
    given = sorted({item.partition('=')[0] for item in settings})
    hits = [k for k in given if exc.field == k or exc.field.startswith((f'{k}.', f'{k}['))]
    if not hits and exc.field:
        inner = [k for k in given if k.startswith(f'{exc.field}.')]
        if inner and _loads(file_alone):
            hits = inner
    if not hits:
        return exc
    return ConfigError(', '.join(f'--set {k}' for k in hits),
                       '' if hits == [exc.field] else exc.field, exc.problem)


def _loads(load: Callable[[], Any]) -> bool:
    try:
        load()
    except ConfigError:
        return False
    return True


def check_writable(path: Path, force: bool) -> None:
    """Refuse to overwrite ``path`` unless ``force``; the folder must exist."""
    if path.exists() and not force:
        raise UsageError(f'{path} exists (use --force to overwrite)')
    if not path.parent.exists():
        raise UsageError(f'{path.parent} does not exist')


def add_fault_arguments(parser: argparse.ArgumentParser) -> None:
    """``--fault SPEC`` (repeatable), added after the scenario's own ``faults:`` (docs/faults.md)."""
    parser.add_argument('--fault', dest='faults', action='append', default=[], metavar='SPEC',
                        help='inject a fault, TARGET:KIND=ARGS: sonar:blackout=T0:T1, '
                             'sonar:dropout=P, rudder:stuck=T, rudder:offset=DEG, rudder:delay=S, '
                             'rudder:jitter=S, state:drop=P, NODE:kill=T, NODE:stop=T0:T1 (NODE: '
                             'dynamics, sonar, autopilot, mission, recorder; remus-sim run only) '
                             '(repeatable; added to the scenario\'s faults: list; docs/faults.md)')


def apply_fault_args(scenario: Scenario, args: argparse.Namespace) -> Scenario:
    """``scenario`` with the ``--fault`` specs appended to its own ``faults`` (each checked
    first: a ConfigError naming the bad ``--fault``), the one way ``local`` and ``run`` merge them;
    what the run's dimension cannot do is refused here too (:func:`~..faults.check_vertical`:
    only sonar faults in 3-D, ``on_sonar_loss: slow`` only in 3-D)."""
    extra = parse_fault_args(getattr(args, 'faults', None) or [])
    specs = list(scenario.faults.specs) + extra
    check_vertical(specs, scenario.autopilot.on_sonar_loss, f'{scenario.source} with --fault'
                   if extra else scenario.source, vertical=scenario.vertical)
    if not extra:
        return scenario
    return replace(scenario, faults=parse_faults(specs, f'{scenario.source} with --fault',
                                                 seed=scenario.seed))
