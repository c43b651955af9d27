"""The metrics of a recorded planar run, streamed from its bag (issue 13, ``remus-sim metrics``
of a 10-hour bag in bounded memory).

The bag's joined rows come a block at a time (:func:`.bagrun.iter_joined`) into
:class:`.metrics_fold.MetricsFold`; the waypoint events and completion are read from the
answers as :func:`.bagrun.load_bag_run` reads them. The result equals ``run_metrics(load_run(bag))``
bit for bit (``tests/recording/test_bag_metrics_stream.py``). A bag with a message for a stamp
already final (:class:`.bagrun.LateMessage`) is read whole instead, which gives the same.
A 3-D (``vertical``) bag is read whole by the caller: the 3-D metrics have no fold yet.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from remus_msgs_py.contract import DEBUG_FIELDS, STATE_NED_FIELDS

from ..metrics import RunMetrics
from ..results import metrics_track, summarize_columns
from ..scenario import Scenario
from .bagrun import LateMessage, iter_joined, load_bag_run
from .metrics_fold import MetricsFold
from .runbase import Run, RunLoadError

__all__ = ['stream_bag_metrics']

_S = {name: i for i, name in enumerate(STATE_NED_FIELDS)}
_D = {name: i for i, name in enumerate(DEBUG_FIELDS)}


def stream_bag_metrics(path: Path, scenario: Scenario, *, block: int = 8192
                       ) -> tuple[Run, RunMetrics]:
    """``(run, metrics)`` of the planar bag ``path`` run with ``scenario``; the run has no
    columns (only its scenario, events, completion and source, what a report prints)."""
    if scenario.vertical:
        raise RunLoadError(f'{path}: a 3-D run; its metrics are computed from the whole run')
    try:
        return _streamed(path, scenario, block)
    except LateMessage:
        run = load_bag_run(path, scenario=scenario)
        return run, summarize_columns(scenario, dict(run.columns), run.reached, run.completed)


def _streamed(path: Path, scenario: Scenario, block: int) -> tuple[Run, RunMetrics]:
    fold = MetricsFold(metrics_track(scenario))
    reached: list[tuple[int, float]] = []
    completed = False
    for s, d in iter_joined(path, scenario, block=block):
        fold.add(s[:, _S['t']], s[:, _S['north']], s[:, _S['east']], s[:, _S['psi']],
                 d[:, _D['rudder']], d[:, _D['psi_oa']], d[:, _D['waypoint']])
        hit = d[:, _D['reached']] != 0.0
        reached += [(int(w), float(t)) for w, t in zip(d[hit, _D['waypoint']], d[hit, _D['t']])]
        completed = completed or bool(np.any(d[:, _D['complete']] != 0.0))
    events = tuple(reached)
    completed = completed or (bool(events) and events[-1][0] == len(scenario.waypoints) - 1)
    return Run(scenario, {}, events, completed, str(path)), fold.result(events, completed)
