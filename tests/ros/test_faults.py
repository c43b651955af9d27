"""Faults through the nodes (issue 13): a lockstep run with sonar and rudder faults equals
``remus-sim local`` of the same scenario and seed bit for bit, its mission.json's ``degraded``
list is local's, a rerun is identical, another dropout seed differs, and the ``abort`` policy
ends the mission where the runner's does. Short missions (``--set duration``) on two CPUs."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
from remus_mission.cli import main as cli_main
from remus_mission.results import json_ready, read_csv
from remus_mission.runner import COLUMNS, compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario

from .conftest import assert_no_orphans, sim_command, sim_env

FAULTS = ['sonar:blackout=60:120', 'sonar:dropout=0.1', 'rudder:offset=2', 'rudder:delay=0.5']
"""Every node path a fault takes: lost pings by window and by draw (sonar, autopilot, mission),
and the applied rudder (dynamics)."""


def _sets(seed: int, duration: float, faults: list[str], *extra: str) -> list[str]:
    return ['--set', f'duration={duration}', '--set', f'seed={seed}',
            '--set', 'faults=' + json.dumps(faults), *extra]


def _start(run_dir: Path, cpu: int, sets: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(sim_command('run', 'appendix_a', '--no-record', '--run-dir', str(run_dir),
                                        '--cpu', str(cpu), *sets),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env())


def _local(sets: list[str], tmp_path: Path, name: str) -> tuple[np.ndarray, dict]:
    """The in-process run (its log, as remus-sim local writes it) and local's --json summary."""
    import contextlib
    import io
    buf = io.StringIO()
    out = tmp_path / f'{name}.csv'
    with contextlib.redirect_stdout(buf):
        cli_main(['local', 'appendix_a', '--json', '--out', str(out), *sets])
    cols = read_csv(out)
    return np.column_stack([cols[c] for c in COLUMNS]), json.loads(buf.getvalue())


def _nodes(run_dir: Path) -> tuple[np.ndarray, dict]:
    cols = read_csv(run_dir / 'trajectory.csv')
    return (np.column_stack([cols[c] for c in COLUMNS]),
            json.loads((run_dir / 'mission.json').read_text()))


def _finish(p: subprocess.Popen[str], run_dir: Path) -> None:
    out, err = p.communicate(timeout=300)
    assert p.returncode in (0, 1), err
    assert_no_orphans(run_dir)


def test_faults_through_the_nodes_equal_local_rerun_identical_and_the_seed_matters(tmp_path):
    a = _sets(3, 150.0, FAULTS)
    b = _sets(4, 150.0, FAULTS)
    procs = {'a1': _start(tmp_path / 'a1', 0, a), 'b': _start(tmp_path / 'b', 1, b)}
    for name, p in procs.items():
        _finish(p, tmp_path / name)
    again = _start(tmp_path / 'a2', 0, a)
    abort_sets = _sets(3, 60.0, ['sonar:blackout=30:40'], '--set', 'autopilot.on_sonar_loss=abort')
    aborted = _start(tmp_path / 'abort', 1, abort_sets)
    _finish(again, tmp_path / 'a2')
    _finish(aborted, tmp_path / 'abort')

    for name, sets in (('a1', a), ('a2', a), ('b', b)):
        got, mission = _nodes(tmp_path / name)
        want, summary = _local(sets, tmp_path, name)
        assert got.shape == want.shape, name
        np.testing.assert_array_equal(got, want, err_msg=name)
        assert mission['degraded'] == json_ready(summary['degraded']), name
        assert any(d['t_start'] <= 60.0 and d['t_end'] >= 120.0 for d in mission['degraded'])
    np.testing.assert_array_equal(_nodes(tmp_path / 'a1')[0], _nodes(tmp_path / 'a2')[0])
    assert _nodes(tmp_path / 'a1')[1]['degraded'] == _nodes(tmp_path / 'a2')[1]['degraded']
    assert _nodes(tmp_path / 'a1')[1]['degraded'] != _nodes(tmp_path / 'b')[1]['degraded']

    got, mission = _nodes(tmp_path / 'abort')
    want, summary = _local(abort_sets, tmp_path, 'abort')
    np.testing.assert_array_equal(got, want)
    assert mission['state'] == 'aborted' and 'sonar lost' in mission['reason']
    assert got[-1, 0] == 30.0
    assert mission['degraded'] == summary['degraded'] == [
        {'reason': 'sonar_lost', 't_start': 30.0, 't_end': 30.0}]


def test_the_lost_ping_cloud_reads_back_as_lost_and_an_empty_ping_does_not():
    from remus_msgs_py.ros.convert import contacts_from_cdr, lost_ping_cdr, ping_from_cdr, pointcloud_cdr
    ns, rng, brg, lost = ping_from_cdr(lost_ping_cdr(1_500_000_000))
    assert (ns, rng.size, brg.size, lost) == (1_500_000_000, 0, 0, True)
    assert contacts_from_cdr(lost_ping_cdr(7))[1].size == 0  # a reader unaware of it: no contacts
    empty = pointcloud_cdr(7, np.empty(0), np.empty(0))
    assert ping_from_cdr(empty)[3] is False
    ns, rng, brg, lost = ping_from_cdr(pointcloud_cdr(9, np.array([12.0]), np.array([0.25])))
    assert (ns, lost) == (9, False)
    np.testing.assert_array_equal(rng, [12.0])
    np.testing.assert_allclose(brg, [0.25], rtol=0, atol=1e-15)


def test_the_status_carries_the_degraded_key():
    from remus_msgs_py import contract as c
    from remus_msgs_py.ros.convert import status_from_msg, status_msg
    msg = status_msg('running', 1, 7, 60.0, degraded='sonar_lost')
    values = status_from_msg(msg)
    assert list(values) == list(c.STATUS_KEYS) and values['degraded'] == 'sonar_lost'
    assert msg.level == b'\x01' and 'degraded: sonar_lost' in msg.message
    assert status_from_msg(status_msg('running', 1, 7, 60.0))['degraded'] == ''
