"""A sonar latency through the nodes (issue 12, item 5): the autopilot node holds each ping's
contacts for the latency, as the runner does, so a lockstep run equals local to the bit."""
from __future__ import annotations

import subprocess

import numpy as np

from remus_mission.results import read_csv
from remus_mission.runner import COLUMNS

from .conftest import DATA, sim_command, sim_env

SETS = ('--set', 'sonar.latency=0.25', '--set', 'sonar.ping_period=0.125')


def test_a_lockstep_run_with_a_sonar_latency_equals_local(tmp_path):
    scenario = str(DATA / 'short_obstacle.yaml')
    nodes = subprocess.run(sim_command('run', scenario, *SETS, '--no-record', '--json', '--run-dir',
                                       str(tmp_path / 'run')),
                           capture_output=True, text=True, env=sim_env(), timeout=300)
    assert nodes.returncode in (0, 1), nodes.stderr
    local = subprocess.run(sim_command('local', scenario, *SETS, '--out', str(tmp_path / 'local.csv')),
                           capture_output=True, text=True, env=sim_env(), timeout=120)
    assert local.returncode in (0, 1), local.stderr
    got, want = (read_csv(p) for p in (tmp_path / 'run' / 'trajectory.csv', tmp_path / 'local.csv'))
    np.testing.assert_array_equal(np.column_stack([got[c] for c in COLUMNS]),
                                  np.column_stack([want[c] for c in COLUMNS]))
    plain = read_csv(_local_without_latency(tmp_path, scenario))
    assert not np.array_equal(plain['rudder'][:len(want['rudder'])], want['rudder'][:len(plain['rudder'])])


def _local_without_latency(tmp_path, scenario):
    out = tmp_path / 'plain.csv'
    proc = subprocess.run(sim_command('local', scenario, '--set', 'sonar.ping_period=0.125', '--out',
                                      str(out)), capture_output=True, text=True, env=sim_env(),
                          timeout=120)
    assert proc.returncode in (0, 1), proc.stderr
    return out
