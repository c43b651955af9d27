"""The four 3-D scenarios through remus-sim local, the CSV and metrics path, the refusals of the
planar-only commands, and every bad 3-D input as one line naming the file and the field."""
import contextlib
import csv
import io
import json
import shutil
import textwrap

import numpy as np
import pytest

from remus_mission.cli import main as cli_main
from remus_mission.results import read_csv
from remus_mission.runner3d import COLUMNS3D
from remus_mission.scenario import (builtin_scenarios, find_scenario, load_scenario,
                                    resolved_mapping)

SCENARIOS_3D = ['seamount_crossing', 'mixed_height_field', 'terrain_following', 'depth_change']


def _json(capsys, argv):
    code = cli_main(argv)
    return code, json.loads(capsys.readouterr().out)


def test_the_four_3d_scenarios_ship_and_are_the_only_vertical_ones():
    vertical = {n for n, p in builtin_scenarios().items() if load_scenario(p).vertical}
    assert vertical == set(SCENARIOS_3D)


@pytest.fixture(scope='module')
def seamount(tmp_path_factory):
    """One ``local seamount_crossing --json --out run.csv`` (4 s, the slowest 3-D scenario),
    shared by the tests that read its exit code, summary or CSV: (code, summary, csv path)."""
    out = tmp_path_factory.mktemp('seamount') / 'run.csv'
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = cli_main(['local', 'seamount_crossing', '--json', '--out', str(out)])
    return code, json.loads(buf.getvalue()), out


@pytest.mark.parametrize('name', SCENARIOS_3D)
def test_a_3d_scenario_completes_through_local_without_collision(name, capsys, request):
    if name == 'seamount_crossing':
        code, doc, _ = request.getfixturevalue('seamount')
    else:
        code, doc = _json(capsys, ['local', name, '--json'])
    assert code == 0
    assert doc['completed'] and not doc['collision'] and doc['vertical']
    s = load_scenario(find_scenario(name))
    assert [w['index'] for w in doc['waypoints']] == list(range(len(s.waypoints)))
    assert len(doc['depth_error_max']) == len(s.waypoints)
    if doc['seabed_clearance'] is not None:
        assert doc['seabed_clearance'] > 1.0
    if doc['min_clearance'] is not None:
        assert doc['min_clearance'] > 0.5


def test_seamount_crossing_reports_altitude_pitch_and_depth_error_per_leg(capsys, seamount):
    code, doc, csv = seamount
    assert code == 0
    assert 4.0 < doc['min_altitude'] < 6.0  # the altitude command is 6 m
    assert 5.0 < doc['max_pitch_deg'] < 16.0
    assert doc['max_pitch'] == pytest.approx(np.radians(doc['max_pitch_deg']))
    assert len(doc['depth_error_max']) == 3 and all(e < 2.0 for e in doc['depth_error_max'])
    assert doc['min_depth'] < 12.0  # it climbed over the 16 m top
    text = cli_main(['metrics', str(csv)])  # the text summary, from the run's CSV
    out = capsys.readouterr().out
    assert text == 0 and 'min altitude:' in out and 'max |pitch|:' in out
    assert 'leg 2: depth error max' in out


def test_mixed_height_field_goes_over_the_low_boxes_and_around_the_pile(capsys):
    _, doc = _json(capsys, ['local', 'mixed_height_field', '--json'])
    assert doc['over_time'] > 10.0 and doc['around_time'] > 5.0
    assert doc['psi_oa_max_deg'] > 5.0  # turned for the pile
    assert doc['min_depth'] < 10.0  # climbed above the boxes' tops (10 and 9.5 m)


def test_metrics_of_a_3d_csv_equal_local(tmp_path, capsys):
    out = tmp_path / 'run.csv'
    code, local = _json(capsys, ['local', 'mixed_height_field', '--json', '--out', str(out)])
    cols = read_csv(out)
    assert list(cols) == list(COLUMNS3D)
    code, again = _json(capsys, ['metrics', str(out), '--json'])
    assert code == 0
    again.pop('source')
    assert again == local
    assert cli_main(['metrics', str(out)]) == 0
    assert 'max |pitch|' in capsys.readouterr().out


