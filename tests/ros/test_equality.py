"""Equality with the core: the built-in scenarios in both modes, through the nodes in lockstep,
give the runner's trajectory bit for bit (and so the same summary).

The two modes of a scenario run at the same time, each pinned to its own CPU, each on a domain
the run locks itself. Only :data:`RECORDED` runs with the recorder: sharing its CPU, the recorder
halves the lockstep's rate (figure_eight: 10.2 s against 5.4 s), and one recorded scenario shows
that a lockstep participant more changes no bit. Two scenarios take no node path the others do not (see
:data:`COVERED_BY`), so they are checked not to, instead of being run.

The four 3-D scenarios (issue 11) run through the nodes too, each in one mode (:data:`VERTICAL`),
two at a time, and equal :func:`remus_mission.runner3d.run3d` bit for bit; one is recorded, and
its bag's ``remus-sim metrics`` gives ``remus-sim local``'s summary.
"""
from __future__ import annotations

import dataclasses
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from remus_mission.cli import main as cli_main
from remus_mission.results import json_ready, read_csv, summarize, summarize3d
from remus_mission.runner import COLUMNS, compile_scenario, run
from remus_mission.runner3d import COLUMNS3D, compile_scenario3d, run3d
from remus_mission.scenario import builtin_scenarios, find_scenario, load_scenario

from .conftest import assert_no_orphans, sim_command, sim_env

COVERED_BY = {'single_point_on_path': 'multiple_single_points',
              'single_point_off_path': 'multiple_single_points'}
"""Built-in scenarios not run through the nodes, and the one whose run covers each: the same
blocks, the same start, its waypoints a prefix of the other's, single points only (as the
other's), so the nodes do nothing for it that they do not do for the other."""


RECORDED = 'appendix_a'
"""The scenario run with the recorder (the others run with ``--no-record``)."""

PLANAR = sorted(n for n, path in builtin_scenarios().items() if not load_scenario(path).vertical)
"""The planar scenarios, each run in both modes."""

VERTICAL = (('terrain_following', 'corrected'), ('depth_change', 'thesis'),
            ('seamount_crossing', 'corrected'), ('mixed_height_field', 'thesis'))
"""The 3-D scenarios, each in one mode, paired for two runs at a time (the slowest with the
quickest). Every node path of a 3-D run is taken in both modes: the modes differ only in the
cores (integrator, Appendix A's bearing, presets), which tests/core/test_runner3d.py and
tests/core/test_golden.py hold in both modes, while the node code is the same for both. Between
them the four take every 3-D path through the nodes: open water with a speed leg and ideal fins
(depth_change, the Appendix A integrator with the Euler diving step), a plane seabed in altitude
mode with lagged fins (terrain_following), solid shapes over a flat seabed with over-or-around
decisions (mixed_height_field, thesis mode's level-ping bearing), and a gridded seabed read from
its file (seamount_crossing)."""
RECORDED3D = 'depth_change'
"""The 3-D scenario run with the recorder (its stern-plane and speed topics too)."""


@pytest.mark.parametrize('name', sorted(set(PLANAR) - set(COVERED_BY)))
def test_lockstep_through_the_nodes_equals_the_in_process_runner(tmp_path, name):
    modes = ('corrected', 'thesis')
    procs = {}
    for cpu, mode in enumerate(modes):
        procs[mode] = subprocess.Popen(
            sim_command('run', name, '--scenario-mode', mode, '--json', '--run-dir', str(tmp_path / mode),
                        '--cpu', str(cpu), *(() if name == RECORDED else ('--no-record',))),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env())
    for mode, p in procs.items():
        out, err = p.communicate(timeout=300)
        assert p.returncode in (0, 1), err
        s = load_scenario(find_scenario(name), {'mode': mode})
        log = run(compile_scenario(s))
        cols = read_csv(tmp_path / mode / 'trajectory.csv')
        got = np.column_stack([cols[c] for c in COLUMNS])
        assert got.shape == log.data.shape, mode
        np.testing.assert_array_equal(got, log.data, err_msg=f'{name} {mode}')
        # remus-sim local's summary of the same log (its JSON, without running the core again)
        local = {'scenario': s.name, 'mode': s.mode, **summarize(s, log).as_json()}
        assert json.loads(out) == json.loads(json.dumps(json_ready(local)))
        assert p.returncode == (0 if log.completed and not summarize(s, log).collision else 1)
        assert_no_orphans(tmp_path / mode)
        assert (tmp_path / mode / 'run.mcap').exists() == (name == RECORDED)


