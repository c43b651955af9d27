"""Two or more runs side by side: the numbers behind Figure 21's comparison.

:func:`compare_table` lists, per run, the mission metrics and the avoidance episodes
(:mod:`.episodes`): when the law first reacted and from how far, the largest offset from the
track while avoiding, the clearance, the rudder reversals. :func:`format_comparison` prints it.
"""
from __future__ import annotations

import math
from typing import Any, Sequence

from ..metrics import RunMetrics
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
