"""Sonar faults in 3-D through the nodes (issue 13): a lockstep run of ``data/short_dive3d.yaml``
with a blackout and a dropout equals ``remus-sim local`` bit for bit (every 3-D column), under
``on_sonar_loss: slow`` (the speed command drops in the window and recovers after) and
``keep_track`` (the speed kept); mission.json's ``degraded`` is the runner's; ``abort`` ends where
the runner's does. Two runs at a time on two CPUs, each a few seconds."""
from __future__ import annotations

import contextlib
import io
import subprocess
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from remus_mission.cli import main as cli_main
from remus_mission.faults import parse_faults
from remus_mission.results import json_ready, read_csv
from remus_mission.runner3d import COLUMNS3D, compile_scenario3d, run3d
from remus_mission.scenario import load_scenario

from .conftest import DATA, assert_no_orphans, sim_command, sim_env

SCENARIO = DATA / 'short_dive3d.yaml'
FAULTS = ['sonar:blackout=15:30', 'sonar:dropout=0.1']


def _args(seed: int, policy: str, faults: list[str], *extra: str) -> list[str]:
    return ['--set', f'seed={seed}', '--set', f'autopilot.on_sonar_loss={policy}',
            *[a for f in faults for a in ('--fault', f)], *extra]


def _start(run_dir: Path, cpu: int, args: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(sim_command('run', str(SCENARIO), '--no-record', '--run-dir',
                                        str(run_dir), '--cpu', str(cpu), *args),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env())


def _finish(p: subprocess.Popen[str], run_dir: Path) -> None:
    _, err = p.communicate(timeout=300)
    assert p.returncode in (0, 1), err
    assert_no_orphans(run_dir)


def _table(path: Path) -> np.ndarray:
    cols = read_csv(path)
    return np.column_stack([cols[c] for c in COLUMNS3D])


def _local(args: list[str], out: Path) -> np.ndarray:
    """``remus-sim local`` of the same arguments, its CSV as the 3-D log."""
    with contextlib.redirect_stdout(io.StringIO()):
        cli_main(['local', str(SCENARIO), '--out', str(out), *args])
    return _table(out)


def _degraded(seed: int, policy: str, faults: list[str]) -> list[dict]:
    s = load_scenario(SCENARIO, {'seed': seed, 'autopilot': {'on_sonar_loss': policy}})
    s = replace(s, faults=parse_faults(faults, 'test', seed=seed))
    return json_ready(list(run3d(compile_scenario3d(s)).degraded))


def test_3d_sonar_faults_through_the_nodes_equal_local_and_slow_slows(tmp_path):
    runs = {'slow': (3, 'slow', FAULTS), 'keep': (3, 'keep_track', FAULTS),
            'abort': (3, 'abort', ['sonar:blackout=20:30'])}
    procs = {'slow': _start(tmp_path / 'slow', 0, _args(*runs['slow'])),
             'keep': _start(tmp_path / 'keep', 1, _args(*runs['keep']))}
    for name, p in procs.items():
        _finish(p, tmp_path / name)
    aborted = _start(tmp_path / 'abort', 0, _args(*runs['abort']))
    _finish(aborted, tmp_path / 'abort')

    got: dict[str, np.ndarray] = {}
    for name, spec in runs.items():
        got[name] = _table(tmp_path / name / 'trajectory.csv')
        want = _local(_args(*spec), tmp_path / f'{name}.csv')
        assert got[name].shape == want.shape, name
        np.testing.assert_array_equal(got[name], want, err_msg=name)
        mission = json.loads((tmp_path / name / 'mission.json').read_text())
        assert mission['degraded'] == _degraded(*spec), name
        assert any(d['t_start'] <= (20.0 if name == 'abort' else 15.0) for d in mission['degraded'])

    s = load_scenario(SCENARIO)
    cruise, fraction = s.vehicle.speed, s.autopilot.speed.slow_fraction
    speed = {k: v[:, COLUMNS3D.index('speed_command')] for k, v in got.items()}
    t = {k: v[:, 0] for k, v in got.items()}
    window = (t['slow'] >= 15.0) & (t['slow'] < 30.0)
    np.testing.assert_array_equal(speed['slow'][window], cruise * fraction)
    assert np.any(speed['slow'][(t['slow'] >= 30.0) & (t['slow'] < 40.0)] == cruise)  # recovers
    keep_window = (t['keep'] >= 15.0) & (t['keep'] < 30.0)
    np.testing.assert_array_equal(speed['keep'][keep_window], cruise)
    mission = json.loads((tmp_path / 'abort' / 'mission.json').read_text())
    assert mission['state'] == 'aborted' and 'sonar lost' in mission['reason']
    assert t['abort'][-1] == 20.0