@pytest.mark.parametrize('name, other', sorted(COVERED_BY.items()))
def test_a_scenario_left_out_of_the_node_runs_takes_no_path_the_covering_one_does_not(name, other):
    mine = yaml.safe_load(find_scenario(name).read_text())
    theirs = yaml.safe_load(find_scenario(other).read_text())
    assert set(mine) - {'name', 'description'} == set(theirs) - {'name', 'description'}
    assert mine['start'] == theirs['start'] and mine.get('mode') == theirs.get('mode')
    assert mine['waypoints'] == theirs['waypoints'][:len(mine['waypoints'])]
    for obstacle in mine['obstacles'] + theirs['obstacles']:
        assert set(obstacle) == {'name', 'north', 'east'}, obstacle  # single points, default size
    a, b = load_scenario(find_scenario(name)), load_scenario(find_scenario(other))
    assert (a.vehicle, a.sonar, a.autopilot, a.dynamics, a.current, a.dt, a.duration) == \
        (b.vehicle, b.sonar, b.autopilot, b.dynamics, b.current, b.dt, b.duration)


@pytest.mark.parametrize('pair', [VERTICAL[0:2], VERTICAL[2:4]], ids=lambda p: '+'.join(n for n, _ in p))
def test_a_3d_scenario_through_the_nodes_equals_the_3d_runner(tmp_path, pair):
    procs = {}
    for cpu, (name, mode) in enumerate(pair):
        procs[name] = subprocess.Popen(
            sim_command('run', name, '--scenario-mode', mode, '--json', '--run-dir', str(tmp_path / name),
                        '--cpu', str(cpu), *(() if name == RECORDED3D else ('--no-record',))),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env())
    for name, mode in pair:
        p = procs[name]
        out, err = p.communicate(timeout=300)
        assert p.returncode in (0, 1), err
        s = load_scenario(find_scenario(name), {'mode': mode})
        log = run3d(compile_scenario3d(s))
        cols = read_csv(tmp_path / name / 'trajectory.csv')
        assert list(cols) == list(COLUMNS3D)
        got = np.column_stack([cols[c] for c in COLUMNS3D])
        assert got.shape == log.data.shape, name
        np.testing.assert_array_equal(got, log.data, err_msg=f'{name} {mode}')  # NaN == NaN here
        metrics = summarize3d(s, log)
        local = {'scenario': s.name, 'mode': s.mode, 'vertical': True, **metrics.as_json()}
        assert json.loads(out) == json.loads(json.dumps(json_ready(local)))
        assert p.returncode == (0 if log.completed and not metrics.planar.collision else 1)
        assert_no_orphans(tmp_path / name)
        bag = tmp_path / name / 'run.mcap'
        assert bag.exists() == (name == RECORDED3D)
        if name == RECORDED3D:
            _assert_bag_metrics_equal(bag, local)


def _assert_bag_metrics_equal(bag, local):
    """``remus-sim metrics BAG --json`` of a 3-D run is local's summary (plus the bag's name)."""
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert cli_main(['metrics', str(bag), '--json']) == 0
    doc = json.loads(buf.getvalue())
    assert doc.pop('source') == str(bag)
    assert doc == json.loads(json.dumps(json_ready(local)))


