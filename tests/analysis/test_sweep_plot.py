"""``remus-sim plot BATCH.csv``: success rate (Wilson 95 %) and clearance against a swept
parameter (analysis.sweep_plot, issue 12 item 10), checked against the batch's own summary."""
from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from remus_mission.analysis.batch import ROW_FIELDS, wilson
from remus_mission.analysis.compare import read_batch_csv
from remus_mission.analysis.sweep_plot import SweepError, sweep_series

SIM = str(Path(sys.executable).parent / 'remus-sim')


def test_the_series_of_a_real_sweep_equal_the_batch_summary(tmp_path):
    out, summary = tmp_path / 'sweep.csv', tmp_path / 'sweep.json'
    proc = subprocess.run([SIM, 'batch', 'appendix_a', '--runs', '6', '--sweep', 'sonar.max_range=[30,4,8]',
                           '--out', str(out), '--summary', str(summary), '--no-progress'],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    series = sweep_series(read_batch_csv(out))
    assert list(series) == ['']
    points = series['']
    assert [p.x for p in points] == [4.0, 8.0, 30.0]  # numeric order, not the sweep's
    combos = {tuple(c['params'].values())[0]: c for c in json.loads(summary.read_text())['combinations']}
    for p in points:
        c = combos[int(p.x)]
        assert (p.trials, p.successes) == (c['runs'], c['successes'])
        assert p.ci == pytest.approx(tuple(c['success_ci95']))
        pct = c['clearance_percentiles']
        assert p.clearance == pytest.approx((pct['p5'], pct['p50'], pct['p95']))
    png = tmp_path / 'sweep.png'
    plot = subprocess.run([SIM, 'plot', str(out), '-o', str(png)], capture_output=True, text=True, timeout=120)
    assert plot.returncode == 0, plot.stderr
    assert png.stat().st_size > 10_000


def _write(path: Path, params: list[str], rows: list[tuple]) -> Path:
    """A batch CSV: ``rows`` of (combination, values of ``params``, outcome, clearance)."""
    head = list(ROW_FIELDS[:4]) + params + list(ROW_FIELDS[4:])
    with open(path, 'w', newline='', encoding='utf-8') as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for k, (combo, values, outcome, clearance) in enumerate(rows):
            rest = {'outcome': outcome, 'clearance': clearance, 'completed': 'true',
                    'collision': str(outcome == 'collision').lower()}
            w.writerow([k, combo, k, k, *values] + [rest.get(f, 0) for f in ROW_FIELDS[4:]])
    return path


def test_success_falls_with_the_swept_value_and_a_second_field_makes_a_series_each(tmp_path):
    rows = []
    for combo, (threshold, mode) in enumerate([(0.1, 'a'), (0.5, 'a'), (0.1, 'b'), (0.5, 'b')]):
        ok = {0.1: 9, 0.5: 3}[threshold] - (mode == 'b')
        rows += [(combo, (threshold, mode), 'success' if i < ok else 'collision', 1.0 + i) for i in range(10)]
    rows.append((0, (0.1, 'a'), 'failed', 'nan'))  # a run-batch failure is no trial
    series = sweep_series(read_batch_csv(_write(tmp_path / 'b.csv', ['det.threshold', 'x.mode'], rows)))
    assert list(series) == ['mode=a', 'mode=b']
    a, b = series['mode=a'], series['mode=b']
    assert [(p.x, p.trials, p.successes) for p in a] == [(0.1, 10, 9), (0.5, 10, 3)]
    assert [p.successes for p in b] == [8, 2]
    assert a[1].ci == wilson(3, 10) and a[0].rate > a[1].rate
    assert a[0].clearance == (1.0, 5.0, 10.0)  # empirical percentiles, as the batch summary's
    by_mode = sweep_series(read_batch_csv(tmp_path / 'b.csv'), 'x.mode')  # the other field on x
    assert list(by_mode) == ['threshold=0.1', 'threshold=0.5']
    assert [p.label for p in by_mode['threshold=0.1']] == ['a', 'b']


def test_what_cannot_be_drawn_is_refused_naming_the_file(tmp_path):
    one = _write(tmp_path / 'one.csv', ['k'], [(0, (1.0,), 'success', 2.0)])
    with pytest.raises(SweepError, match=r'one\.csv: no swept parameter varies'):
        sweep_series(read_batch_csv(one))
    two = _write(tmp_path / 'two.csv', ['k'], [(0, (1.0,), 'success', 2.0), (1, (2.0,), 'success', 2.0)])
    with pytest.raises(SweepError, match=r'two\.csv: --x nope: not a swept column \(swept: k\)'):
        sweep_series(read_batch_csv(two), 'nope')
    three = _write(tmp_path / 'three.csv', ['a', 'b', 'c'],
                   [(i, (i, i % 2, i // 2), 'success', 1.0) for i in range(4)])
    with pytest.raises(SweepError, match='3 swept parameters vary'):
        sweep_series(read_batch_csv(three))
    proc = subprocess.run([SIM, 'plot', str(two), '--x', 'nope', '-o', str(tmp_path / 'x.png')],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and 'not a swept column' in proc.stderr
    nan = sweep_series(read_batch_csv(_write(tmp_path / 'nan.csv', ['k'], [
        (0, (1.0,), 'success', 'nan'), (1, (2.0,), 'success', 3.0)])))['']
    assert all(math.isnan(v) for v in nan[0].clearance) and nan[1].clearance[1] == 3.0
