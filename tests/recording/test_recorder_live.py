"""remus-recorder against a stand-in suite (tests/recording/fake_suite.py) that reports exactly
how many messages it published: nothing is lost in lockstep or free-running, Ctrl-C and SIGTERM
finalise the bag, and a bag left by SIGKILL is recovered to within a second of data."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections import Counter

import pytest

import remus_msgs_py.contract as c
from remus_mission.recording.bag import BagError, bag_info

from .checks import decode_with_mcap_ros2, decode_with_rosbags, ledger, stamp_ns
from .conftest import (BIN, FAKE_SUITE, SLOW_SUBSCRIBER, fake_suite, recorder, ros_env, sim, start, stop,
                       wait_until)

DT = 0.0625
PER_STEP = (c.CLOCK.name, c.STATE.name, c.STATE_NED.name, c.POSE.name, c.POINTS.name,
            c.SCAN.name, c.RUDDER.name, c.DEBUG.name)


def expected_counts(report: dict, own_acks: int = 0) -> dict[str, int]:
    """What the bag should hold: what was published, the recorder's own acks, and the tf it
    writes from the states (one /tf per Odometry, /tf_static once)."""
    counts = {k: v for k, v in report['counts'].items() if v}
    counts[c.ACK.name] = counts.get(c.ACK.name, 0) + own_acks
    if counts.get(c.STATE.name):
        counts.update({'/tf': counts[c.STATE.name], '/tf_static': 1})
    return counts


def test_a_lockstep_recording_holds_every_message_published_with_sim_times(tmp_path, domain):
    bag = tmp_path / 'lockstep.mcap'
    rec = recorder(bag, domain, 'lockstep.name:=recorder', 'lockstep.ping_period:=0.0')
    report = fake_suite(domain, '--steps', '300', '--lockstep', 'recorder')
    rc, _, err = stop(rec, signal.SIGTERM)
    assert rc == 0, err
    info = bag_info(bag)  # closed and indexed: no truncation error
    assert info.indexed and info.complete
    recorded = {t.name: t.message_count for t in info.topics if t.message_count}
    assert recorded == expected_counts(report, own_acks=300)
    assert all(s['missing'] == 0 and s['first_seq'] == 1 for s in ledger(bag).values())

    decoded = decode_with_mcap_ros2(bag)
    assert Counter(t for t, *_ in decoded) == Counter(recorded)
    for topic, log_ns, publish_ns, msg in decoded:
        if topic in PER_STEP:  # lockstep: every message of step i arrives while /clock = t_i
            assert log_ns == publish_ns == stamp_ns(msg), topic
    assert decode_with_rosbags(bag) == Counter(recorded)


def test_free_running_at_the_suites_20x_rate_the_recorder_loses_nothing_but_a_slow_subscriber_does(
        tmp_path, domain):
    # The suite at 20x real time publishes 20 / dt = 320 steps/s (bench_recorder.py: margin).
    bag = tmp_path / 'fast.mcap'
    rec = recorder(bag, domain)
    slow = start([sys.executable, str(SLOW_SUBSCRIBER), '10', '0.002'], domain)
    report = fake_suite(domain, '--steps', '1000', '--rate', '320', '--subscribers', '2')
    rc, _, err = stop(rec)
    slow_rc, slow_out, slow_err = stop(slow)
    assert rc == 0 and slow_rc == 0, err + slow_err
    published = expected_counts(report)
    recorded = {t.name: t.message_count for t in bag_info(bag).topics if t.message_count}
    assert recorded == published, ledger(bag)
    assert all(s['missing'] == 0 and s['first_seq'] == 1 for s in ledger(bag).values())
    received = json.loads(slow_out)
    rate = sum(published.values()) / report['elapsed']
    assert rate > 2500, f'the stand-in published only {rate:.0f} msg/s'
    assert received[c.STATE_NED.name] < published[c.STATE_NED.name], (
        'the control subscriber kept up: this test could not have seen a loss')


def test_sigkill_leaves_a_bag_that_bag_recover_restores_but_for_the_last_second(tmp_path,
                                                                                 domain):
    bag, fixed = tmp_path / 'killed.mcap', tmp_path / 'recovered.mcap'
    # dt 0.5 ms: sim time runs slower than the wall clock, so the 1 s wall-clock flush is what
    # bounds the loss (the per-second-of-log-time chunk would take several wall seconds)
    rec = recorder(bag, domain, 'lockstep.name:=recorder', 'lockstep.ping_period:=0.0',
                   'flush_period:=1.0')
    suite = subprocess.Popen([sys.executable, str(FAKE_SUITE), '--steps', '100000', '--dt', '0.0005', '--lockstep', 'recorder',
                              '--give-up', '1.5'],
                             env=ros_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    wait_until(lambda: bag.exists() and bag.stat().st_size > 200_000, 60, 'recording')
    time.sleep(1.5)
    rec.send_signal(signal.SIGKILL)
    rec.communicate()
    out, err = suite.communicate(timeout=30)
    report = json.loads(out.strip().splitlines()[-1])
    with pytest.raises(BagError, match='bag recover'):
        bag_info(bag)
    proc = sim('bag', 'recover', str(bag), str(fixed))
    assert proc.returncode == 0, proc.stderr
    info = bag_info(fixed)
    assert info.complete and info.indexed
    steps_at_kill = report['gave_up_at_step']  # the suite stalled on the state the recorder died on
    per_second = report['acked_steps_per_s']
    decoded = decode_with_mcap_ros2(fixed)
    ned = sorted({stamp_ns(m) for t, _, _, m in decoded if t == c.STATE_NED.name})  # resends
    states = len(ned)
    assert ned == [c.stamp_ns(i * 0.0005) for i in range(states)]  # a prefix, nothing missing
    lost = steps_at_kill + 1 - states
    assert 0 <= lost <= 1.2 * per_second, (lost, per_second)  # at most ~the last wall second


def test_the_recorder_refuses_to_overwrite_and_names_bad_parameters(tmp_path, domain):
    bag = tmp_path / 'exists.mcap'
    bag.write_bytes(b'not yours')
    proc = subprocess.run([str(BIN / 'remus-recorder'), '--ros-args', '-p', f'output:={bag}'],
                          env=ros_env(domain), capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and 'already exists' in proc.stderr and '--force' in proc.stderr
    assert bag.read_bytes() == b'not yours'
    proc = subprocess.run([str(BIN / 'remus-recorder'), '--ros-args', '-p',
                           f'output:={tmp_path / "x.mcap"}', '-p', 'flush_period:=0.0'],
                          env=ros_env(domain), capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and 'flush_period' in proc.stderr


def test_a_starved_passive_recorder_reports_the_loss_and_exits_4(tmp_path, domain):
    """Out of the handshake nothing can hold the publishers back: freeze the recorder (SIGSTOP)
    while the stand-in runs at 20x rates and the loss must show, never pass silently."""
    bag = tmp_path / 'starved.mcap'
    rec = recorder(bag, domain)
    # 3000 steps (about 9 s): even when the recorder's side of discovery matches seconds late
    # (it then starts at the writers' later samples, which is no loss), the freeze below still
    # falls while the suite publishes; with 1000 steps a late match once left nothing to lose
    suite = subprocess.Popen([sys.executable, str(FAKE_SUITE), '--steps', '3000', '--rate', '320'],
                             env=ros_env(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    wait_until(lambda: bag.exists() and bag.stat().st_size > 30_000, 30, 'recording')
    rec.send_signal(signal.SIGSTOP)
    time.sleep(1.5)
    rec.send_signal(signal.SIGCONT)
    suite_out, suite_err = suite.communicate(timeout=60)
    rc, _, err = stop(rec)
    assert suite.returncode == 0, suite_err
    assert rc == 4, err + suite_out
    assert 'known lost: gaps in' in err
    assert sum(s['missing'] for s in ledger(bag).values()) > 0
    proc = sim('info', str(bag))
    assert proc.returncode == 0 and 'lost:      0' not in proc.stdout


def test_remus_sim_record_records_a_live_graph_until_ctrl_c(tmp_path, domain):
    bag = tmp_path / 'cli.mcap'
    scenario = tmp_path / 's.yaml'
    scenario.write_text('name: by_hand\n')
    rec = start([str(BIN / 'remus-sim'), 'record', str(bag), '--regex', '/remus/state.*',
                 '--scenario', str(scenario)], domain)
    report = fake_suite(domain, '--steps', '50', '--rate', '100', '--wait-subscribers', '3')
    rc, _, err = stop(rec)
    assert rc == 0, err
    info = bag_info(bag)
    assert {t.name: t.message_count for t in info.topics} == {
        c.STATE.name: 50, c.STATE_NED.name: 50}
    assert info.scenario == 'name: by_hand\n'
    assert report['counts'][c.STATE.name] == 50
    proc = sim('record', str(bag), domain=domain)
    assert proc.returncode == 2 and 'exists (use --force' in proc.stderr
