"""Success rate and clearance against a swept parameter, from a batch CSV (issue 12, item 10).

``remus-sim batch --sweep KEY=...`` (or ``run-batch``) writes one row per run, with each swept
field in its own column. :func:`sweep_series` reads that back per value of one swept field
(``x``): the number of trials (a ``failed`` run of run-batch is none), the successes (complete,
no collision, as :func:`.batch.summarize_rows` counts them) with their Wilson 95 % interval, and
the clearance's 5th, 50th and 95th percentiles. A second swept field gives one series per value
of it. :func:`sweep_figure` draws both panels. Numbers only: the figure is drawn from
:class:`SweepPoint` values, so what the plot shows is what the tests check.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .batch import wilson
from .compare import BatchTable

__all__ = ['SweepError', 'SweepPoint', 'sweep_figure', 'sweep_series', 'x_name']


class SweepError(ValueError):
    """A batch CSV that cannot be drawn against a swept parameter (names the file and why)."""


@dataclass(frozen=True)
class SweepPoint:
    """One value ``x`` of the swept field in one series: ``trials`` runs, ``successes``, the
    Wilson 95 % interval ``ci`` of the success rate, the clearance [m] percentiles
    ``(p5, p50, p95)`` (NaN when no run has a finite clearance)."""

    x: float
    label: str
    trials: int
    successes: int
    ci: tuple[float, float]
    clearance: tuple[float, float, float]

    @property
    def rate(self) -> float:
        return self.successes / self.trials if self.trials else math.nan


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _varying(table: BatchTable) -> list[int]:
    return [k for k in range(len(table.params))
            if len({combo[k] for combo in table.combos.values()}) > 1]


def sweep_series(table: BatchTable, x: str | None = None) -> dict[str, list[SweepPoint]]:
    """Per series (``''`` for one, else ``"other=value"``), its points in ``x`` order.

    ``x`` is the swept field to put on the axis (default: the first swept field whose values
    vary); a non-numeric field is placed by the order its values first appear. SweepError when
    nothing varies, ``x`` is not a swept field, or more than two fields vary."""
    varying = _varying(table)
    if not varying:
        raise SweepError(f'{table.source}: no swept parameter varies (one combination); '
                         'plot a batch run with --sweep KEY=VALUES')
    if x is None:
        k = varying[0]
    elif x in table.params:
        k = table.params.index(x)
    else:
        raise SweepError(f'{table.source}: --x {x}: not a swept column (swept: '
                         f'{", ".join(table.params[i] for i in varying)})')
    others = [i for i in varying if i != k]
    if len(others) > 1:
        raise SweepError(f'{table.source}: {len(varying)} swept parameters vary; the plot draws '
                         'one against another at most (sweep two, or pick --x)')
    texts = list(dict.fromkeys(combo[k] for combo in table.combos.values()))
    numeric = all(_number(t) is not None for t in texts)
    series: dict[str, list[SweepPoint]] = {}
    for c, combo in sorted(table.combos.items()):
        name = f'{table.params[others[0]].split(".")[-1]}={combo[others[0]]}' if others else ''
        trials = [o for o in table.outcomes.get(c, []) if o != 'failed']
        ok = sum(o == 'success' for o in trials)
        clear = np.array(table.clearance.get(c, []), dtype=float)
        clear = clear[np.isfinite(clear)]
        q = (np.percentile(clear, (5, 50, 95), method='inverted_cdf') if clear.size  # as the batch's
             else np.full(3, math.nan))  # summary gives them: empirical, not interpolated
        pct = (float(q[0]), float(q[1]), float(q[2]))
        at = _number(combo[k]) if numeric else float(texts.index(combo[k]))
        assert at is not None
        series.setdefault(name, []).append(SweepPoint(at, combo[k], len(trials), ok,
                                                      wilson(ok, len(trials)), pct))
    return {name: sorted(points, key=lambda p: p.x) for name, points in series.items()}


def sweep_figure(series: dict[str, list[SweepPoint]], x_name: str, *, title: str | None = None
                 ) -> Any:
    """Success rate [%] with its Wilson 95 % interval (left) and clearance p50 with its p5-p95
    band (right) against the swept field, one line per series."""
    from .plots import COLOURS, _pyplot
    plt = _pyplot()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12.0, 4.8))
    for k, (name, points) in enumerate(series.items()):
        colour = COLOURS[k % len(COLOURS)]
        xs = np.array([p.x for p in points])
        rate = np.array([100.0 * p.rate for p in points])
        lo = np.array([100.0 * p.ci[0] for p in points])
        hi = np.array([100.0 * p.ci[1] for p in points])
        ax.errorbar(xs, rate, yerr=[np.maximum(rate - lo, 0.0), np.maximum(hi - rate, 0.0)],
                    fmt='o-', capsize=3, color=colour, label=name or None)
        p5, p50, p95 = (np.array([p.clearance[i] for p in points]) for i in range(3))
        bx.plot(xs, p50, 'o-', color=colour, label=(name + ': ' if name else '') + 'median')
        bx.fill_between(xs, p5, p95, color=colour, alpha=0.2,
                        label=(name + ': ' if name else '') + 'p5-p95')
    first = next(iter(series.values()))
    if any(_number(p.label) is None for p in first):  # a categorical field: its values as ticks
        ax.set_xticks([p.x for p in first], [p.label for p in first], rotation=20, ha='right')
        bx.set_xticks([p.x for p in first], [p.label for p in first], rotation=20, ha='right')
    n = sorted({p.trials for points in series.values() for p in points})
    ax.set_ylabel('success rate [%] (Wilson 95 %)')
    ax.set_ylim(-2, 102)
    bx.set_ylabel('clearance [m]')
    for axis in (ax, bx):
        axis.set_xlabel(x_name)
        axis.grid(alpha=0.3)
    if len(series) > 1:
        ax.legend(fontsize=8)
    bx.legend(fontsize=8)
    runs = f'{n[0]}' if len(n) == 1 else f'{n[0]}-{n[-1]}'
    fig.suptitle(title or f'{x_name}: {runs} runs per point', fontsize=10)
    fig.tight_layout()
    return fig


def x_name(table: BatchTable, x: str | None) -> str:
    """The swept field :func:`sweep_series` puts on the axis."""
    return x if x is not None else table.params[_varying(table)[0]]