def test_a_grid_seabed_scenario_round_trips_through_its_sidecar(capsys, seamount):
    _, local, out = seamount
    side = load_scenario(out.with_name('run.scenario.yaml'))
    assert side.vertical and side.world.seabed is not None
    _, again = _json(capsys, ['metrics', str(out), '--json'])
    assert again['min_altitude'] == local['min_altitude']
    assert again['depth_error_max'] == local['depth_error_max']


def test_a_planar_scenario_resolves_as_before_without_3d_keys():
    m = resolved_mapping(load_scenario(find_scenario('appendix_a')))
    assert 'vertical' not in m and 'seabed' not in m and 'depth' not in m['start']
    assert set(m['waypoints'][0]) == {'north', 'east', 'watch_radius'}


def test_batch_takes_a_3d_scenario_and_its_rows_are_locals_summary(capsys, tmp_path):
    """``--field none``: every row is the scenario itself, run by the 3-D batch core; its row
    carries the planar columns and the 3-D ones, as ``local``'s summary gives them."""
    out = tmp_path / 'rows.csv'
    assert cli_main(['batch', 'mixed_height_field', '--runs', '2', '--field', 'none',
                     '--workers', '1', '--no-progress', '--out', str(out)]) == 0
    capsys.readouterr()
    code, local = _json(capsys, ['local', 'mixed_height_field', '--json'])
    assert code == 0
    with open(out, newline='') as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2
    for row in rows:
        assert row['outcome'] == 'success' and row['completed'] == 'true'
        assert row['collision'] == str(local['collision']).lower()
        assert float(row['mission_time']) == local['mission_time']
        assert int(row['waypoints_reached']) == local['waypoint_count']
        for key, want in (('clearance', local['min_clearance']),
                          ('min_altitude', local['min_altitude']),
                          ('seabed_clearance', local['seabed_clearance']),
                          ('max_pitch_deg', local['max_pitch_deg']),
                          ('depth_error_max', max(local['depth_error_max'])),
                          ('path_length', local['path_length']),
                          ('over_time', local['over_time']),
                          ('around_time', local['around_time'])):
            assert float(row[key]) == pytest.approx(want, abs=1e-9), key
        assert int(row['rudder_reversals_deadband']) == local['rudder_reversals_deadband']
        assert int(row['stern_plane_reversals_deadband']) == local['stern_plane_reversals_deadband']


def test_plot_of_a_3d_run_has_the_depth_profile(tmp_path, capsys, seamount):
    pytest.importorskip('matplotlib')
    out = tmp_path / 'run.csv'
    shutil.copy(seamount[2], out)
    shutil.copy(seamount[2].with_name('run.scenario.yaml'), tmp_path)
    assert cli_main(['plot', str(out), '--kind', 'profile', '-o', str(tmp_path / 'p.png')]) == 0
    assert cli_main(['plot', str(out)]) == 0
    assert (tmp_path / 'p.png').stat().st_size > 0 and (tmp_path / 'run.png').exists()
    capsys.readouterr()
    planar = tmp_path / 'planar.csv'
    assert cli_main(['local', 'single_point_on_path', '--out', str(planar)]) == 0
    assert cli_main(['plot', str(planar), '--kind', 'profile']) == 2
    assert 'needs a 3-D run' in capsys.readouterr().err


BASE = """\
name: bad
vertical: true
start: {north: 0.0, east: 0.0, psi_deg: 0.0, depth: 5.0}
autopilot: {depth: {enabled: true}}
sonar: {fan3d: {enabled: true}, max_range: 20.0}
"""
WAYPOINTS = "waypoints: [{north: 50.0, east: 0.0, depth: 6.0}]\n"
GRID = """ncols 3
nrows 3
xllcenter -30.0
yllcenter -30.0
cellsize 50.0
30 30 30
30 30 30
30 30 30
"""


