"""remus-sim compare on two batch CSVs: success-rate difference with Newcombe's interval,
clearance percentiles, a figure, JSON; run CSVs still take the old path."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from remus_mission.analysis.batch import wilson
from remus_mission.analysis.compare import (compare_batches, is_batch_csv, newcombe,
                                            read_batch_csv)
from remus_mission.cli import main

SWEEP = 'autopilot.guidance.look_ahead=[4,8]'


@pytest.fixture(scope='module')
def batches(tmp_path_factory):
    """Two 30-run batches on the same fields, the second with a smaller largest avoidance heading."""
    d = tmp_path_factory.mktemp('batches')
    a, b = d / 'a.csv', d / 'b.csv'
    common = ['batch', 'single_point_on_path', '--runs', '30', '--seed', '3', '--sweep', SWEEP,
              '--workers', '1', '--no-progress']
    assert main([*common, '--out', str(a)]) == 0
    assert main([*common, '--set', 'autopilot.avoidance.max_heading_deg=25', '--out', str(b)]) == 0
    return a, b


def test_newcombe_matches_the_published_example():
    # Newcombe (1998), Table II, example (a): 56/70 vs 48/80, method 10: 0.0524 to 0.3339
    d, lo, hi = newcombe(48, 80, 56, 70)
    assert d == pytest.approx(0.2)
    assert lo == pytest.approx(0.0524, abs=1e-4) and hi == pytest.approx(0.3339, abs=1e-4)


def test_newcombe_is_nan_for_an_empty_batch_and_zero_for_equal_ones():
    assert all(math.isnan(v) for v in newcombe(0, 0, 3, 10))
    d, lo, hi = newcombe(7, 10, 7, 10)
    assert d == 0.0 and lo < 0.0 < hi


def test_batch_csvs_are_told_from_run_csvs_by_their_header(batches, tmp_path):
    run = tmp_path / 'run.csv'
    assert main(['local', 'single_point_on_path', '--out', str(run)]) == 0
    assert is_batch_csv(batches[0]) and not is_batch_csv(run)
    assert not is_batch_csv(tmp_path / 'missing.csv')


def test_the_comparison_gives_each_combination_its_rates_difference_and_clearances(batches, tmp_path, capsys):
    a, b = batches
    assert main(['compare', str(a), str(b), '--json', '-o', str(tmp_path / 'ab.png')]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc['matched_by'] == 'parameters' and len(doc['combinations']) == 2
    ta, tb = read_batch_csv(a), read_batch_csv(b)
    for row in doc['combinations']:
        ca, cb = row['combination']
        assert row['params'] == {'autopilot.guidance.look_ahead': ta.combos[ca][0]}
        for side, table, c in (('a', ta, ca), ('b', tb, cb)):
            outs = table.outcomes[c]
            ok = outs.count('success')
            assert row[side]['runs'] == len(outs) == 30 and row[side]['successes'] == ok
            assert row[side]['success_ci95'] == pytest.approx(list(wilson(ok, 30)))
            clear = np.array(table.clearance[c])
            assert row[side]['clearance_percentiles']['p50'] == float(
                np.percentile(clear, 50, method='inverted_cdf'))
            assert row[side]['clearance_min'] == clear.min()
        d, lo, hi = newcombe(row['a']['successes'], 30, row['b']['successes'], 30)
        assert row['success_difference'] == d and row['difference_ci95'] == [lo, hi]
    assert (tmp_path / 'ab.png').stat().st_size > 10_000
    # the smaller avoidance heading changes something the comparison shows
    assert any(r['a']['clearance_percentiles'] != r['b']['clearance_percentiles']
               for r in doc['combinations'])


def test_the_text_comparison_has_a_line_per_combination(batches, tmp_path, capsys):
    a, b = batches
    assert main(['compare', str(a), str(b), '-o', str(tmp_path / 'ab.png')]) == 0
    out = capsys.readouterr().out
    assert 'look_ahead=4' in out and 'look_ahead=8' in out and 'B - A' in out
    assert f"figure: {tmp_path / 'ab.png'}" in out


def test_a_batch_and_a_run_csv_together_are_refused(batches, tmp_path, capsys):
    run = tmp_path / 'run.csv'
    assert main(['local', 'single_point_on_path', '--out', str(run)]) == 0
    capsys.readouterr()
    assert main(['compare', str(batches[0]), str(run), '-o', str(tmp_path / 'x.png')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'compare takes two batch CSVs' in err and '(run)' in err


def test_batches_without_a_common_combination_are_refused(batches, tmp_path, capsys):
    other = tmp_path / 'other.csv'
    assert main(['batch', 'single_point_on_path', '--runs', '2', '--sweep',
                 'autopilot.guidance.look_ahead=[5]', '--workers', '1', '--no-progress',
                 '--out', str(other)]) == 0
    capsys.readouterr()
    assert main(['compare', str(batches[0]), str(other), '-o', str(tmp_path / 'x.png')]) == 2
    assert 'no parameter combination in common' in capsys.readouterr().err


def test_two_run_csvs_still_compare_as_runs(tmp_path, capsys):
    a, b = tmp_path / 'a.csv', tmp_path / 'b.csv'
    assert main(['local', 'single_point_on_path', '--out', str(a)]) == 0
    assert main(['local', 'single_point_off_path', '--out', str(b)]) == 0
    capsys.readouterr()
    assert main(['compare', str(a), str(b), '--json', '-o', str(tmp_path / 'ab.png')]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc['runs'] == ['a', 'b'] or len(doc['runs']) == 2
    assert any(r['name'] == 'min clearance' for r in doc['rows'])
