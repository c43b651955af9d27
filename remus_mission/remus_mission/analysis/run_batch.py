"""Batches through the real node suite (``remus-sim run-batch``): the pure half.

Which runs a batch holds, and the CSV row of each, without starting anything (the processes are
:mod:`remus_mission.launch.batch_runs`'). A batch is either scenarios (one run each; the
scenario is the "swept" column, one combination per scenario) or a :class:`.batch.BatchPlan`
(seeded random fields x sweeps, the rows of ``remus-sim batch``): row ``k`` then runs
:func:`.batch.export_run` ``(plan, k)``, the very scenario ``batch`` simulates for its row ``k``.

A row is computed from the run's ``trajectory.csv`` and ``mission.json`` with the batch's own
metric functions (:mod:`remus_mission.batch_metrics`: :func:`accumulate` row by row, and
:func:`pair_contacts` for the vertex clearance and the hull test), so its columns mean exactly
what ``batch``'s mean. A run that fails (a process died, a participant fell silent) is a row with
outcome ``failed``, its ``error`` column saying why, and NaN where a figure is unknown; it does
not count in the success rates. docs/run-batch.md says how the rows compare with ``batch``'s.
"""
from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import numpy.typing as npt

from ..batch_metrics import RunningMetrics, accumulate, pair_contacts
from ..scenario import Scenario, resolved_mapping, scenario_from_mapping
from .batch import ROW_FIELDS, BatchPlan, export_run, format_summary_table, summarize_rows, write_rows
from .sweep import Sweep

__all__ = ['ERROR_FIELD', 'FAILED', 'SuiteJob', 'clamp_jobs', 'failed_row', 'fields_jobs',
           'format_run_summary', 'row_from_run', 'scenario_jobs', 'summarize_run_rows',
           'write_run_rows']

FAILED = 'failed'
"""The outcome of a run that did not end with the mission node's ``mission.json``."""
ERROR_FIELD = 'error'
"""The column after :data:`~.batch.ROW_FIELDS`: empty, or why the run failed (one line)."""

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SuiteJob:
    """One run of a batch: its row keys (``run``, ``combination``, ``replicate``, ``seed``, the
    swept ``params``), the resolved scenario and the name of its run folder."""

    run: int
    combination: int
    replicate: int
    seed: int
    params: Mapping[str, Any]
    scenario: Scenario
    folder: str


def _folder(run: int, name: str) -> str:
    return f"{run:04d}-{re.sub(r'[^A-Za-z0-9_.-]+', '_', name) or 'run'}"


def scenario_jobs(scenarios: Sequence[Scenario]) -> tuple[BatchPlan, list[SuiteJob]]:
    """One run per scenario, each its own combination (column ``scenario``, its name).

    The plan is only the frame :func:`~.batch.summarize_rows` and the CSV need (its sweep the
    scenario names); nothing is resolved from its ``base``.
    """
    names = tuple(s.name for s in scenarios)
    modes = sorted({s.mode for s in scenarios})
    base = {'name': f'{len(scenarios)} scenario(s)', 'mode': '/'.join(modes)}
    plan = BatchPlan(base, 'run-batch', (Sweep('scenario', names),), None, 1, 0)
    jobs = [SuiteJob(k, k, 0, 0, {'scenario': s.name}, s, _folder(k, s.name))
            for k, s in enumerate(scenarios)]
    return plan, jobs