@pytest.mark.parametrize('body, files, where, what', [
    (WAYPOINTS + 'seabed: {grid: none.asc}\n', {}, 'seabed.grid', 'no such bathymetry file'),
    (WAYPOINTS + 'seabed: {grid: b.asc}\n', {'b.asc': GRID.replace('30 30 30\n', '30 30\n', 1)},
     'line 6', 'expected ncols = 3 values, got 2'),
    (WAYPOINTS + 'seabed: {grid: b.asc}\n', {'b.asc': GRID.replace('30 30 30\n', '30 nan 30\n', 1)},
     'line 6, column 2', 'non-finite'),
    ("waypoints: [{north: 90.0, east: 0.0}]\nseabed: {grid: b.asc}\n", {'b.asc': GRID},
     'seabed.grid', 'does not cover the waypoints'),
    (WAYPOINTS + 'obstacles: [{shape: box, north: 20, east: 0, width: 2, length: 2, top: 12, bottom: 10}]\n',
     {}, 'obstacles[0].top', 'is not above bottom'),
    ("waypoints: [{north: 50.0, east: 0.0, depth: 31.0}]\nseabed: {flat: 30.0}\n", {},
     'waypoints[0].depth', 'at or below the seabed'),
    ("waypoints: [{north: 50.0, east: 0.0, depth: 6.0, speed: 3.5}]\n", {},
     'waypoints[0].speed', "outside the vehicle's speed range 0.5..2.5 m/s"),
    ("waypoints: [{north: 50.0, east: 0.0, depth: 6.0, altitude: 2.0}]\n", {},
     'waypoints[0]', 'a depth or an altitude, not both'),
])
def test_a_bad_3d_input_is_one_line_naming_the_file_and_field(tmp_path, capsys, body, files,
                                                              where, what):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    path = tmp_path / 'bad.yaml'
    path.write_text(BASE + body)
    assert cli_main(['local', str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith('remus-sim local: error: ')
    assert where in err and what in err, err
    assert str(path) in err or 'b.asc' in err


@pytest.mark.parametrize('body, field', [
    ("waypoints: [{north: 50.0, east: 0.0, depth: 6.0}]\n", 'waypoints[0].depth'),
    ("waypoints: [[50.0, 0.0]]\nseabed: {flat: 30.0}\n", 'seabed'),
    ("waypoints: [[50.0, 0.0]]\nobstacles: [{shape: point, north: 9, east: 0, depth: 3}]\n",
     'obstacles[0].shape'),
])
def test_3d_keys_in_a_planar_scenario_are_refused(tmp_path, capsys, body, field):
    path = tmp_path / 'flat.yaml'
    path.write_text('name: flat\nstart: {north: 0.0, east: 0.0, psi_deg: 0.0}\n' + body)
    assert cli_main(['local', str(path)]) == 2
    err = capsys.readouterr().err
    assert f'{path}: {field}: needs vertical: true' in err


@pytest.mark.parametrize('block, field', [
    ('autopilot: {depth: {enabled: false}}', 'autopilot.depth.enabled'),
    ('sonar: {fan3d: {enabled: false}}', 'sonar.fan3d.enabled'),
])
def test_vertical_needs_its_blocks(tmp_path, capsys, block, field):
    path = tmp_path / 'v.yaml'
    path.write_text(textwrap.dedent(f"""\
        name: v
        vertical: true
        start: {{north: 0.0, east: 0.0, psi_deg: 0.0, depth: 5.0}}
        waypoints: [[50.0, 0.0]]
        autopilot: {{depth: {{enabled: true}}}}
        sonar: {{fan3d: {{enabled: true}}}}
        """) + block + '\n')
    assert cli_main(['local', str(path)]) == 2
    assert f'{field}: vertical: true needs' in capsys.readouterr().err


def test_a_diverged_runs_csv_is_written_and_read_back(tmp_path):
    """A 3-D run whose state diverged carries NaN in integer columns (``decision``): the log is
    still written, as ``nan``, and read back (it once failed with int(NaN))."""
    import numpy as np
    from remus_mission.results import INT_COLUMNS, read_csv, write_csv
    from remus_mission.runner3d import COLUMNS3D
    name = next(c for c in COLUMNS3D if c in INT_COLUMNS and c != 't')
    data = np.zeros((2, len(COLUMNS3D)))
    data[1, COLUMNS3D.index(name)] = np.nan
    data[0, COLUMNS3D.index(name)] = 2.0
    write_csv(tmp_path / 'x.csv', data, COLUMNS3D)
    cols = read_csv(tmp_path / 'x.csv')
    assert cols[name][0] == 2.0 and np.isnan(cols[name][1])
