"""The text and JSON forms of a run's metrics, as ``remus-sim metrics`` prints them."""
from __future__ import annotations

import math
from typing import Any

from ..metrics import RUDDER_DEADBAND, RunMetrics
from ..results import format_summary, json_ready
from .runs import Run

__all__ = ['format_metrics', 'metrics_document']


def format_metrics(run: Run, m: RunMetrics) -> str:
    """The ``remus-sim local`` summary plus the psi_oa statistics and the time at saturation."""
    lines = [f'run {run.source}', format_summary(run.scenario, m)]
    if m.min_clearance is not None:
        lines.append(f'minimum clearance: {m.min_clearance:.3f} m ({m.nearest_obstacle})')
    lines.append(f'time at rudder saturation: {m.saturated_time:.2f} s')
    lines.append(f'rudder reversals outside a {math.degrees(RUDDER_DEADBAND):.0e} deg deadband: '
                 f'{m.rudder_reversals_deadband}')
    if m.psi_oa_first_time is None:
        lines.append('psi_oa: never active')
    else:
        lines.append(f'psi_oa: active {m.psi_oa_active_time:.2f} s in {m.psi_oa_episodes} '
                     f'episode(s), first at {m.psi_oa_first_time:.4f} s, mean |psi_oa| '
                     f'{math.degrees(m.psi_oa_mean or 0.0):.2f} deg')
    return '\n'.join(lines)


def metrics_document(run: Run, m: RunMetrics) -> dict[str, Any]:
    """Strict-JSON data: the ``remus-sim local --json`` keys plus ``source``."""
    return json_ready({'source': run.source, 'scenario': run.scenario.name,
                       'mode': run.scenario.mode, **m.as_json()})
