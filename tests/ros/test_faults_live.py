"""Faults through the nodes, the second set (issue 13): ``rudder:jitter`` and ``state:drop`` in
lockstep equal ``remus-sim local`` bit for bit and rerun identically; ``autopilot:kill`` with
``--restart autopilot`` completes in realtime, with the gap in the bag and the health report; a
SIGSTOPped sonar in lockstep fails the run naming the sonar; a SIGSTOPped autopilot in realtime
is met by the dynamics' watchdog (centred, then aborted), which ends the mission aborted with its
reason and the run cleanly (exit 1, the bag whole)."""
from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.serialization import deserialize_message
from remus_mission.analysis.bagrun import realtime_health
from remus_mission.recording.bag import iter_raw
from remus_msgs_py import contract as c
from remus_msgs_py.cdr import read_float64_array
from remus_msgs_py.ros.convert import status_from_msg

from .conftest import assert_no_orphans, run_sim, sim_command, sim_env
from .test_faults import _local, _nodes


def _lockstep(run_dir: Path, cpu: int, sets: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(sim_command('run', 'appendix_a', '--no-record', '--run-dir', str(run_dir),
                                        '--cpu', str(cpu), '--param', 'dynamics:lockstep.resend_period:=0.05',
                                        *sets),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=sim_env())


def test_jitter_and_dropped_states_in_lockstep_equal_local_and_rerun_identically(tmp_path):
    sets = ['--set', 'duration=60', '--set', 'seed=5',
            '--fault', 'rudder:jitter=0.25', '--fault', 'state:drop=0.05']
    procs = {name: _lockstep(tmp_path / name, cpu, sets) for name, cpu in (('a1', 0), ('a2', 1))}
    for name, p in procs.items():
        out, err = p.communicate(timeout=300)
        assert p.returncode in (0, 1), err
        assert_no_orphans(tmp_path / name)
    want, _ = _local(sets, tmp_path, 'local')
    plain, _ = _local(['--set', 'duration=60'], tmp_path, 'plain')
    assert want.shape != plain.shape or not np.array_equal(want, plain)  # the jitter acted
    for name in procs:
        got, mission = _nodes(tmp_path / name)
        np.testing.assert_array_equal(got, want, err_msg=name)
        log = (tmp_path / name / 'dynamics.log').read_text()
        m = re.search(r'dropped the first copy of (\d+) states', log)
        assert m and 20 <= int(m.group(1)) <= 80, log[-2000:]  # about 5 % of 960 states, re-sent


def test_a_killed_autopilot_restarted_completes_in_realtime_and_the_gap_shows(tmp_path):
    run_dir = tmp_path / 'run'
    # 10x: at 20x on two busy CPUs the recorder loses messages, with or without the fault
    proc = run_sim(['run', 'appendix_a', '--mode', 'realtime', '--rate', '10', '--run-dir', str(run_dir),
                    '--fault', 'autopilot:kill=100', '--restart', 'autopilot', '--json'], timeout=300)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc['completed'] is True
    summary = json.loads((run_dir / 'summary.json').read_text())
    events = summary['run']['events']
    assert [e['event'] for e in events] == ['kill', 'restart'], events
    assert 100.0 <= events[0]['t'] <= 100.0 + 0.5 * 10 + 5, events  # the first report at or after t=100
    assert events[1]['code'] == -9 and summary['run']['exit_codes']['autopilot'] == 0
    health = doc['realtime']
    assert health['watchdog']['centrings'] >= 1 and health['watchdog']['aborted_t'] is None
    assert health['watchdog']['longest_silence_s'] > 0.5 and health['command_age_steps']['max'] > 100
    assert realtime_health(run_dir / 'run.mcap') == health  # the bag's last /diagnostics
    stamps = sorted(read_float64_array(m.data)[0] for m in iter_raw(run_dir / 'run.mcap', [c.DEBUG.name]))
    gaps = np.diff(stamps)
    big = int(np.argmax(gaps))
    assert gaps[big] > 10.0 and stamps[big] >= events[0]['t'] - 10.0, (stamps[big], gaps[big])  # the gap
    assert stamps[-1] > stamps[big] + gaps[big]  # and answers after it
    assert_no_orphans(run_dir)


def test_a_sonar_blackout_in_realtime_degrades_the_autopilot_over_the_window(tmp_path):
    """issue 13's done-when in realtime: the sonar publishes nothing in the window; once it has
    been silent ``sonar_silence`` (1 s) the autopilot flies keep_track, reported degraded in the
    summary, mission.json and the bag's status, and recovers when the pings come back."""
    run_dir = tmp_path / 'run'
    proc = run_sim(['run', str(Path(__file__).parent / 'data' / 'short_obstacle.yaml'), '--mode',
                    'realtime', '--rate', '5', '--fault', 'sonar:blackout=5:10', '--run-dir', str(run_dir),
                    '--json'], timeout=300)
    assert proc.returncode in (0, 1), proc.stderr
    (window,) = json.loads(proc.stdout)['degraded']
    assert window['reason'] == 'sonar_lost' and 5.9 <= window['t_start'] <= 7.0, window
    assert 10.0 <= window['t_end'] <= 11.0, window
    assert json.loads((run_dir / 'mission.json').read_text())['degraded'] == [window]
    degraded = {status_from_msg(deserialize_message(m.data, DiagnosticStatus)).get('degraded', '')
                for m in iter_raw(run_dir / 'run.mcap', [c.STATUS.name])}
    assert 'sonar_lost' in degraded and '' in degraded
    assert_no_orphans(run_dir)


def test_a_stopped_sonar_in_lockstep_fails_the_run_naming_the_sonar(tmp_path):
    run_dir = tmp_path / 'run'
    proc = run_sim(['run', 'appendix_a', '--run-dir', str(run_dir), '--no-record', '--timeout', '2',
                    '--fault', 'sonar:stop=5:1000'], timeout=120)  # long enough for a progress report
    assert proc.returncode == 3, proc.stderr
    headline = next(ln for ln in proc.stderr.splitlines() if ln.startswith('run failed: '))
    assert headline.startswith('run failed: the sonar went silent first (stopped: SIGSTOP); autopilot '
                               'exited with code 3 before the mission ended'), headline
    assert json.loads((run_dir / 'summary.json').read_text())['run']['events'][0]['event'] == 'stop'
    assert_no_orphans(run_dir)  # the stopped sonar was continued, then stopped


def test_a_stopped_autopilot_in_realtime_is_centred_then_the_watchdog_ends_the_mission_aborted(tmp_path):
    run_dir = tmp_path / 'run'
    proc = run_sim(['run', 'appendix_a', '--mode', 'realtime', '--rate', '5', '--run-dir', str(run_dir),
                    '--timeout', '2', '--param', 'dynamics:watchdog.centre_after:=0.5',
                    '--fault', 'autopilot:stop=5:1000', '--json'], timeout=120)
    assert proc.returncode == 1, proc.stderr  # the mission was not completed: no process failed
    assert 'run failed' not in proc.stderr, proc.stderr
    reason = (r'no rudder command on /remus/rudder for 2\.\d s \(is remus-autopilot running\?\); '
              r'the watchdog aborted the mission at t=[\d.]+ s after holding the rudder 0\.5 s '
              'and centring it$')
    doc = json.loads(proc.stdout)
    assert doc['completed'] is False and doc['outcome']['state'] == 'aborted', doc
    assert re.match(reason, doc['outcome']['reason']), doc['outcome']
    mission = json.loads((run_dir / 'mission.json').read_text())
    assert (mission['state'], mission['reason']) == ('aborted', doc['outcome']['reason'])
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['outcome'] == doc['outcome'] and set(summary['run']['exit_codes'].values()) == {0}
    w = json.loads((run_dir / 'realtime.json').read_text())['watchdog']
    stop_t = summary['run']['events'][0]['t']
    assert w['centrings'] == 1 and w['first_centred_t'] >= stop_t
    # about 1.5 s wall centred at 5x: 7.5 s, 120 steps of 0.0625 s (polled every 0.1 s wall)
    assert 60 <= w['centred_steps'] <= 180 and w['aborted_t'] > w['first_centred_t']
    assert doc['realtime']['watchdog'] == w
    # the bag is whole: its last health is the file's, its last status the abort, every state in it
    bag = run_dir / 'run.mcap'
    assert realtime_health(bag) == doc['realtime']
    statuses = [status_from_msg(deserialize_message(m.data, DiagnosticStatus))
                for m in iter_raw(bag, [c.STATUS.name])]
    assert statuses[-1]['state'] == 'aborted' and statuses[-1]['reason'] == mission['reason']
    states = [read_float64_array(m.data)[0] for m in iter_raw(bag, [c.STATE_NED.name])]
    assert len(states) == mission['states'] and states[-1] == w['aborted_t']
    assert_no_orphans(run_dir)
