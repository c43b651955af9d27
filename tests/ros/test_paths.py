"""Node paths the other integration tests never take: the odometry state input, a water current,
the realtime silence timeout and the dynamics' startup timeout.

Each ``remus-sim run`` locks a domain of its own; ``--no-record`` keeps the short runs to the
four nodes (and shows that it starts no recorder).
"""
from __future__ import annotations

import json
import re
import subprocess
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import CurrentSpec, load_scenario

import remus_msgs_py.contract as c

from .conftest import (BIN, DATA, LiveRun, assert_no_orphans, local_json, node_pids, ros_env,
                       run_sim, trajectory, wait_for)

OBSTACLE = str(DATA / 'short_obstacle.yaml')
STRAIGHT = str(DATA / 'short_straight.yaml')
CURRENT = str(DATA / 'short_current.yaml')
NODES = {'mission': 0, 'autopilot': 0, 'sonar': 0, 'dynamics': 0}


def assert_unrecorded(run_dir: Path) -> None:
    """``--no-record``: no recorder was started, so no bag, no log, no exit code of one."""
    assert not (run_dir / 'run.mcap').exists() and not (run_dir / 'recorder.log').exists()
    assert 'recorder' not in json.loads((run_dir / 'summary.json').read_text())['run']['exit_codes']


def test_sonar_and_autopilot_fed_odometry_instead_of_the_ned_state_give_the_local_result(tmp_path):
    run_dir = tmp_path / 'run'
    proc = run_sim(['run', OBSTACLE, '--json', '--run-dir', str(run_dir), '--no-record',
                    '--param', 'sonar:state_input:=odometry', '--param', 'autopilot:state_input:=odometry'])
    assert proc.returncode == 0, proc.stderr
    for node in ('sonar', 'autopilot'):  # the parameter reached the node
        assert 'state from odometry' in (run_dir / f'{node}.log').read_text(), node
    # psi travels as a quaternion: equal to round-off (then the same decisions), not bit for bit
    log = run(compile_scenario(load_scenario(OBSTACLE)))
    got = trajectory(run_dir)
    assert got.shape == log.data.shape
    np.testing.assert_allclose(got, log.data, rtol=0.0, atol=1e-12)
    doc, local = json.loads(proc.stdout), local_json(OBSTACLE)
    # the count without a deadband takes the sign of a rudder of 1e-16 rad (0.0 from the NED
    # state): round-off changes it; the deadband count is the one that means something
    assert doc.pop('rudder_reversals') > 0 and local.pop('rudder_reversals') > 0
    assert doc.keys() == local.keys()
    for key, value in local.items():
        if isinstance(value, float) or (isinstance(value, list) and value and isinstance(value[0], float)):
            np.testing.assert_allclose(doc[key], value, rtol=1e-9, err_msg=key)
        else:  # completion, waypoint times, collision, names, the deadband count: exactly
            assert doc[key] == value, key
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['run']['exit_codes'] == NODES and summary['psi_oa_max_deg'] > 1.0
    assert_unrecorded(run_dir)
    assert_no_orphans(run_dir)


def test_a_water_current_through_the_nodes_equals_the_local_run_of_the_same_file(tmp_path):
    # the run folder is reused with --force (its success path): an old file in it stays out of
    # the way, the files of this run replace the old ones
    run_dir = tmp_path / 'run'
    run_dir.mkdir()
    (run_dir / 'summary.json').write_text('{"old": true}')
    (run_dir / 'notes.txt').write_text('keep me')
    refused = run_sim(['run', CURRENT, '--json', '--run-dir', str(run_dir), '--no-record'])
    assert refused.returncode == 2 and '--force' in refused.stderr
    proc = run_sim(['run', CURRENT, '--json', '--run-dir', str(run_dir), '--no-record', '--force'])
    assert proc.returncode == 0, proc.stderr
    assert (run_dir / 'notes.txt').read_text() == 'keep me'
    assert json.loads(proc.stdout) == local_json(CURRENT)
    s = load_scenario(CURRENT)
    assert s.current == CurrentSpec(north=0.1, east=0.3)
    log = run(compile_scenario(s))
    np.testing.assert_array_equal(trajectory(run_dir), log.data)  # bit for bit, as without current
    still = run(compile_scenario(replace(s, current=CurrentSpec())))
    assert still.data.shape != log.data.shape or not np.array_equal(still.data, log.data)  # it acted
    assert json.loads((run_dir / 'summary.json').read_text())['run']['exit_codes'] == NODES
    assert_unrecorded(run_dir)
    assert_no_orphans(run_dir)


