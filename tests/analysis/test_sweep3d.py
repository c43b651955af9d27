"""``remus-sim batch --sweep`` over diving parameters on a 3-D scenario (issue 11, item 8).

A sweep key is a dotted scenario field, so in 3-D it reaches the vehicle's diving coefficients
(``vehicle.diving.*``), the fins (``vehicle.fins.*``), the depth law (``autopilot.depth.*``) and
the 3-D sonar (``sonar.fan3d.*``). Here the first dive of ``depth_change`` (5 -> 10 m, its first
45 s) is swept over the stern-plane moment M_uuds (the fin's authority: the plant, and the depth
law's gains placed on it) and the depth law's pitch limit, with the scenario's own (empty) field.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from remus_mission.cli import main as cli_main
from remus_mission.results import summarize3d
from remus_mission.runner3d import compile_scenario3d, run3d
from remus_mission.scenario import find_scenario, load_scenario

SCENARIO = 'depth_change'
DURATION = 45.0  # s: the first dive and the hold at 10 m, not the whole box
M_UUDS = (-4.0, -6.15, -9.0)  # kg/rad; Prestero's -6.15 in the middle
PITCH_LIMIT_DEG = (6.0, 10.0, 15.0)  # the shipped 15 deg last


@pytest.fixture(scope='module')
def rows(tmp_path_factory) -> list[dict[str, str]]:
    """The 3 x 3 sweep's rows, one run per combination (M_uuds slowest)."""
    out = tmp_path_factory.mktemp('sweep3d') / 'rows.csv'
    code = cli_main(['batch', SCENARIO, '--field', 'none', '--runs', '1', '--workers', '1',
                     '--no-progress', '--set', f'duration={DURATION}',
                     '--sweep', f'vehicle.diving.M_uuds={list(M_UUDS)}',
                     '--sweep', f'autopilot.depth.pitch_limit_deg={list(PITCH_LIMIT_DEG)}',
                     '--out', str(out)])
    assert code == 0
    with open(out, newline='') as fh:
        return list(csv.DictReader(fh))


def _grid(rows: list[dict[str, str]], column: str) -> list[list[float]]:
    """``column`` as [M_uuds index][pitch limit index], checking each row's swept values."""
    grid = [[math.nan] * len(PITCH_LIMIT_DEG) for _ in M_UUDS]
    for row in rows:
        i = M_UUDS.index(float(row['vehicle.diving.M_uuds']))
        j = PITCH_LIMIT_DEG.index(float(row['autopilot.depth.pitch_limit_deg']))
        assert int(row['combination']) == i * len(PITCH_LIMIT_DEG) + j
        grid[i][j] = float(row[column])
    return grid


def test_the_sweep_gives_one_3d_row_per_combination(rows):
    assert len(rows) == len(M_UUDS) * len(PITCH_LIMIT_DEG)
    for row in rows:
        assert row['steps'] == str(int(DURATION / 0.0625) + 1)
        assert math.isfinite(float(row['max_pitch_deg'])) and math.isfinite(float(row['depth_error_max']))
        assert float(row['max_depth']) == pytest.approx(10.0, abs=0.01)  # every run reached 10 m


def test_the_peak_pitch_grows_with_the_depth_laws_pitch_limit(rows):
    """The limit bounds the sliding surface's pitch: the dive pitches to just over it."""
    for i, line in enumerate(_grid(rows, 'max_pitch_deg')):
        assert line == sorted(line) and len(set(line)) == len(line), M_UUDS[i]
        for limit, pitch in zip(PITCH_LIMIT_DEG, line):
            assert limit < pitch < 1.1 * limit


def test_a_stronger_stern_plane_overshoots_the_pitch_limit_less(rows):
    """More fin moment per radian (|M_uuds| up) holds the pitch closer to the limit, for every
    limit: the swept coefficient reached the plant of each run."""
    grid = _grid(rows, 'max_pitch_deg')
    for j, limit in enumerate(PITCH_LIMIT_DEG):
        column = [grid[i][j] for i in range(len(M_UUDS))]
        assert column == sorted(column, reverse=True) and len(set(column)) == len(column), limit
    errors = _grid(rows, 'depth_error_rms')
    assert len({e for line in errors for e in line}) == len(M_UUDS) * len(PITCH_LIMIT_DEG)


def _largest(per_leg: list[float | None]) -> float:
    """The batch row's figure of a per-leg list: its largest over the legs met (None: not met)."""
    return max(v for v in per_leg if v is not None)


@pytest.mark.parametrize('m_uuds, limit', [(-9.0, 10.0), (-4.0, 6.0)])
def test_a_swept_row_is_the_3d_runners_summary_for_its_values(rows, m_uuds, limit):
    """The batch core's row equals ``runner3d`` on the scenario with the same two fields set (to
    round-off, as tests/analysis/test_batch_core3d.py holds the two cores)."""
    (row,) = [r for r in rows if float(r['vehicle.diving.M_uuds']) == m_uuds
              and float(r['autopilot.depth.pitch_limit_deg']) == limit]
    s = load_scenario(find_scenario(SCENARIO), {
        'duration': DURATION, 'vehicle': {'diving': {'M_uuds': m_uuds}},
        'autopilot': {'depth': {'pitch_limit_deg': limit}}})
    log = run3d(compile_scenario3d(s))
    local = summarize3d(s, log).as_json()
    assert row['outcome'] == 'timeout' and local['completed'] is False
    assert int(row['steps']) == log.data.shape[0]
    for key, want in (('max_pitch_deg', local['max_pitch_deg']),
                      ('depth_error_max', _largest(local['depth_error_max'])),
                      ('depth_error_rms', _largest(local['depth_error_rms'])),
                      ('min_depth', local['min_depth']), ('max_depth', local['max_depth']),
                      ('stern_plane_saturated_time', local['stern_plane_saturated_time']),
                      ('path_length', local['path_length'])):
        assert float(row[key]) == pytest.approx(want, abs=1e-9), key
    assert int(row['stern_plane_reversals_deadband']) == local['stern_plane_reversals_deadband']
    assert int(row['rudder_reversals_deadband']) == local['rudder_reversals_deadband']


def test_a_diving_key_the_vehicle_does_not_have_is_refused_in_one_line(tmp_path, capsys):
    code = cli_main(['batch', SCENARIO, '--field', 'none', '--runs', '1', '--no-progress',
                     '--sweep', 'vehicle.diving.M_uds=[-4,-6]', '--out', str(tmp_path / 'r.csv')])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert 'vehicle.diving.M_uds: unknown key' in err[0] and 'M_uuds' in err[0]
    assert not (tmp_path / 'r.csv').exists()
