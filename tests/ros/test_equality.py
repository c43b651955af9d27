"""Equality with the core: every built-in scenario in both modes, through the nodes in lockstep,
gives the runner's trajectory bit for bit (and so the same summary).

The two modes of a scenario run at the same time, each pinned to its own CPU.
"""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from remus_mission.results import read_csv
from remus_mission.runner import COLUMNS, compile_scenario, run
from remus_mission.scenario import builtin_scenarios, find_scenario, load_scenario

from .conftest import assert_no_orphans, next_domain, ros_env, sim_command


@pytest.mark.parametrize('name', sorted(builtin_scenarios()))
def test_lockstep_through_the_nodes_equals_the_in_process_runner(tmp_path, name):
    modes = ('corrected', 'thesis')
    procs = {}
    for cpu, mode in enumerate(modes):
        dom = next_domain()
        procs[mode] = subprocess.Popen(
            sim_command('run', name, '--scenario-mode', mode, '--json', '--run-dir', str(tmp_path / mode),
                        '--domain-id', str(dom), '--cpu', str(cpu)),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ros_env(dom))
    for mode, p in procs.items():
        out, err = p.communicate(timeout=300)
        assert p.returncode in (0, 1), err
        s = load_scenario(find_scenario(name), {'mode': mode})
        log = run(compile_scenario(s))
        cols = read_csv(tmp_path / mode / 'trajectory.csv')
        got = np.column_stack([cols[c] for c in COLUMNS])
        assert got.shape == log.data.shape, mode
        np.testing.assert_array_equal(got, log.data, err_msg=f'{name} {mode}')
        local = subprocess.run(sim_command('local', name, '--mode', mode, '--json'), capture_output=True,
                               text=True)
        assert json.loads(out) == json.loads(local.stdout)
        assert_no_orphans(tmp_path / mode)
