"""Moving obstacles (issue 12, item 7): the motion laws, the sonar at the ping's time, the
scenario keys and their refusals, the CPA metric, the node parameters, the markers and the plot.

A moving obstacle with zero velocity must give the stationary run bit for bit: that is what
shows the moving ping takes the stationary ping's steps, and that everything else is untouched.
"""
import json
import math
import textwrap

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose, assert_array_equal

from remus_mission.cli import main as cli_main
from remus_mission.cpa import closest_approach
from remus_mission.launch.node_params import node_parameters
from remus_mission.metrics import Track, clearance, compute_metrics
from remus_mission.obstacles import Obstacle, points_at
from remus_mission.results import summarize
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario, resolved_mapping, scenario_from_mapping
from remus_msgs_py.params import ConfigError
from remus_sonar.motion import (ConstantVelocity, WaypointTrack, motion_json, moving_from_json,
                                moving_points)
from remus_sonar.sonar import NO_QUIET_ZONE, Sonar, SonarParams, ping_moving, ping_quiet, ping_real

# -- the motion laws ---------------------------------------------------------------------------


def test_a_constant_velocity_moves_the_obstacle_by_v_t():
    v = ConstantVelocity(0.5, -0.25)
    assert v.displacement(4.0) == (2.0, -1.0)
    assert v.displacement(0.0) == (0.0, 0.0)
    assert_array_equal(v.displacements(np.array([0.0, 4.0, 8.0])),
                       [[0.0, 0.0], [2.0, -1.0], [4.0, -2.0]])


TRACK = WaypointTrack(2.0, ((0.0, 0.0), (30.0, 40.0), (30.0, 0.0)))
"""Legs of 50 m (north-north-east) then 40 m (west), at 2 m/s: the corner at 25 s, the end at 45 s."""


@pytest.mark.parametrize('t, where', [
    (0.0, (0.0, 0.0)),
    (10.0, (12.0, 16.0)),      # 20 m along the first leg: 3-4-5
    (25.0, (30.0, 40.0)),      # the corner
    (30.0, (30.0, 30.0)),      # 10 m along the second leg
    (45.0, (30.0, 0.0)),       # the end
    (1000.0, (30.0, 0.0)),     # it stops at the last waypoint and stays
    (-5.0, (0.0, 0.0)),        # before t = 0 it waits at the first
])
def test_a_waypoint_track_is_at_speed_t_along_its_legs_and_stops_at_its_end(t, where):
    assert_allclose(TRACK.position(t), where, atol=1e-12)
    assert_allclose(TRACK.displacement(t), where, atol=1e-12)  # the first waypoint is the origin


def test_a_track_stands_as_written_at_t_0_whatever_its_first_waypoint():
    track = WaypointTrack(1.0, ((-5.0, 3.0), (5.0, 3.0)))
    assert track.displacement(0.0) == (0.0, 0.0)
    assert_allclose(track.displacement(4.0), (4.0, 0.0), atol=1e-12)
    assert track.length == 10.0


@pytest.mark.parametrize('motion', [ConstantVelocity(0.3, -1.1), TRACK])
def test_the_scalar_and_the_batch_displacement_agree_to_the_bit(motion):
    t = np.arange(0, 800) * 0.0625
    batch = motion.displacements(t)
    scalar = np.array([motion.displacement(float(x)) for x in t])
    assert_array_equal(batch, scalar)