def test_the_realistic_sonar_through_the_nodes_equals_the_runner_for_its_seed(tmp_path):
    """Every draw is keyed on (seed, step, point), so the sonar node's full-range pings give the
    runner's trajectory to the bit; another seed gives another one (issue 12)."""
    path = Path(__file__).parent / 'data' / 'realistic_sonar.yaml'
    proc = subprocess.run(sim_command('run', str(path), '--no-record', '--json', '--run-dir',
                                      str(tmp_path / 'run')),
                          capture_output=True, text=True, env=sim_env(), timeout=300)
    assert proc.returncode in (0, 1), proc.stderr
    s = load_scenario(path)
    log = run(compile_scenario(s))
    cols = read_csv(tmp_path / 'run' / 'trajectory.csv')
    got = np.column_stack([cols[c] for c in COLUMNS])
    np.testing.assert_array_equal(got, log.data)
    other = run(compile_scenario(dataclasses.replace(s, seed=12)))
    assert other.data.shape != log.data.shape or not np.array_equal(other.data, log.data)
    params = yaml.safe_load((tmp_path / 'run' / 'sonar.params.yaml').read_text())['/**']['ros__parameters']
    assert params['seed'] == 11 and params['obstacles.target_strength'][0] == -25.0


def test_the_range_rate_option_through_the_nodes_equals_the_runner(tmp_path):
    """The autopilot node's gate tracks each ping's contacts at the state pinged, as the runner
    does (issue 12, item 8): crossing_contact with the option gives the runner's trajectory to
    the bit, and the option changes the run (the vessel passes wider)."""
    over = {'autopilot': {'range_rate': {'enabled': True, 'mode': 'predicted'}}}
    proc = subprocess.run(sim_command('run', 'crossing_contact', '--set', 'autopilot.range_rate.enabled=true',
                                      '--no-record', '--json', '--run-dir', str(tmp_path / 'run')),
                          capture_output=True, text=True, env=sim_env(), timeout=300)
    assert proc.returncode in (0, 1), proc.stderr
    s = load_scenario(find_scenario('crossing_contact'), over)
    log = run(compile_scenario(s))
    cols = read_csv(tmp_path / 'run' / 'trajectory.csv')
    got = np.column_stack([cols[c] for c in COLUMNS])
    np.testing.assert_array_equal(got, log.data)
    plain = run(compile_scenario(load_scenario(find_scenario('crossing_contact'))))
    assert plain.data.shape != log.data.shape or not np.array_equal(plain.data, log.data)
    assert json.loads(proc.stdout)['cpa'][0]['distance'] > 5.0


def test_the_navigation_estimate_through_the_nodes_equals_the_runner_and_is_recorded(tmp_path):
    """issue 12, item 9: the dynamics publishes the estimate on contract.NAV_STATE_NED, the
    autopilot steers on it (state_input:=estimate) and the mission switches waypoints on it, each
    with the runner's function: the trajectory (the truth) and the summary with its
    navigation_error equal local's, and the bag holds one estimate per state."""
    over = {'navigation': {'enabled': True, 'heading_bias_deg': 1.0}}
    proc = subprocess.run(sim_command('run', 'appendix_a', '--set', 'navigation.enabled=true', '--set',
                                      'navigation.heading_bias_deg=1.0', '--json', '--run-dir',
                                      str(tmp_path / 'run')),
                          capture_output=True, text=True, env=sim_env(), timeout=300)
    assert proc.returncode in (0, 1), proc.stderr
    s = load_scenario(find_scenario('appendix_a'), over)
    log = run(compile_scenario(s))
    cols = read_csv(tmp_path / 'run' / 'trajectory.csv')
    np.testing.assert_array_equal(np.column_stack([cols[c] for c in COLUMNS]), log.data)
    local = {'scenario': s.name, 'mode': s.mode, **summarize(s, log).as_json()}
    doc = json.loads(proc.stdout)
    assert doc == json.loads(json.dumps(json_ready(local))) and doc['navigation_error']['max'] > 1.0
    from remus_mission.recording.bag import iter_raw
    from remus_msgs_py import contract as c
    from remus_msgs_py.cdr import read_float64_array
    believed = np.array([read_float64_array(m.data)[1:3] for m in
                         iter_raw(tmp_path / 'run' / 'run.mcap', [c.NAV_STATE_NED.name])])
    assert believed.tobytes() == log.estimate.tobytes()