def fields_jobs(plan: BatchPlan) -> list[SuiteJob]:
    """Every row of ``plan`` as a run: row ``k``'s scenario is :func:`~.batch.export_run`'s, so the
    suite flies ``batch``'s field (and swept values) of that row."""
    out = []
    for k in range(plan.total):
        s = scenario_from_mapping(export_run(plan, k), plan.source)
        out.append(SuiteJob(k, k // plan.runs, k % plan.runs, plan.seed,
                            plan.combos[k // plan.runs], s, _folder(k, s.name)))
    return out


def _clearance_and_collision(s: Scenario, north: FloatArray, east: FloatArray, psi: FloatArray,
                             t: FloatArray | None = None, chunk: int = 1024) -> tuple[float, bool]:
    """Vertex clearance [m] and hull collision over every logged state, as the batch core takes
    them: :func:`pair_contacts` with each state a "run" against every obstacle point (the
    distances computed as the core computes them: point minus vehicle, squared and summed).
    Moving obstacles (issue 12) are where they are at each state's time ``t`` [s]."""
    pts = s.points
    if len(pts) == 0:
        return math.inf, False
    moving = s.moving_points() if t is not None else None
    clear2, hit = math.inf, False
    pn, pe = pts[:, 0], pts[:, 1]
    for a in range(0, len(north), chunk):
        n = len(north[a:a + chunk])
        run = np.repeat(np.arange(n, dtype=np.intp), len(pts))
        qn, qe = np.tile(pn, n), np.tile(pe, n)
        if moving is not None and t is not None:  # (n, points): the moving ones at their times
            qn, qe = qn.reshape(n, -1), qe.reshape(n, -1)
            qn[:, moving.point], qe[:, moving.point] = moving.at_times(t[a:a + chunk])
            qn, qe = qn.ravel(), qe.ravel()
        dn = qn - north[a:a + chunk][run]
        de = qe - east[a:a + chunk][run]
        hull = np.full(n, s.vehicle.length), np.full(n, s.vehicle.diameter)
        m = pair_contacts(RunningMetrics.start(n), run, dn, de, dn * dn + de * de,
                          psi[a:a + chunk], *hull)
        clear2 = min(clear2, float(m.clear2.min()))
        hit = hit or bool(m.collision.any())
    return math.sqrt(clear2), hit


def row_from_run(job: SuiteJob, cols: Mapping[str, FloatArray], outcome: Mapping[str, Any]
                 ) -> dict[str, Any]:
    """``batch``'s row for a finished run: ``cols`` its trajectory.csv (:func:`~remus_mission.results.read_csv`),
    ``outcome`` its mission.json (``completed``, ``reached`` as ``[[j, t], ...]``)."""
    s = job.scenario
    t, north, east = cols['t'], cols['north'], cols['east']
    rudder, psi_oa = cols['rudder'], cols['psi_oa']
    met = RunningMetrics.start(1)
    limit = np.array([math.radians(s.autopilot.heading.rudder_limit_deg)])
    no = np.zeros(1, dtype=bool)
    for i in range(len(t)):
        j = max(i - 1, 0)  # the first row's previous position is its own, as in the core
        met = accumulate(met, rudder[i:i + 1], psi_oa[i:i + 1], north[i:i + 1], east[i:i + 1],
                         north[j:j + 1], east[j:j + 1], no, limit)
    clearance, collided = _clearance_and_collision(s, north, east, cols['psi'], t)
    rows = len(t)
    done = bool(outcome['completed'])
    reached = outcome.get('reached', [])
    return {
        **_keys(job),
        'outcome': 'collision' if collided else ('success' if done else 'timeout'),
        'completed': done, 'collision': collided,
        'mission_time': float(reached[-1][1]) if done and reached else math.nan,
        'duration': float(t[-1]) if rows else 0.0,
        'waypoints_reached': len(reached),
        'clearance': clearance,
        'rudder_reversals': int(met.reversals[0]),
        'rudder_reversals_deadband': int(met.reversals_db[0]),
        'saturated_fraction': float(met.saturated[0] / rows) if rows else 0.0,
        'psi_oa_max_deg': math.degrees(float(met.psi_oa_max[0])),
        'psi_oa_active_fraction': float(met.active[0] / rows) if rows else 0.0,
        'path_length': float(met.path[0]), 'steps': rows,
        'clusters': len(s.obstacles), 'points': len(s.points),
        ERROR_FIELD: '',
    }


def _keys(job: SuiteJob) -> dict[str, Any]:
    return {'run': job.run, 'combination': job.combination, 'replicate': job.replicate,
            'seed': job.seed, **job.params}


def failed_row(job: SuiteJob, error: str) -> dict[str, Any]:
    """The row of a run that failed: outcome :data:`FAILED`, ``error`` the reason (its first
    line), NaN for every figure the run did not produce."""
    row: dict[str, Any] = {k: math.nan for k in ROW_FIELDS}
    row.update(_keys(job), outcome=FAILED, completed=False, collision=False,
               clusters=len(job.scenario.obstacles), points=len(job.scenario.points))
    row[ERROR_FIELD] = (error.strip().splitlines() or ['unknown'])[0]
    return row


def write_run_rows(path: Path, rows: Sequence[Mapping[str, Any]], sweeps: Sequence[Sweep]) -> None:
    """:func:`~.batch.write_rows`' CSV with the :data:`ERROR_FIELD` column appended: the same
    columns in the same order and format as ``batch``'s, then the error."""
    tmp = path.with_name(path.name + '.tmp')
    write_rows(tmp, rows, sweeps)
    with open(tmp, newline='', encoding='utf-8') as src, \
            open(path, 'w', newline='', encoding='utf-8') as dst:
        out = csv.writer(dst)
        for k, line in enumerate(csv.reader(src)):
            out.writerow(line + [ERROR_FIELD if k == 0 else str(rows[k - 1].get(ERROR_FIELD, ''))])
    tmp.unlink()


def summarize_run_rows(rows: Sequence[Mapping[str, Any]], plan: BatchPlan) -> list[dict[str, Any]]:
    """:func:`~.batch.summarize_rows` over the runs that ran, plus ``failed`` (count) and
    ``failed_runs`` per combination: a failed run is no trial of the autopilot."""
    ran = [r for r in rows if r['outcome'] != FAILED]
    out = summarize_rows(ran, plan)
    for entry in out:
        bad = [r for r in rows if r['outcome'] == FAILED and r['combination'] == entry['combination']]
        entry['failed'] = len(bad)
        entry['failed_runs'] = [{'run': r['run'], 'error': r[ERROR_FIELD]} for r in bad]
    return out


def format_run_summary(summary: Sequence[Mapping[str, Any]], plan: BatchPlan,
                       elapsed: float | None = None, steps: int | None = None) -> str:
    """``batch``'s table, then one line per failed run."""
    lines = [format_summary_table(summary, plan, elapsed, steps)]
    for entry in summary:
        for bad in entry['failed_runs']:
            lines.append(f"run {bad['run']} failed: {bad['error']}")
    return '\n'.join(lines)


def clamp_jobs(requested: int, free: int) -> tuple[int, str | None]:
    """Suites run at once: ``requested``, at most the ``free`` CPUs (one each, as ``remus-sim
    run`` pins a lockstep suite), at least one; and the message to print when clamped."""
    jobs = max(1, min(requested, free))
    if jobs == requested:
        return jobs, None
    return jobs, (f'--jobs {requested} is more than the {free} CPU(s) no other remus-sim run '
                  f'holds: running {jobs} suite(s) at a time')


def job_request(job: SuiteJob) -> dict[str, Any]:
    """The resolved scenario of ``job`` as plain data (for the worker process's request file)."""
    return {'scenario': resolved_mapping(job.scenario), 'source': job.scenario.source}


__all__ += ['job_request']
