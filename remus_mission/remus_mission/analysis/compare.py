"""Two or more runs side by side (the numbers behind Figure 21's comparison), or two batches.

:func:`compare_table` lists, per run, the mission metrics and the avoidance episodes
(:mod:`.episodes`): when the law first reacted and from how far, the largest offset from the
track while avoiding, the clearance, the rudder reversals. :func:`format_comparison` prints it.
Two batch CSVs (``remus-sim batch`` / ``run-batch``) are compared per parameter combination:
success rates with their difference's Newcombe interval, and the clearance distributions
(:func:`compare_batches`).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..metrics import RunMetrics
from .batch import ROW_FIELDS, wilson
from .episodes import avoidance_episodes
from .runs import Run

__all__ = ['compare_table', 'format_comparison']


def compare_table(runs: Sequence[Run], metrics: Sequence[RunMetrics]) -> dict[str, Any]:
    """Plain data: ``runs`` (labels) and ``rows``, each ``(name, unit, [value per run])``."""
    eps = [avoidance_episodes(r) for r in runs]

    def first(i: int, attr: str) -> Any:
        return getattr(eps[i][0], attr) if eps[i] else None

    def peak(i: int, attr: str) -> Any:
        return max((getattr(e, attr) for e in eps[i]), default=None)

    n = range(len(runs))
    rows = [
        ('completed', '', [m.completed for m in metrics]),
        ('mission time', 's', [m.mission_time for m in metrics]),
        ('path length', 'm', [m.path_length for m in metrics]),
        ('min clearance', 'm', [m.min_clearance for m in metrics]),
        ('collision', '', [m.collision for m in metrics]),
        ('avoidance episodes', '', [len(e) for e in eps]),
        ('first reaction at', 's', [first(i, 'start') for i in n]),
        ('first reaction range', 'm', [first(i, 'onset_range') for i in n]),
        ('largest avoidance offset', 'm', [peak(i, 'offset') for i in n]),
        ('max |psi_oa|', 'deg', [math.degrees(m.psi_oa_max) for m in metrics]),
        ('psi_oa active', 's', [m.psi_oa_active_time for m in metrics]),
        ('rudder reversals', '', [m.rudder_reversals for m in metrics]),
        ('  outside the deadband', '', [m.rudder_reversals_deadband for m in metrics]),
        ('time at saturation', 's', [m.saturated_time for m in metrics]),
    ]
    return {'runs': [r.label for r in runs],
            'rows': [{'name': a, 'unit': u, 'values': v} for a, u, v in rows],
            'episodes': [[e.__dict__ for e in ep] for ep in eps]}


def format_comparison(table: dict[str, Any]) -> str:
    """The table as aligned text, one row per quantity, one column per run."""
    labels = table['runs']
    width = max(12, *(len(s) for s in labels))
    head = f"{'':28s}" + ''.join(f'{s:>{width + 2}s}' for s in labels)
    lines = [head]
    for row in table['rows']:
        name = row['name'] + (f" [{row['unit']}]" if row['unit'] else '')
        lines.append(f'{name:28s}' + ''.join(f'{_cell(v):>{width + 2}s}' for v in row['values']))
    return '\n'.join(lines)


def _cell(value: Any) -> str:
    if value is None:
        return '-'
    if isinstance(value, bool):
        return 'yes' if value else 'no'
    if isinstance(value, float):
        return f'{value:.3f}' if math.isfinite(value) else str(value)
    return str(value)


# --- two batch CSVs (remus-sim batch / run-batch): success rates and clearances -------------

QUANTILES = (5, 25, 50, 75, 95)
"""Clearance percentiles compared, as :func:`.batch.summarize_rows` gives them."""


def is_batch_csv(path: Path) -> bool:
    """Whether ``path`` is a batch CSV: its header starts ``run,combination,replicate,seed`` and
    has every other column of :data:`.batch.ROW_FIELDS` (a run CSV starts ``t,north,...``)."""
    try:
        with open(path, newline='', encoding='utf-8') as fh:
            head = next(csv.reader(fh), [])
    except (OSError, UnicodeDecodeError):
        return False
    return head[:4] == list(ROW_FIELDS[:4]) and set(ROW_FIELDS[4:]) <= set(head)


@dataclass(frozen=True)
class BatchTable:
    """A batch CSV read back: the swept ``params`` columns (those between ``seed`` and
    ``outcome``, run-batch's ``scenario`` included) and per combination index its parameter
    values (as written), outcomes and clearances [m]."""

    source: str
    params: tuple[str, ...]
    combos: dict[int, tuple[str, ...]]
    outcomes: dict[int, list[str]]
    clearance: dict[int, list[float]]


def read_batch_csv(path: Path) -> BatchTable:
    """Read a batch CSV; ValueError naming the file and line on a bad row."""
    with open(path, newline='', encoding='utf-8') as fh:
        rows = list(csv.reader(fh))
    head = rows[0]
    params = tuple(head[4:head.index('outcome')])
    col = {k: i for i, k in enumerate(head)}
    combos: dict[int, tuple[str, ...]] = {}
    outcomes: dict[int, list[str]] = {}
    clearance: dict[int, list[float]] = {}
    for n, row in enumerate(rows[1:], start=2):
        try:
            c = int(row[col['combination']])
            combos.setdefault(c, tuple(row[col[p]] for p in params))
            outcome = row[col['outcome']]
            outcomes.setdefault(c, []).append(outcome)
            if outcome != 'failed':  # a failed run (run-batch) is no trial: no clearance
                clearance.setdefault(c, []).append(float(row[col['clearance']]))
        except (ValueError, IndexError):
            raise ValueError(f'{path}:{n}: not a batch row ({",".join(row)[:60]})') from None
    return BatchTable(str(path), params, combos, outcomes, clearance)


def newcombe(s1: int, n1: int, s2: int, n2: int, z: float = 1.959963984540054) -> tuple[float, float, float]:
    """Difference p2 - p1 of two binomial proportions and its 95 % interval (Newcombe 1998,
    method 10: the hybrid of the two Wilson score intervals); NaN when a sample is empty."""
    if n1 == 0 or n2 == 0:
        return (math.nan, math.nan, math.nan)
    p1, p2 = s1 / n1, s2 / n2
    l1, u1 = wilson(s1, n1, z)
    l2, u2 = wilson(s2, n2, z)
    d = p2 - p1
    return (d, d - math.sqrt((p2 - l2) ** 2 + (u1 - p1) ** 2),
            d + math.sqrt((u2 - p2) ** 2 + (p1 - l1) ** 2))


def _side(t: BatchTable, c: int) -> dict[str, Any]:
    outs = [o for o in t.outcomes.get(c, []) if o != 'failed']
    ok = sum(o == 'success' for o in outs)
    clear = np.array(t.clearance.get(c, []), dtype=float)
    lo, hi = wilson(ok, len(outs))
    return {'runs': len(outs), 'successes': ok, 'failed': len(t.outcomes.get(c, [])) - len(outs),
            'success_rate': ok / len(outs) if outs else math.nan, 'success_ci95': [lo, hi],
            'collisions': outs.count('collision'), 'timeouts': outs.count('timeout'),
            'clearance_min': float(clear.min()) if clear.size else math.nan,
            'clearance_percentiles': {f'p{q}': float(np.percentile(clear, q, method='inverted_cdf'))
                                      for q in QUANTILES} if clear.size else {}}


def compare_batches(a: BatchTable, b: BatchTable) -> dict[str, Any]:
    """Per combination in both batches: each side's success rate (Wilson 95 %) and clearance
    percentiles, and B minus A's success rate with :func:`newcombe`'s interval.

    Combinations are matched by their parameter values when both batches sweep the same
    columns, else by combination index (``matched_by`` says which)."""
    by_values = a.params == b.params
    if by_values:
        b_of = {v: c for c, v in b.combos.items()}
        pairs = [(ca, b_of[v]) for ca, v in sorted(a.combos.items()) if v in b_of]
    else:
        pairs = [(c, c) for c in sorted(a.combos) if c in b.combos]
    out = []
    for ca, cb in pairs:
        sa, sb = _side(a, ca), _side(b, cb)
        d, lo, hi = newcombe(sa['successes'], sa['runs'], sb['successes'], sb['runs'])
        out.append({'params': dict(zip(a.params, a.combos[ca])), 'combination': [ca, cb],
                    'a': sa, 'b': sb, 'success_difference': d, 'difference_ci95': [lo, hi]})
    return {'a': a.source, 'b': b.source, 'matched_by': 'parameters' if by_values else 'combination',
            'unmatched': {'a': sorted(set(a.combos) - {p[0] for p in pairs}),
                          'b': sorted(set(b.combos) - {p[1] for p in pairs})},
            'combinations': out}


def format_batch_comparison(doc: dict[str, Any]) -> str:
    """The comparison as aligned text: per combination, A's and B's success and B - A."""
    lines = [f"A = {doc['a']}", f"B = {doc['b']}",
             f"{'parameters':30s} {'A success':>17s} {'B success':>17s} {'B - A':>8s} {'95% CI':>17s}"
             f" {'A clear p5/p50/p95':>20s} {'B clear p5/p50/p95':>20s}"]
    for row in doc['combinations']:
        params = ', '.join(f"{k.split('.')[-1]}={v}" for k, v in row['params'].items()) or '-'

        def rate(s: dict[str, Any]) -> str:
            return f"{s['successes']:>5d}/{s['runs']:<5d} {100 * s['success_rate']:5.1f}%"

        def clear(s: dict[str, Any]) -> str:
            p = s['clearance_percentiles']
            return '/'.join(f"{p.get(f'p{q}', math.nan):.2f}" for q in (5, 50, 95))

        lo, hi = row['difference_ci95']
        lines.append(f"{params[:30]:30s} {rate(row['a']):>17s} {rate(row['b']):>17s} "
                     f"{100 * row['success_difference']:+7.1f}% [{100 * lo:+6.1f}, {100 * hi:+6.1f}]% "
                     f"{clear(row['a']):>20s} {clear(row['b']):>20s}")
    for side in ('a', 'b'):
        if doc['unmatched'][side]:
            lines.append(f"combinations only in {side.upper()}: {doc['unmatched'][side]}")
    return '\n'.join(lines)


def batch_compare_figure(doc: dict[str, Any], a: BatchTable, b: BatchTable, *,
                         title: str | None = None) -> Any:
    """Success rate per combination with its Wilson interval for A and B (left) and the
    clearance distributions as empirical CDFs (right, one line per batch and combination)."""
    from .plots import COLOURS, _pyplot
    plt = _pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12.0, 4.8))
    rows = doc['combinations']
    labels = [', '.join(f"{k.split('.')[-1]}={v}" for k, v in r['params'].items()) or f"#{r['combination'][0]}"
              for r in rows]
    x = np.arange(len(rows))
    for off, side, name, colour in ((-0.12, 'a', 'A', COLOURS[0]), (0.12, 'b', 'B', COLOURS[1])):
        p = np.array([100 * r[side]['success_rate'] for r in rows])
        ci = np.array([[100 * v for v in r[side]['success_ci95']] for r in rows]).reshape(-1, 2)
        ax.errorbar(x + off, p, yerr=[np.maximum(p - ci[:, 0], 0.0), np.maximum(ci[:, 1] - p, 0.0)], fmt='o', capsize=3,
                    color=colour, label=f'{name}: {Path(doc[side]).name}')
    ax.set_xticks(x, labels, rotation=20, ha='right', fontsize=8)
    ax.set_ylabel('success rate [%] (Wilson 95 %)')
    ax.set_ylim(-2, 102)
    ax.set_xlim(-0.5, len(rows) - 0.5)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    styles = ('-', '--', ':', '-.')
    for k, r in enumerate(rows):
        for side, table, colour in (('a', a, COLOURS[0]), ('b', b, COLOURS[1])):
            c = r['combination'][0 if side == 'a' else 1]
            v = np.sort(np.array(table.clearance.get(c, []), dtype=float))
            v = v[np.isfinite(v)]
            if v.size:
                bx.step(v, np.arange(1, v.size + 1) / v.size, where='post', color=colour,
                        linestyle=styles[k % len(styles)],
                        label=f"{side.upper()} {labels[k]}" if len(rows) > 1 else side.upper())
    bx.set_xlabel('clearance [m]')
    bx.set_ylabel('fraction of runs')
    bx.grid(alpha=0.3)
    bx.legend(fontsize=7)
    fig.suptitle(title or f"{Path(doc['a']).name} (A) vs {Path(doc['b']).name} (B)", fontsize=10)
    fig.tight_layout()
    return fig


__all__ += ['BatchTable', 'QUANTILES', 'batch_compare_figure', 'compare_batches',
            'format_batch_comparison', 'is_batch_csv', 'newcombe', 'read_batch_csv']
