"""What ``remus-sim metrics`` and ``remus-sim compare`` print, value by value, for runs whose numbers
are known from the in-process runner."""
import json
import math
import re

import pytest
from numpy.testing import assert_allclose

from remus_mission.analysis.episodes import avoidance_episodes
from remus_mission.analysis.runs import run_from_log, run_metrics
from remus_mission.cli import main as cli
from remus_mission.metrics import RunMetrics
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario

NAME = 'single_point_off_path'
LOOK_AHEAD = 'autopilot.guidance.look_ahead=12'


@pytest.fixture(scope='module')
def csv_runs(tmp_path_factory):
    """Two CSV runs written by remus-sim local: the scenario as is, and with look_ahead 12 m."""
    folder = tmp_path_factory.mktemp('runs')
    a, b = folder / 'a.csv', folder / 'b.csv'
    assert cli(['local', NAME, '--out', str(a)]) == 0
    assert cli(['local', NAME, '--set', LOOK_AHEAD, '--out', str(b)]) == 0
    return a, b


def known(overrides=None) -> RunMetrics:
    s = load_scenario(find_scenario(NAME), overrides or {})
    return run_metrics(run_from_log(s, run(compile_scenario(s))))


def test_metrics_json_gives_the_in_process_runs_numbers_exactly(csv_runs, capsys):
    capsys.readouterr()
    assert cli(['metrics', str(csv_runs[0]), '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    m = known()
    assert (doc['source'], doc['scenario'], doc['mode']) == (str(csv_runs[0]), NAME, 'corrected')
    assert doc['completed'] is True and doc['collision'] is False
    assert doc['waypoints'] == [{'index': i, 'time': t} for i, t in m.waypoints] and len(doc['waypoints']) == 4
    for key in ('mission_time', 'duration', 'path_length', 'min_clearance', 'saturated_fraction',
                'saturated_time', 'psi_oa_max_time', 'psi_oa_active_time', 'psi_oa_first_time'):
        assert_allclose(doc[key], getattr(m, key), rtol=0, atol=0, err_msg=key)  # 17 digits round-trip
    assert_allclose(doc['psi_oa_max_deg'], math.degrees(m.psi_oa_max), rtol=0, atol=0)
    assert_allclose(doc['psi_oa_mean_deg'], math.degrees(m.psi_oa_mean), rtol=0, atol=0)
    assert_allclose(doc['cte_max'], m.cte_max, rtol=0, atol=0)
    assert (doc['rudder_reversals'], doc['rudder_reversals_deadband'], doc['psi_oa_episodes']) == (
        m.rudder_reversals, m.rudder_reversals_deadband, m.psi_oa_episodes)
    assert doc['psi_oa_episodes'] == 1 and doc['nearest_obstacle'] == 'point off path'


def test_metrics_text_prints_the_in_process_runs_numbers_to_their_printed_digits(csv_runs, capsys):
    capsys.readouterr()
    assert cli(['metrics', str(csv_runs[0])]) == 0
    text = capsys.readouterr().out
    m = known()

    def number(pattern):
        found = re.search(pattern, text)
        assert found, (pattern, text)
        return float(found[1])
    assert text.startswith(f'run {csv_runs[0]}\nscenario {NAME} (corrected mode)\n')
    assert_allclose(number(r'outcome: completed in ([\d.]+) s'), m.mission_time, rtol=0, atol=5e-5)
    assert 'waypoints reached: 4 of 4' in text
    for i, t in m.waypoints:
        assert_allclose(number(rf'waypoint {i}: ([\d.]+) s'), t, rtol=0, atol=5e-5)
    assert_allclose(number(r'path length: ([\d.]+) m'), m.path_length, rtol=0, atol=0.05)
    assert_allclose(number(r'clearance to point off path: ([\d.]+) m'), m.clearance[0], rtol=0, atol=5e-4)
    assert_allclose(number(r'minimum clearance: ([\d.]+) m \(point off path\)'), m.min_clearance, rtol=0, atol=5e-4)
    assert_allclose(number(r'leg 1: cross-track max ([\d.]+) m'), m.cte_max[1], rtol=0, atol=5e-3)
    assert_allclose(number(r'leg 2: cross-track max [\d.]+ m, rms ([\d.]+) m'), m.cte_rms[2], rtol=0, atol=5e-3)
    assert int(number(r'rudder reversals: (\d+)')) == m.rudder_reversals
    assert int(number(r'outside a 6e-05 deg deadband: (\d+)')) == m.rudder_reversals_deadband
    assert_allclose(number(r'rudder saturated: ([\d.]+) %'), 100 * m.saturated_fraction, rtol=0, atol=0.05)
    assert_allclose(number(r'time at rudder saturation: ([\d.]+) s'), m.saturated_time, rtol=0, atol=5e-3)
    assert_allclose(number(r'max \|psi_oa\|: ([\d.]+) deg'), math.degrees(m.psi_oa_max), rtol=0, atol=5e-3)
    assert_allclose(number(r'psi_oa: active ([\d.]+) s in 1 episode'), m.psi_oa_active_time, rtol=0, atol=5e-3)
    assert_allclose(number(r'first at ([\d.]+) s'), m.psi_oa_first_time, rtol=0, atol=5e-5)
    assert_allclose(number(r'mean \|psi_oa\| ([\d.]+) deg'), math.degrees(m.psi_oa_mean), rtol=0, atol=5e-3)


def test_compare_json_gives_each_runs_metrics_and_episodes(csv_runs, tmp_path, capsys):
    capsys.readouterr()
    assert cli(['compare', *map(str, csv_runs), '--json', '-o', str(tmp_path / 'c.png')]) == 0
    table = json.loads(capsys.readouterr().out)
    assert (tmp_path / 'c.png').stat().st_size > 0
    runs = []
    for overrides in ({}, {'autopilot': {'guidance': {'look_ahead': 12}}}):
        s = load_scenario(find_scenario(NAME), overrides)
        r = run_from_log(s, run(compile_scenario(s)))
        runs.append((run_metrics(r), avoidance_episodes(r)))
    assert table['runs'] == ['a.csv', 'b.csv']
    rows = {row['name']: row['values'] for row in table['rows']}
    assert rows['completed'] == [True, True] and rows['collision'] == [False, False]
    for k, (m, eps) in enumerate(runs):
        assert rows['mission time'][k] == m.mission_time
        assert rows['path length'][k] == m.path_length
        assert rows['min clearance'][k] == m.min_clearance
        assert rows['avoidance episodes'][k] == len(eps) == 1
        assert rows['first reaction at'][k] == eps[0].start == m.psi_oa_first_time
        assert rows['first reaction range'][k] == eps[0].onset_range
        assert rows['largest avoidance offset'][k] == eps[0].offset
        assert_allclose(rows['max |psi_oa|'][k], math.degrees(m.psi_oa_max), rtol=1e-15)
        assert (rows['rudder reversals'][k], rows['  outside the deadband'][k]) == (
            m.rudder_reversals, m.rudder_reversals_deadband)
        assert rows['time at saturation'][k] == m.saturated_time
        assert table['episodes'][k] == [e.__dict__ for e in eps]
    assert rows['mission time'][0] != rows['mission time'][1]  # the two runs do differ


def test_compare_text_lines_up_the_two_runs_values(csv_runs, tmp_path, capsys):
    capsys.readouterr()
    assert cli(['compare', *map(str, csv_runs), '-o', str(tmp_path / 'c.png')]) == 0
    lines = capsys.readouterr().out.splitlines()
    a, b = known(), known({'autopilot': {'guidance': {'look_ahead': 12}}})
    cells = {line[:28].strip(): line[28:].split() for line in lines[1:]}
    assert lines[0].split() == ['a.csv', 'b.csv'] and lines[-1] == f"figure: {tmp_path / 'c.png'}"
    assert_allclose([float(v) for v in cells['mission time [s]']], [a.mission_time, b.mission_time], atol=5e-4, rtol=0)
    assert_allclose([float(v) for v in cells['min clearance [m]']], [a.min_clearance, b.min_clearance], atol=5e-4, rtol=0)
    assert cells['rudder reversals'] == [str(a.rudder_reversals), str(b.rudder_reversals)]
    assert cells['completed'] == ['yes', 'yes'] and cells['collision'] == ['no', 'no']


def test_a_named_subcommand_imports_its_own_module_alone():
    """``remus-sim local ...`` builds only the local parser (issue 16: every run pays for the
    CLI's imports); ``remus-sim --help`` still lists every subcommand."""
    import subprocess
    import sys
    code = ("import sys; from remus_mission.cli import build_parser, SUBCOMMANDS; "
            "build_parser('local'); "
            "mods = [m for m in SUBCOMMANDS.values() if 'remus_mission.cli.' + m in sys.modules]; "
            "print(','.join(mods))")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == 'local'
    from remus_mission.cli import SUBCOMMANDS, build_parser
    helptext = build_parser().format_help()
    assert all(name in helptext for name in SUBCOMMANDS)


def test_the_live_progress_line_shows_the_realtime_health_so_far(tmp_path):
    """``remus-sim run`` shows the dynamics' running realtime summary on its progress line."""
    import io
    import json as _json
    from remus_mission.cli.run import _progress_printer, health_line
    assert health_line(tmp_path) == ''  # lockstep: no realtime.json
    (tmp_path / 'realtime.json').write_text(_json.dumps(
        {'lateness_ms': {'p50': 0.4, 'p99': 2.25, 'max': 9.0}, 'held_steps': 3, 'late_steps': 1}))
    out = io.StringIO()
    _progress_printer(out, tmp_path)({'t': 10.0, 'waypoint': 0, 'waypoints': 4}, 2.0)
    assert 'lateness p99 2.2 ms, 3 held, 1 late' in out.getvalue() and '5.0x real time' in out.getvalue()
    (tmp_path / 'realtime.json').write_text('{"lateness_ms": ')  # caught mid-write: no health
    assert health_line(tmp_path) == ''
