"""Bad scenario and vehicle files: one line naming the file, the field and what was expected; exit 2."""
import subprocess
import sys
import textwrap

import pytest

from remus_mission.cli import main as cli_main

GOOD = textwrap.dedent('''\
    name: t
    start: {north: 0.0, east: 0.0, psi_deg: 0.0}
    waypoints: [[100.0, 0.0]]
''')


@pytest.mark.parametrize('text, field, expected', [
    (GOOD.replace('name: t\n', ''), 'name', 'missing'),
    (GOOD.replace('psi_deg: 0.0', 'psi_deg: north'), 'start.psi_deg', 'expected a finite number'),
    (GOOD.replace('psi_deg: 0.0', 'psi_deg: .nan'), 'start.psi_deg', 'expected a finite number'),
    (GOOD.replace('[[100.0, 0.0]]', '[]'), 'waypoints', 'at least one waypoint'),
    (GOOD + 'speed: 2.0\n', 'speed', 'unknown key (expected one of: autopilot, current, '),
    (GOOD.replace('[[100.0, 0.0]]', '[[100.0, 0.0], [41.0]]'), 'waypoints[1]',
     'expected [north, east] or {north: .., east: ..}, got a list of 1: [41.0]'),
    (GOOD + 'vehicle_file: nosuch.yaml\n', 'vehicle_file', 'nosuch.yaml: cannot read file'),
    (GOOD + 'autopilot: {guidance: {look_ahead: nine}}\n', 'autopilot.guidance.look_ahead',
     'expected a finite number'),
    (GOOD + 'sonar: {max_range: -1.0}\n', 'sonar', 'max_range must be > 0'),
    (GOOD + 'vehicle: {hydrodynamics: {N_r: null}}\n', 'vehicle.hydrodynamics.N_r', 'expected a finite number'),
    (GOOD + 'mode: fancy\n', 'mode', "expected one of"),
    (GOOD + 'obstacles: [{north: 1.0}]\n', 'obstacles', 'either north and east'),
    ('- just\n- a list\n', '', 'expected a mapping'),
    ('name: [unclosed\n', '', 'not valid YAML'),
])
def test_bad_scenario_gives_one_line_naming_file_and_field(tmp_path, capsys, text, field, expected):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    assert cli_main(['local', str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert str(path) in err
    assert f': {field}' in err or not field
    assert expected in err


def test_bad_vehicle_file_is_named(tmp_path, capsys):
    vehicle = tmp_path / 'vehicle.yaml'
    vehicle.write_text('name: x\nweight: 299.0\n')
    scen = tmp_path / 's.yaml'
    scen.write_text(GOOD + 'vehicle_file: vehicle.yaml\n')
    assert cli_main(['local', str(scen)]) == 2
    err = capsys.readouterr().err
    assert 'vehicle.yaml' in err and 'missing' in err


def test_missing_scenario_file_exits_2_without_traceback(tmp_path):
    proc = subprocess.run([sys.executable, '-m', 'remus_mission.cli', 'local', str(tmp_path / 'nope.yaml')],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert 'Traceback' not in proc.stderr
    assert 'no such scenario file' in proc.stderr


@pytest.mark.parametrize('written', ['off', 'no', 'false', "'off'"])
def test_an_unquoted_off_is_the_choice_off_not_a_boolean(tmp_path, written):
    from remus_mission.scenario import load_scenario
    path = tmp_path / 'off.yaml'
    path.write_text(GOOD + f'autopilot: {{avoidance: {{increase_weight: {written}}}}}\n')
    assert load_scenario(path).autopilot.avoidance.increase_weight == 'off'
    path.write_text(GOOD + 'autopilot: {avoidance: {increase_weight: on}}\n')  # not a choice
    with pytest.raises(ValueError, match="increase_weight: expected one of 'off', 'appendix', got bool True"):
        load_scenario(path)


@pytest.mark.parametrize('setting, says', [
    ('autopilot.avoidance.increase_weight=bad',
     "error: --set autopilot.avoidance.increase_weight: expected one of 'off', 'appendix', got str 'bad'"),
    ('autopilot.guidance.look_ahead=-1',
     'error: --set autopilot.guidance.look_ahead: autopilot.guidance: look_ahead must be > 0'),
])
def test_a_bad_set_value_is_blamed_on_the_set_not_on_the_scenario_file(capsys, setting, says):
    assert cli_main(['local', 'appendix_a', '--set', setting]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and 'appendix_a.yaml' not in err, err


@pytest.mark.parametrize('text, field, says', [
    (GOOD.replace('[[100.0, 0.0]]', '[[0.0, 0.0]]'), 'waypoints[0]', 'repeats the start (0.0, 0.0)'),
    (GOOD.replace('[[100.0, 0.0]]', '[[100.0, 0.0], [100.0, 0.0]]'), 'waypoints[1]',
     'repeats waypoints[0] (100.0, 0.0): a leg needs a length'),
])
def test_a_waypoint_that_repeats_the_point_before_it_is_refused(tmp_path, capsys, text, field, says):
    path = tmp_path / 'legs.yaml'
    path.write_text(text)
    assert cli_main(['local', str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert f'{path}: {field}: {says}' in err, err


@pytest.mark.parametrize('setting, blamed', [
    ('autopilot.guidance={look_ahead: nine}', '--set autopilot.guidance: autopilot.guidance.look_ahead'),
    ('waypoints=[[1, 2], [1, 2, 3]]', '--set waypoints: waypoints[1]'),
])
def test_a_set_of_a_whole_block_is_blamed_for_an_error_inside_it(capsys, setting, blamed):
    assert cli_main(['local', 'appendix_a', '--set', setting]) == 2
    err = capsys.readouterr().err.strip()
    assert blamed in err and 'appendix_a.yaml' not in err, err


def test_a_set_beside_a_bad_file_value_leaves_the_blame_on_the_file(tmp_path, capsys):
    path = tmp_path / 'bad.yaml'
    path.write_text(GOOD + 'autopilot: {guidance: {look_ahead: -1.0}}\n')
    assert cli_main(['local', str(path), '--set', 'autopilot.guidance.watch_radius=5']) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f'remus-sim local: error: {path}: autopilot.guidance: look_ahead must be > 0'), err
