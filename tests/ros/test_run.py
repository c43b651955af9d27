"""remus-sim run through the real node processes: outcome, summary, determinism, shutdown, errors.

Each test starts ``remus-sim run`` (which starts remus-mission, -autopilot, -sonar and -dynamics
as their own processes) on a domain of its own, checks while it runs where that matters, then
checks exit codes, the run folder and that no process was left behind.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from remus_mission.launch.cpu import free_cpus
from remus_mission.launch.procs import tail
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import load_scenario

from .conftest import (BIN, DATA, assert_no_orphans, local_json, node_pids, run_processes, run_sim,
                       sim_command, sim_env, trajectory, wait_for)

OBSTACLE = str(DATA / 'short_obstacle.yaml')
STRAIGHT = str(DATA / 'short_straight.yaml')




def test_a_run_completes_prints_the_local_summary_and_leaves_its_folder(tmp_path):
    run_dir = tmp_path / 'run'
    cpu = max(os.sched_getaffinity(0))  # asked for, so the pinning is checked on a busy machine too
    proc = run_sim(['run', OBSTACLE, '--json', '--run-dir', str(run_dir), '--cpu', str(cpu)])
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == local_json(OBSTACLE)
    for name in ('summary.json', 'mission.json', 'trajectory.csv', 'scenario.yaml',
                 'dynamics.log', 'sonar.log', 'autopilot.log', 'mission.log'):
        assert (run_dir / name).exists(), name
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['completed'] and summary['run']['exit_codes'] == {
        'mission': 0, 'autopilot': 0, 'sonar': 0, 'dynamics': 0, 'recorder': 0}  # run records by default
    assert summary['psi_oa_max_deg'] > 1.0  # the sonar saw the cluster and the avoidance acted
    assert summary['run']['cpus'] == [cpu], summary['run']  # the choice itself: tests/launch/test_cpu.py
    assert_no_orphans(run_dir)


def test_two_runs_give_identical_state_sequences_equal_to_the_runner_and_the_local_text_summary(tmp_path):
    runs = [tmp_path / 'a', tmp_path / 'b']  # one prints the JSON summary, one the text
    procs = [subprocess.Popen(sim_command('run', OBSTACLE, *fmt, '--run-dir', str(d), '--cpu', str(cpu)),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env())
             for d, fmt, cpu in zip(runs, (('--json',), ()), (0, 1))]
    outs = []
    for p in procs:
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
        outs.append(out)
    assert json.loads(outs[0]) == local_json(OBSTACLE)
    local = subprocess.run(sim_command('local', OBSTACLE), capture_output=True, text=True)
    assert outs[1] == local.stdout  # the text summary is the local one
    domains = {json.loads((d / 'summary.json').read_text())['run']['domain_id'] for d in runs}
    assert len(domains) == 2  # each run locked a domain of its own
    a, b = trajectory(runs[0]), trajectory(runs[1])
    np.testing.assert_array_equal(a, b)  # decoded doubles, bit for bit
    log = run(compile_scenario(load_scenario(OBSTACLE)))
    np.testing.assert_array_equal(a, log.data)


def test_a_mission_that_runs_out_of_time_is_reported_as_not_completed(tmp_path):
    run_dir = tmp_path / 'run'
    proc = run_sim(['run', str(DATA / 'short_timeout.yaml'), '--json', '--run-dir', str(run_dir)])
    assert proc.returncode == 1, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc == local_json(str(DATA / 'short_timeout.yaml'))
    assert not doc['completed']
    assert json.loads((run_dir / 'mission.json').read_text())['state'] == 'aborted'
    assert_no_orphans(run_dir)


@pytest.mark.parametrize('left_out, named', [
    # the autopilot gets no contacts: its contacts timeout (half the run's) stops it
    ('sonar', 'no sonar contacts on /remus/sonar/points for the state at'),
    # the dynamics' startup_timeout (3 x the run's, at least 6 s) ends the wait for its peers
    ('autopilot', 'gave up after 6 s waiting for a rudder publisher on /remus/rudder (remus-autopilot)'),
])
def test_a_missing_node_fails_with_a_timeout_naming_it(tmp_path, left_out, named):
    run_dir = tmp_path / 'run'
    t0 = time.monotonic()
    proc = run_sim(['run', OBSTACLE, '--run-dir', str(run_dir), f'--no-{left_out}', '--timeout', '2',
                    '--json'], timeout=60)
    assert proc.returncode == 3
    assert named in proc.stderr, proc.stderr
    assert 'last lines of' in proc.stderr
    doc = json.loads(proc.stdout)  # --json: the failed run's summary.json on stdout too
    assert doc == json.loads((run_dir / 'summary.json').read_text()) and doc['run']['failed']
    assert time.monotonic() - t0 < 40
    assert_no_orphans(run_dir)


def _start_run(run_dir: Path, *extra: str) -> subprocess.Popen[str]:
    return subprocess.Popen(sim_command('run', 'appendix_a', '--run-dir', str(run_dir), *extra),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env())


def test_a_run_started_as_a_background_job_still_stops_on_sigint(tmp_path):
    # `remus-sim run ... &` in a script starts with SIGINT ignored (and an ignored signal stays
    # ignored through exec): the launcher takes it back, so `kill -INT` stops the run cleanly
    run_dir = tmp_path / 'run'
    proc = subprocess.Popen(sim_command('run', 'appendix_a', '--run-dir', str(run_dir)),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env(),
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    wait_for(run_dir / 'progress.json', 30)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    codes = json.loads((run_dir / 'summary.json').read_text())['run']['exit_codes']
    assert all(code == 0 for code in codes.values()), codes
    assert 'SIGTERM to' not in (run_dir / 'launcher.log').read_text()
    assert_no_orphans(run_dir)


def test_ctrl_c_stops_every_node_cleanly(tmp_path):
    run_dir = tmp_path / 'run'
    proc = _start_run(run_dir)
    wait_for(run_dir / 'progress.json', 30)
    time.sleep(1.0)
    assert len(run_processes(run_dir)) >= 4
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    codes = json.loads((run_dir / 'summary.json').read_text())['run']['exit_codes']
    bad = {name: code for name, code in codes.items() if code != 0}
    assert not bad, (bad, {name: tail(run_dir / f'{name}.log') for name in bad})
    assert_no_orphans(run_dir)


def test_a_node_that_dies_ends_the_run_with_the_tail_of_its_log(tmp_path):
    run_dir = tmp_path / 'run'
    proc = _start_run(run_dir)
    wait_for(run_dir / 'progress.json', 30)
    sonar = node_pids(run_dir, 'sonar')
    assert sonar
    for pid in sonar:
        subprocess.run(['kill', '-KILL', str(pid)], check=False)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 3
    assert 'sonar exited' in err and 'last lines of' in err and 'sonar.log' in err
    assert_no_orphans(run_dir)


def test_realtime_mode_completes_paced_by_the_wall_clock(tmp_path):
    run_dir = tmp_path / 'run'
    t0 = time.monotonic()
    proc = run_sim(['run', STRAIGHT, '--json', '--run-dir', str(run_dir), '--mode', 'realtime',
                    '--rate', '20'], timeout=60)
    wall = time.monotonic() - t0
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc['completed']
    assert wall >= doc['mission_time'] / 20 * 0.9  # paced: not faster than the rate allows
    assert json.loads((run_dir / 'summary.json').read_text())['run']['cpus'] is None  # not pinned
    assert_no_orphans(run_dir)


def test_two_runs_on_one_machine_get_different_domains_and_cpus(tmp_path):
    free = free_cpus()
    procs = [subprocess.Popen(sim_command('run', OBSTACLE, '--run-dir', str(tmp_path / n)),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for n in ('a', 'b')]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
    runs = [json.loads((tmp_path / n / 'summary.json').read_text())['run'] for n in 'ab']
    assert len({r['domain_id'] for r in runs}) == 2
    pinned = [r['cpus'] for r in runs if r['cpus'] is not None]
    assert all(len(c) == 1 for c in pinned) and len({c[0] for c in pinned}) == len(pinned)  # never shared
    # as many pinned as CPUs were free when they started: at least as many as before them (a
    # claim another run on the machine held may have been released in between)
    assert min(2, free) <= len(pinned) <= 2, (free, runs)


def test_a_run_is_refused_the_domain_a_test_holds(tmp_path, domain):
    """What keeps the ``domain`` fixture's nodes apart from every run: the lock, not luck."""
    proc = run_sim(['run', OBSTACLE, '--run-dir', str(tmp_path / 'run'), '--domain-id', str(domain)],
                   timeout=60)
    assert proc.returncode == 2
    assert f'error: domain id {domain} is in use by another remus-sim run' in proc.stderr, proc.stderr
    assert not run_processes(tmp_path / 'run')  # refused before any node started
