"""Every Chapter V scenario in both modes, and the thesis mode against the Octave reference run."""
import json
import math

import numpy as np
import pytest

from remus_mission.cli import main as cli_main
from remus_mission.results import read_csv, summarize
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import builtin_scenarios, find_scenario, load_scenario

CHAPTER_V = ['single_point_on_path', 'single_point_off_path', 'figure_eight',
             'multiple_single_points', 'appendix_a', 'alternate_range_weighting']


def _run(name, mode):
    s = load_scenario(find_scenario(name), {'mode': mode})
    log = run(compile_scenario(s))
    return s, log, summarize(s, log)


def test_every_chapter_v_run_ships_as_a_builtin_scenario():
    assert set(CHAPTER_V) <= set(builtin_scenarios())


@pytest.mark.parametrize('mode', ['thesis', 'corrected'])
@pytest.mark.parametrize('name', CHAPTER_V)
def test_chapter_v_scenario_reaches_every_waypoint_without_collision(name, mode):
    s, log, m = _run(name, mode)
    assert log.completed
    assert [i for i, _ in m.waypoints] == list(range(len(s.waypoints)))
    assert not m.collision
    assert m.min_clearance > 1.0


def test_thesis_mode_reproduces_the_octave_run_of_appendix_a_to_the_step():
    # GNU Octave 7.3 running Appendix A unchanged (reference figures of the issue).
    _, log, m = _run('appendix_a', 'thesis')
    assert [t for _, t in m.waypoints] == [34.375, 162.4375, 170.1875, 297.625, 305.375, 433.0, 433.0625]
    assert [round(c, 3) for c in m.clearance] == [2.187, 1.969, 3.310]
    assert m.rudder_reversals == 76
    assert round(100 * m.saturated_fraction, 1) == 10.6
    assert round(math.degrees(m.psi_oa_max), 2) == 27.25
    assert m.psi_oa_max_time == 80.75


def test_corrected_mode_differs_from_thesis_mode():
    _, _, thesis = _run('appendix_a', 'thesis')
    _, _, corrected = _run('appendix_a', 'corrected')
    assert thesis.waypoints != corrected.waypoints


def test_runs_are_bit_identical_when_repeated():
    a = run(compile_scenario(load_scenario(find_scenario('appendix_a'))))
    b = run(compile_scenario(load_scenario(find_scenario('appendix_a'))))
    assert np.array_equal(a.data, b.data)


def test_alternate_weighting_keeps_more_clearance_from_the_first_obstacle():
    # Chapter V.B: the (15, 40) m breakpoints react earlier with a larger offset.
    _, _, base = _run('appendix_a', 'thesis')
    _, _, alt = _run('alternate_range_weighting', 'thesis')
    assert alt.clearance[0] > base.clearance[0] + 0.5


def test_local_writes_the_csv_with_the_initial_state_first(tmp_path, capsys):
    out = tmp_path / 'run.csv'
    assert cli_main(['local', '--out', str(out), '--json']) == 0
    summary = json.loads(capsys.readouterr().out)
    for key in ('mission_time', 'waypoints', 'clearance', 'min_clearance', 'collision', 'cte_max',
                'cte_rms', 'rudder_reversals', 'saturated_fraction'):
        assert key in summary
    header = out.read_text().splitlines()[0]
    assert header.startswith('t,north,east,psi,v,r,rudder,psi_oa,waypoint')
    cols = read_csv(out)
    assert (cols['t'][0], cols['north'][0], cols['east'][0]) == (0.0, -50.0, 10.0)
    assert cols['psi'][0] == math.radians(50.0)
    assert cols['t'][-1] == summary['mission_time']
    assert np.all(np.diff(cols['t']) == 0.0625)


def test_local_refuses_to_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / 'run.csv'
    out.write_text('keep me')
    assert cli_main(['local', '--out', str(out)]) == 2
    assert 'exists (use --force' in capsys.readouterr().err
    assert out.read_text() == 'keep me'


def test_scenarios_lists_the_builtins(capsys):
    assert cli_main(['scenarios']) == 0
    listed = capsys.readouterr().out
    for name in CHAPTER_V:
        assert name in listed


def test_unwrapped_appendix_bearing_misses_an_obstacle_once_the_heading_passes_180_deg():
    _, _, thesis = _run('figure_eight_reversed', 'thesis')
    _, _, corrected = _run('figure_eight_reversed', 'corrected')
    s = load_scenario(find_scenario('figure_eight_reversed'),
                      {'mode': 'thesis', 'sonar': {'wrap_bearing': True}})
    wrapped = summarize(s, run(compile_scenario(s)))
    assert thesis.collision and thesis.clearance[2] < 0.1
    assert not corrected.collision and not wrapped.collision
    assert wrapped.clearance[2] > 2.0
