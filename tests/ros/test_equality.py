"""Equality with the core: the built-in scenarios in both modes, through the nodes in lockstep,
give the runner's trajectory bit for bit (and so the same summary).

The two modes of a scenario run at the same time, each pinned to its own CPU, each on a domain
the run locks itself. Only :data:`RECORDED` runs with the recorder: sharing its CPU, the recorder
halves the lockstep's rate (figure_eight: 10.2 s against 5.4 s), and one recorded scenario shows
that a lockstep participant more changes no bit. Two scenarios take no node path the others do not (see
:data:`COVERED_BY`), so they are checked not to, instead of being run.
"""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
import yaml

from remus_mission.results import json_ready, read_csv, summarize
from remus_mission.runner import COLUMNS, compile_scenario, run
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
"""The 3-D scenarios (issue 11) are left out: the nodes are planar until their integration, and
``remus-sim run`` refuses them (tests/core/test_scenarios3d.py)."""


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