@pytest.mark.parametrize('make, message', [
    (lambda: WaypointTrack(-1.0, ((0.0, 0.0), (1.0, 0.0))), 'speed: expected a finite number > 0'),
    (lambda: WaypointTrack(0.0, ((0.0, 0.0), (1.0, 0.0))), 'speed: expected a finite number > 0'),
    (lambda: WaypointTrack(math.inf, ((0.0, 0.0), (1.0, 0.0))), 'speed: expected a finite number > 0'),
    (lambda: WaypointTrack(1.0, ((0.0, 0.0),)), 'waypoints: expected at least 2'),
    (lambda: WaypointTrack(1.0, ((0.0, 0.0), (0.0, 0.0))), r'waypoints\[1\]: repeats waypoints\[0\]'),
    (lambda: ConstantVelocity(math.nan, 0.0), 'velocity: expected a pair of finite numbers'),
])
def test_a_bad_motion_is_refused_naming_the_field(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_moving_points_split_off_the_moving_obstacles_points_in_point_order():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    moving = moving_points(pts, np.array([-1, 0, -1, 1]), [ConstantVelocity(1.0, 0.0), TRACK])
    assert moving is not None
    assert_array_equal(moving.point, [1, 3])
    north, east = moving.at(10.0)
    assert_allclose(north, [11.0, 15.0])
    assert_allclose(east, [0.0, 16.0])
    assert moving_points(pts, np.full(4, -1), []) is None


def test_the_node_parameter_json_gives_back_the_same_moving_points():
    pts = np.array([[0.5, 0.25], [1.0, 0.0], [2.0, 0.0]])
    moving = moving_points(pts, np.array([0, -1, 1]), [ConstantVelocity(0.1, 0.7), TRACK])
    back = moving_from_json(motion_json(moving), pts)
    for a, b in zip(back, moving):
        assert (a == b) if isinstance(a, tuple) else np.array_equal(a, b)
    with pytest.raises(ValueError, match='expected the JSON'):
        moving_from_json('{"motions": [{"speed": 1}]}', pts)


# -- the sonar at the ping's time --------------------------------------------------------------


def _sonar(points, moving=None, **kw):
    return Sonar.from_params(SonarParams(110.0, 120.0, **kw), points, moving=moving)


def test_a_moving_point_is_seen_where_it_is_at_the_ping_time():
    pts = np.array([[50.0, 0.0], [30.0, 10.0]])
    moving = moving_points(pts, np.array([-1, 0]), [ConstantVelocity(0.0, -1.0)])
    sonar = _sonar(pts, moving)
    contacts, _ = ping_moving(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.0, 10.0)  # (30, 0) at t = 10 s
    assert_array_equal(contacts.point, [0, 1])
    assert_allclose(contacts.range, [50.0, 30.0])
    assert_allclose(contacts.bearing, [0.0, 0.0], atol=1e-15)
    contacts, _ = ping_moving(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.0, 100.0)  # (30, -90): abeam
    assert_array_equal(contacts.point, [0])


@pytest.mark.parametrize('kw', [{}, {'bearing_resolution_deg': 1.0, 'range_resolution': 1.0},
                                {'wrap_bearing': False, 'apply_field_of_view': False}])
def test_a_ping_of_points_moving_at_zero_velocity_equals_the_stationary_ping(kw):
    rng = np.random.default_rng(5)
    pts = rng.uniform(-80.0, 80.0, size=(300, 2))
    owner = np.where(rng.uniform(size=300) < 0.4, 0, -1)
    moving = moving_points(pts, owner, [ConstantVelocity(0.0, 0.0)])
    still, mov = _sonar(pts, **kw), _sonar(pts, moving, **kw)
    q1 = q2 = NO_QUIET_ZONE
    for k in range(60):
        north, east, psi = k * 1.5 - 40.0, math.sin(k) * 20.0, k * 0.3
        a, q1 = ping_quiet(still, q1, north, east, psi, 60.0)
        b, q2 = ping_moving(mov, q2, north, east, psi, k * 0.0625, 60.0)
        assert_array_equal(a.point, b.point)
        assert_array_equal(a.range, b.range)
        assert_array_equal(a.bearing, b.bearing)


def test_the_realistic_ping_of_a_moving_sonar_needs_the_ping_time():
    pts = np.array([[50.0, 0.0]])
    sonar = _sonar(pts, moving_points(pts, np.array([0]), [ConstantVelocity(1.0, 0.0)]))
    with pytest.raises(ValueError, match='needs the ping time t'):
        ping_real(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.0, 0, 0)


# -- scenarios ---------------------------------------------------------------------------------


def _zero_velocity(name, mode):
    data = yaml.safe_load(find_scenario(name).read_text())
    data['mode'] = mode
    still = scenario_from_mapping(data, name)
    for o in data['obstacles']:
        o['velocity'] = [0.0, 0.0]
    return still, scenario_from_mapping(data, name)


@pytest.mark.parametrize('name, mode', [('appendix_a', 'thesis'), ('appendix_a', 'corrected'),
                                        ('cluttered_field', 'corrected')])
def test_obstacles_moving_at_zero_velocity_give_the_stationary_run_to_the_bit(name, mode):
    still, moving = _zero_velocity(name, mode)
    assert moving.moving and not still.moving
    a, b = run(compile_scenario(still)), run(compile_scenario(moving))
    assert_array_equal(a.data, b.data)
    ma, mb = summarize(still, a), summarize(moving, b)
    assert mb.clearance == pytest.approx(ma.clearance, abs=1e-9)  # the CPA of a still obstacle
    assert len(mb.cpa) == len(still.obstacles) and not ma.cpa


def test_a_stationary_scenario_resolves_and_summarises_without_the_new_keys():
    s = load_scenario(find_scenario('appendix_a'))
    assert not s.moving
    assert all(set(o) <= {'name', 'north', 'east', 'width', 'length', 'spacing', 'points'}
               for o in resolved_mapping(s)['obstacles'])
    assert 'cpa' not in summarize(s, run(compile_scenario(s))).as_json()


def test_a_moving_scenario_resolves_back_to_itself():
    s = load_scenario(find_scenario('crossing_contact'))
    again = scenario_from_mapping(resolved_mapping(s), 'resolved')
    assert again.obstacle_specs == s.obstacle_specs
    assert again.obstacle_motions == s.obstacle_motions


def test_crossing_contact_reports_the_cpa_of_each_moving_obstacle(capsys):
    assert cli_main(['local', 'crossing_contact', '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [a['name'] for a in doc['cpa']] == ['vessel', 'buoy']
    vessel = doc['cpa'][0]
    assert set(vessel) == {'name', 'distance', 'time'}
    assert 0.5 < vessel['distance'] < 10.0 and 60.0 < vessel['time'] < 100.0
    assert doc['clearance'] == [a['distance'] for a in doc['cpa']]
    assert doc['psi_oa_first_time'] < vessel['time']  # the avoidance acts before the CPA
    assert not doc['collision']


def test_the_vessel_is_where_its_track_puts_it_when_the_sonar_sees_it():
    s = load_scenario(find_scenario('crossing_contact'))
    sim = compile_scenario(s)
    t = 75.0
    where = points_at(s.obstacles, s.obstacle_motions, t)[0]
    vessel = s.obstacle_specs[0].track
    assert_allclose(where[0], vessel.position(t), atol=1e-12)  # its corner follows the track
    contacts, _ = ping_moving(sim.sonar, NO_QUIET_ZONE, where[0, 0] - 30.0, where[0, 1], 0.0, t)
    assert contacts.range.min() == 30.0  # its corner, dead ahead 30 m (1 m range bins)


BASE = textwrap.dedent('''\
    name: t
    start: {north: 0.0, east: 0.0, psi_deg: 0.0}
    waypoints: [[100.0, 0.0]]
''')


@pytest.mark.parametrize('obstacle, field, says', [
    ('{north: 50.0, east: 0.0, track: {speed: -1.0, waypoints: [[0, 0], [1, 0]]}}',
     'obstacles[0].track', 'speed: expected a finite number > 0'),
    ('{north: 50.0, east: 0.0, track: {speed: 1.0, waypoints: [[0, 0]]}}',
     'obstacles[0].track', 'waypoints: expected at least 2'),
    ('{north: 50.0, east: 0.0, track: {speed: 1.0, waypoints: [[0, 0], [0, 0]]}}',
     'obstacles[0].track', 'waypoints[1]: repeats'),
    ('{north: 50.0, east: 0.0, track: {waypoints: [[0, 0], [1, 0]]}}',
     'obstacles[0].track.speed', 'missing'),
    ('{north: 50.0, east: 0.0, velocity: [1.0]}', 'obstacles[0].velocity',
     'expected a list of 2 values, got 1'),
    ('{north: 50.0, east: 0.0, velocity: [1.0, .inf]}', 'obstacles[0].velocity[1]',
     'expected a finite number'),
    ('{north: 50.0, east: 0.0, velocity: [1.0, fast]}', 'obstacles[0].velocity[1]',
     'expected a finite number'),
    ('{north: 50.0, east: 0.0, velocity: 2.0}', 'obstacles[0].velocity', 'expected a list'),
    ('{north: 50.0, east: 0.0, velocity: [0, 1], track: {speed: 1.0, waypoints: [[0, 0], [1, 0]]}}',
     'obstacles[0]', 'a velocity or a track, not both'),
])
def test_a_bad_moving_obstacle_is_refused_in_one_line_naming_the_file_and_field(
        tmp_path, capsys, obstacle, field, says):
    path = tmp_path / 'bad.yaml'
    path.write_text(BASE + f'obstacles:\n  - {obstacle}\n')
    assert cli_main(['local', str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert f'{path}: {field}: ' in err and says in err


def test_batch_refuses_moving_obstacles_in_one_line(capsys):
    assert cli_main(['batch', 'crossing_contact', '--runs', '2', '--no-progress']) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert 'crossing_contact.yaml: obstacles[0].track: moving obstacles are not in remus-sim batch' in err


def test_a_vertical_scenario_refuses_moving_obstacles():
    data = yaml.safe_load(find_scenario('depth_change').read_text())
    shape = {'shape': 'point', 'north': 9.0, 'east': 9.0, 'depth': 4.0}  # not counted in 2-D
    data['obstacles'] = [shape] + (data.get('obstacles') or []) + [{'north': 5.0, 'east': 5.0,
                                                                    'velocity': [0.1, 0.0]}]
    k = len(data['obstacles']) - 1  # named by its index in the file
    with pytest.raises(ConfigError, match=rf'obstacles\[{k}\]\.velocity: moving obstacles are planar'):
        scenario_from_mapping(data, 'x.yaml')


# -- the closest point of approach -------------------------------------------------------------


def test_the_cpa_of_two_straight_courses_is_the_closed_form_one_between_samples():
    # vehicle east at 1 m/s from the origin; a point from (-40, 100) north at 0.5 m/s: the
    # relative position (-40 + 0.5 t, 100 - t) is closest at t = 96 s, (8, 4): sqrt(80) m
    t = np.arange(0.0, 200.0, 0.7)  # 96 s is not a sample
    north, east = np.zeros_like(t), t.copy()
    distance, when = closest_approach(np.array([[-40.0, 100.0]]), ConstantVelocity(0.5, 0.0), t,
                                      north, east)
    assert distance == pytest.approx(math.sqrt(80.0), abs=1e-9)
    assert when == pytest.approx(96.0, abs=1e-9)


def test_the_cpa_takes_the_nearest_point_of_the_obstacle_and_follows_a_track():
    # vehicle still at the origin; a 2-point obstacle along a track bending at (10, 10)
    t = np.arange(0.0, 40.0, 0.25)
    zeros = np.zeros_like(t)
    track = WaypointTrack(1.0, ((10.0, -10.0), (10.0, 10.0), (30.0, 10.0)))
    pts = np.array([[10.0, -10.0], [13.0, -10.0]])  # the nearer point is the first (north 10)
    distance, when = closest_approach(pts, track, t, zeros, zeros)
    assert distance == pytest.approx(10.0, abs=1e-9) and when == pytest.approx(10.0, abs=1e-9)


def test_the_cpa_of_a_still_obstacle_is_its_clearance():
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 50.0, 0.5)
    pos = np.column_stack([np.sin(t / 7.0) * 20.0, t * 1.5])
    pts = rng.uniform(0.0, 60.0, size=(9, 2))
    distance, _ = closest_approach(pts, ConstantVelocity(0.0, 0.0), t, pos[:, 0], pos[:, 1])
    assert distance == pytest.approx(clearance(pos, pts), abs=1e-9)


def _track(points, motion):
    return Track((0.0, 0.0), ((0.0, 200.0),), ('o',), (points,), 1.6, 0.19, 0.16, (motion,))


def test_a_moving_obstacle_that_runs_into_the_hull_is_a_collision_and_its_start_is_not():
    t = np.arange(0.0, 100.0, 0.5)
    north, east, psi = np.zeros_like(t), t * 1.0, np.full_like(t, math.pi / 2)
    pts = np.array([[-50.0, 50.0]])  # north at 1 m/s: at the origin's track (0, 50) at t = 50 s
    zero = np.zeros_like(t)
    m = compute_metrics(_track(pts, ConstantVelocity(1.0, 0.0)), t, north, east, psi, zero, zero,
                        zero, [], False)
    assert m.collision and m.cpa[0].distance == pytest.approx(0.0, abs=1e-9)
    m = compute_metrics(_track(pts, None), t, north, east, psi, zero, zero, zero, [], False)
    assert not m.collision and not m.cpa and m.clearance[0] == pytest.approx(50.0)


# -- node parameters, markers, plot ------------------------------------------------------------


def test_the_sonar_node_gets_the_motions_and_the_step_only_with_moving_obstacles(tmp_path):
    kw = dict(scenario_file=tmp_path / 's.yaml', run_dir=tmp_path, mode='lockstep', rate=1.0,
              participants=['mission'], timeout=5.0)
    still = node_parameters(load_scenario(find_scenario('appendix_a')), **kw)['sonar']
    assert 'motion' not in still['obstacles'] and 'dt' not in still
    s = load_scenario(find_scenario('crossing_contact'))
    sonar = node_parameters(s, **kw)['sonar']
    assert sonar['dt'] == s.dt
    back = moving_from_json(sonar['obstacles']['motion'],
                            np.column_stack([sonar['obstacles']['north'], sonar['obstacles']['east']]))
    assert back.motions == s.moving_points().motions
    assert_array_equal(back.point, s.moving_points().point)


def test_points_at_moves_only_the_moving_obstacles():
    a = Obstacle('a', np.array([[1.0, 2.0]]))
    b = Obstacle('b', np.array([[5.0, 5.0], [6.0, 5.0]]))
    got = points_at([a, b], [None, ConstantVelocity(0.0, 2.0)], 3.0)
    assert got[0] is a.points
    assert_array_equal(got[1], [[5.0, 11.0], [6.0, 11.0]])


def test_the_track_plot_draws_the_moving_obstacles_tracks(tmp_path):
    pytest.importorskip('matplotlib')
    from remus_mission.analysis.plots import run_figure
    from remus_mission.analysis.runs import load_run
    out = tmp_path / 'run.csv'
    assert cli_main(['local', 'crossing_contact', '--out', str(out)]) == 0
    fig = run_figure(load_run(out), kind='track')
    labels = [line.get_label() for ax in fig.axes for line in ax.get_lines()]
    assert 'moving obstacles' in labels
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any(t.startswith('vessel: CPA ') for t in texts)


@pytest.mark.parametrize('motion', [ConstantVelocity(0.3, -1.1), TRACK])
def test_the_rough_displacement_is_the_displacement_to_round_off(motion):
    for t in np.linspace(-3.0, 60.0, 400):
        assert_allclose(motion.rough_displacement(float(t)), motion.displacement(float(t)),
                        atol=1e-12)


def test_near_is_false_only_when_no_moving_point_is_within_reach():
    rng = np.random.default_rng(2)
    pts = rng.uniform(-20.0, 20.0, size=(40, 2))
    owner = rng.integers(-1, 2, size=40)
    moving = moving_points(pts, owner, [ConstantVelocity(1.0, -0.5), TRACK])
    seen = {True: 0, False: 0}
    for t, north, east in rng.uniform([0.0, -80.0, -80.0], [60.0, 80.0, 80.0], size=(2000, 3)):
        n, e = moving.at(t)
        inside = bool(np.any(np.hypot(n - north, e - east) <= 20.0))
        near = moving.near(t, north, east, 20.0)
        assert near or not inside
        seen[near] += 1
    assert seen[False] > 100 and seen[True] > 100  # both answers are exercised


def test_the_moving_points_at_many_times_are_the_points_at_each_time_to_the_bit():
    pts = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 0.0], [3.0, 7.0]])
    moving = moving_points(pts, np.array([1, 0, -1, 1]), [ConstantVelocity(0.3, -0.7), TRACK])
    t = np.arange(0, 900) * 0.0625
    north, east = moving.at_times(t)
    for k in range(0, 900, 37):
        n, e = moving.at(float(t[k]))
        assert_array_equal(north[k], n)
        assert_array_equal(east[k], e)