def _pids(run_dir: Path, node: str) -> list[int]:
    return node_pids(run_dir, node)


def test_a_realtime_run_whose_autopilot_goes_silent_is_aborted_at_the_silence_timeout_naming_it(tmp_path):
    run_dir = tmp_path / 'run'
    sim = LiveRun(['run', STRAIGHT, '--run-dir', str(run_dir), '--mode', 'realtime', '--rate', '2',
                   '--timeout', '2', '--no-record'])
    stopped: list[int] = []
    try:
        wait_for(run_dir / 'progress.json', 30)
        end = time.monotonic() + 30
        while json.loads((run_dir / 'progress.json').read_text() or '{}').get('t', 0.0) < 1.0:
            assert sim.popen.poll() is None and time.monotonic() < end, 'the run did not get going'
            time.sleep(0.05)
        stopped = _pids(run_dir, 'autopilot')
        assert stopped
        for pid in stopped:  # alive, in the graph, but it answers nothing any more
            subprocess.run(['kill', '-STOP', str(pid)], check=True)
        end = time.monotonic() + 30
        while not (run_dir / 'mission.json').exists():  # the dynamics' watchdog aborts the mission
            assert time.monotonic() < end, 'the mission did not end within 30 s of the silence'
            time.sleep(0.05)
    finally:
        for pid in stopped:  # so the launcher's SIGINT reaches it
            subprocess.run(['kill', '-CONT', str(pid)], check=False)
        proc = sim.finish(timeout=60)
    assert proc.returncode == 1, proc.stderr  # the mission was not completed; no process failed
    mission = json.loads((run_dir / 'mission.json').read_text())
    assert mission['state'] == 'aborted', mission
    m = re.match(rf'no rudder command on {c.RUDDER.name} for (\d+\.\d) s \(is remus-autopilot running\?\)',
                 mission['reason'])
    assert m, mission
    assert 2.0 <= float(m.group(1)) < 4.0  # at the timeout (polled every 0.1 s), not before
    assert f'mission aborted: {mission["reason"]}' in proc.stdout, proc.stdout
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['outcome'] == {'state': 'aborted', 'reason': mission['reason']}
    assert summary['run']['exit_codes'] == NODES, summary['run']  # every node stopped cleanly
    assert_no_orphans(run_dir)


def test_the_dynamics_gives_up_after_its_startup_timeout_naming_every_missing_peer(domain):
    t0 = time.monotonic()
    dyn = subprocess.run([str(BIN / 'remus-dynamics'), '--ros-args', '-p', 'lockstep.participants:=[ghost]',
                          '-p', 'lockstep.startup_timeout:=1.5'],
                         capture_output=True, text=True, timeout=60, env=ros_env(domain))
    waited = time.monotonic() - t0
    assert dyn.returncode == 3, dyn.stderr
    assert (f'gave up after 1.5 s waiting for a subscriber on {c.STATE_NED.name} (remus-sonar / '
            f'remus-autopilot); a rudder publisher on {c.RUDDER.name} (remus-autopilot); 1 ack '
            f"publishers on {c.ACK.name} (participants ['ghost']), found 0") in dyn.stderr, dyn.stderr
    assert waited >= 1.5
