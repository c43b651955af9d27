"""``remus-sim run`` records every run; info, replay and recovery on what it wrote.

The runs are the real node processes (remus-sim run, on a domain the launcher locks); the replay
tests start their own processes on a domain this test holds.
"""
from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest
import yaml
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

import remus_msgs_py.contract as c
from remus_msgs_py import tf
from remus_msgs_py.ros.convert import state_from_ned_cdr
from remus_mission.recording.bag import BagWriter, bag_info, iter_raw, parse_offered_qos
from remus_mission.recording.bag.metadata import remus_version
from remus_mission.recording.recorder import read_array_t
from remus_mission.results import read_csv

from .checks import decode_with_mcap_ros2, decode_with_rosbags, ledger, stamp_ns
from .conftest import BIN, DATA, HERE, recorder, ros_env, sim, start, stop, wait_until

SCENARIO = DATA / 'short_avoid.yaml'
DT = 0.0625
PER_STEP = (c.STATE_NED.name, c.STATE.name, c.POSE.name, c.POINTS.name, c.SCAN.name,
            c.DEBUG.name, c.RUDDER.name)
STAMPED = (c.CLOCK.name, *PER_STEP)  # /clock: with every state or once per clock_period
RUDDER_INPUTS = (c.CLOCK.name, c.STATE_NED.name, c.POINTS.name, c.PATH.name)


def run(tmp: Path, name: str, *extra: str) -> Path:
    run_dir = tmp / name
    proc = sim('run', str(SCENARIO), '--json', '--run-dir', str(run_dir), *extra)
    assert proc.returncode == 0, proc.stderr
    return run_dir


@pytest.fixture(scope='module')
def lockstep_run(tmp_path_factory) -> Path:
    return run(tmp_path_factory.mktemp('runs'), 'lockstep')


@pytest.fixture(scope='module')
def realtime_run(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp('runs')
    run(tmp, 'realtime', '--mode', 'realtime', '--rate', '20', '--record', str(tmp / 'rt.mcap'))
    return tmp


def clock_every(run_dir: Path) -> int:
    """The dynamics' steps between /clock messages, from the parameters the launcher gave it."""
    params = yaml.safe_load((run_dir / 'dynamics.params.yaml').read_text())['/**']['ros__parameters']
    return max(1, round(params['clock_period'] / params['dt']))


def check_complete(bag: Path, run_dir: Path) -> list[tuple[str, int, int, object]]:
    """Every state of the run has every per-step message, every writer's sequence numbers run
    1..n without a gap, both independent readers decode every message."""
    states = json.loads((run_dir / 'mission.json').read_text())['states']
    expected = {c.stamp_ns(i * DT) for i in range(states)}
    decoded = decode_with_mcap_ros2(bag)
    stamps: dict[str, set[int]] = defaultdict(set)
    for topic, log_ns, publish_ns, msg in decoded:
        if topic in STAMPED:
            stamps[topic].add(stamp_ns(msg))
            assert publish_ns == stamp_ns(msg), topic
    published = stamps[c.STATE_NED.name]  # realtime: a few states past the end, until stopped
    assert published == {c.stamp_ns(i * DT) for i in range(len(published))} >= expected
    for topic in PER_STEP:
        assert expected <= stamps[topic] <= published, topic
    for topic in (c.STATE.name, c.POSE.name):
        assert stamps[topic] == published, topic
    every = clock_every(run_dir)  # /clock goes out with every state or once per clock_period
    assert stamps[c.CLOCK.name] == {ns for i, ns in enumerate(sorted(published)) if i % every == 0}
    for stream, counts in ledger(bag).items():
        assert counts['first_seq'] == 1 and counts['missing'] == 0, stream
        assert counts['count'] >= counts['last_seq'], stream  # >: a transient-local re-delivery
    assert decode_with_rosbags(bag) == Counter(t for t, *_ in decoded)
    assert Counter(t for t, *_ in decoded) == {t.name: t.message_count
                                               for t in bag_info(bag).topics if t.message_count}
    check_tf(decoded)
    return decoded


def check_tf(decoded: list[tuple[str, int, int, object]]) -> None:
    """The recorder's /tf is each Odometry's pose as map -> base_link at its stamp, and
    /tf_static holds base_link -> sonar once (remus_msgs_py.tf; issue 14)."""
    odometry = [m for t, _, _, m in decoded if t == c.STATE.name]
    poses = [m.transforms for t, _, _, m in decoded if t == tf.TF]
    assert len(poses) == len(odometry) and odometry  # one /tf per Odometry the recorder took
    odometry = {stamp_ns(m): m for m in odometry}  # (a transient-local re-delivery: twice)
    for (pose,) in poses:
        ns = pose.header.stamp.sec * 1_000_000_000 + pose.header.stamp.nanosec
        assert (pose.header.frame_id, pose.child_frame_id) == ('map', 'base_link')
        p, q = odometry[ns].pose.pose.position, odometry[ns].pose.pose.orientation
        assert (pose.transform.translation.x, pose.transform.translation.y,
                pose.transform.translation.z) == (p.x, p.y, p.z)
        assert (pose.transform.rotation.z, pose.transform.rotation.w) == (q.z, q.w)
    (static,) = [m.transforms for t, _, _, m in decoded if t == tf.TF_STATIC]
    assert [(s.header.frame_id, s.child_frame_id) for s in static] == [('base_link', 'sonar')]


def test_a_lockstep_run_is_recorded_completely_with_sim_times_and_its_scenario(lockstep_run):
    bag = lockstep_run / 'run.mcap'
    decoded = check_complete(bag, lockstep_run)
    assert clock_every(lockstep_run) > 1  # lockstep's default: /clock once per simulated second
    log = (lockstep_run / 'recorder.log').read_text()
    assert 'no longer waiting' not in log, log  # it awaited every topic when it was due
    for topic, log_ns, publish_ns, msg in decoded:
        if topic in STAMPED:  # the recorder holds every message of step i before acking it
            assert log_ns == publish_ns, topic
        if topic == c.STATUS.name:  # unstamped: logged at the state that caused it, not a /clock
            assert log_ns == c.stamp_ns(float({v.key: v.value for v in msg.values}['t'])), msg
    once = [t for t, _, _, _ in decoded if t in (c.PATH.name, c.OBSTACLES.name)]
    assert sorted(once) == sorted([c.OBSTACLES.name, c.PATH.name])  # the start-up topics, once each
    states = [{v.key: v.value for v in m.values}['state'] for t, _, _, m in decoded if t == c.STATUS.name]
    mission = json.loads((lockstep_run / 'mission.json').read_text())
    assert states[0] != 'complete' and states[-1] == 'complete' == mission['state'], states
    info = bag_info(bag)
    assert info.scenario == (lockstep_run / 'scenario.yaml').read_text()
    assert info.remus_metadata['version'] == remus_version()
    rudder = {stamp_ns(m): m.position[0] for t, _, _, m in decoded if t == c.RUDDER.name}
    csv = read_csv(lockstep_run / 'trajectory.csv')
    np.testing.assert_array_equal([rudder[c.stamp_ns(t)] for t in csv['t']], csv['rudder'])
    summary = json.loads((lockstep_run / 'summary.json').read_text())
    assert summary['run']['exit_codes']['recorder'] == 0


def test_a_realtime_run_at_20x_is_recorded_completely(realtime_run):
    run_dir = realtime_run / 'realtime'
    assert not (run_dir / 'run.mcap').exists()
    assert clock_every(run_dir) == 1  # realtime's default: /clock with every state
    check_complete(realtime_run / 'rt.mcap', run_dir)


def test_a_realtime_run_reports_its_health_in_its_folder_on_diagnostics_and_in_metrics(realtime_run):
    """issue 13: the dynamics' realtime.json, the last /diagnostics the recorder took and
    `remus-sim metrics` of the bag are one and the same summary of every integrated step."""
    run_dir = realtime_run / 'realtime'
    health = json.loads((run_dir / 'realtime.json').read_text())
    states = json.loads((run_dir / 'mission.json').read_text())['states']
    assert states - 1 <= health['steps'] <= states + 2  # a few past the end, until stopped
    assert health['period_ms'] == pytest.approx(DT / 20 * 1e3)
    for key in ('lateness_ms', 'command_age_ms', 'answer_latency_ms'):
        assert set(health[key]) == {'p50', 'p99', 'max'}
        assert 0 <= health[key]['p50'] <= health[key]['p99'] <= health[key]['max'], key
    assert health['command_age_ms']['p50'] >= health['answer_latency_ms']['p50']  # + the tick's wait
    assert 0 <= health['held_steps'] <= health['steps'] and health['dropped_commands'] == 0
    counts = {t.name: t.message_count for t in bag_info(realtime_run / 'rt.mcap').topics}
    assert counts[c.DIAGNOSTICS.name] >= 1
    proc = sim('metrics', str(realtime_run / 'rt.mcap'), '--json')
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)['realtime'] == health
    assert json.loads((run_dir / 'summary.json').read_text())['realtime'] == health  # the run's own
    text = sim('metrics', str(realtime_run / 'rt.mcap')).stdout
    assert 'answer latency p50/p99/max' in text and f"held steps {health['held_steps']}" in text


# --no-record starting no recorder: tests/launch/test_plan.py (the plan) and the --no-record runs
# of tests/ros/test_paths.py (no bag, no recorder log, no recorder exit code)

def test_an_existing_bag_is_not_overwritten_by_a_run_recording_to_it(tmp_path, lockstep_run):
    existing = lockstep_run / 'run.mcap'
    before = existing.read_bytes()
    proc = sim('run', str(SCENARIO), '--run-dir', str(tmp_path / 'again'), '--record', str(existing))
    assert proc.returncode == 2 and 'exists (use --force' in proc.stderr
    assert existing.read_bytes() == before


def test_info_prints_topics_types_counts_duration_and_the_scenario(lockstep_run):
    bag = lockstep_run / 'run.mcap'
    info = bag_info(bag)
    proc = sim('info', str(bag))
    assert proc.returncode == 0, proc.stderr
    assert 'scenario:  short_avoid (corrected mode)' in proc.stdout
    assert f'duration:  {info.duration_ns / 1e9:.4f} s' in proc.stdout
    assert f'remus-sim {remus_version()}' in proc.stdout
    for t in info.topics:
        assert any(t.name in line and t.type_name in line and f' {t.message_count} ' in line
                   for line in proc.stdout.splitlines()), t.name
    doc = json.loads(sim('info', str(bag), '--json').stdout)
    assert {t['name']: t['count'] for t in doc['topics']} == {
        t.name: t.message_count for t in info.topics}
    assert doc['scenario']['name'] == 'short_avoid' and doc['lost'] == 0
    assert sim('info', str(bag), '--scenario').stdout == (lockstep_run / 'scenario.yaml').read_text()


def rudders(bag: Path) -> dict[int, float]:
    """Rudder command per answered stamp (a repeated answer must repeat the value)."""
    out: dict[int, float] = {}
    for m in iter_raw(bag, [c.RUDDER.name]):
        msg = deserialize_message(m.data, JointState)
        ns = stamp_ns(msg)
        assert out.setdefault(ns, msg.position[0]) == msg.position[0]
        out[ns] = msg.position[0]
    return out


def replay_into_autopilot(bag: Path, run_dir: Path, out: Path, domain: int,
                          *autopilot_args: str) -> dict[int, float]:
    ap = start([str(BIN / 'remus-autopilot'), '--ros-args', '--params-file',
                str(run_dir / 'autopilot.params.yaml'), *autopilot_args], domain)
    rec = recorder(out, domain, f'topics:={json.dumps([c.RUDDER.name])}')
    try:
        proc = sim('replay', str(bag), '--topics', *RUDDER_INPUTS, '--wait-for', c.RUDDER.name,
                   '--rate', '0', domain=domain, timeout=120)
        assert proc.returncode == 0, proc.stderr
    finally:
        rec_rc, _, rec_err = stop(rec)
        stop(ap)
    assert rec_rc == 0, rec_err
    return rudders(out)


def test_replaying_state_and_sonar_into_a_fresh_autopilot_reproduces_the_rudder_exactly(
        tmp_path, lockstep_run, domain):
    bag = lockstep_run / 'run.mcap'
    recorded = rudders(bag)
    same = replay_into_autopilot(bag, lockstep_run, tmp_path / 'same.mcap', domain)
    assert same == recorded  # every stamp, every double, bit for bit
    changed = replay_into_autopilot(bag, lockstep_run, tmp_path / 'changed.mcap', domain,
                                    '-p', 'autopilot.guidance.look_ahead:=12.0')
    assert changed.keys() == recorded.keys() and changed != recorded  # a regression shows


@pytest.mark.parametrize('resend_period, answered', [(0.05, True), (2.0, False)])
def test_waiting_for_an_answer_re_sends_the_step_to_a_node_that_missed_it(
        tmp_path, lockstep_run, domain, resend_period, answered):
    """A node that only answers the second copy of each state (its first was lost) is driven
    through the bag by the re-sends; without a re-send within the wait every state fails."""
    bag = lockstep_run / 'run.mcap'
    offset = bag_info(bag).duration_ns / 1e9 - 0.5
    states = [c.stamp_ns(state_from_ned_cdr(m.data)[0])
              for m in iter_raw(bag, [c.STATE_NED.name]) if m.log_time_ns >= offset * 1e9]
    deaf = start([sys.executable, str(HERE / 'deaf_answerer.py'), '2'], domain)
    try:
        proc = sim('replay', str(bag), '--topics', c.STATE_NED.name, '--start-offset', str(offset),
                   '--wait-for', c.RUDDER.name, '--rate', '0', '--wait-timeout', '0.5',
                   '--resend-period', str(resend_period), domain=domain)
    finally:
        rc, out, err = stop(deaf)
    assert rc == 0, err
    seen = {int(k): v for k, v in json.loads(out.strip().splitlines()[-1]).items()}
    assert len(states) >= 5 and set(seen) <= set(states)
    if answered:  # at least one re-send per state (more when a round trip or a match is slow)
        assert proc.returncode == 0, proc.stderr
        resent = int(proc.stderr.split(' re-sends while waiting')[0].rsplit('(', 1)[1])
        assert resent >= len(states) and set(seen) == set(states)
        assert all(n >= 2 for n in seen.values())
    else:  # no re-send within the wait: no state gets its second copy
        assert proc.returncode == 1
        assert f'error: {len(states)} states got no answer on {c.RUDDER.name}' in proc.stderr
        assert set(seen.values()) == {1} and 're-sends' not in proc.stderr


def test_a_node_under_test_that_exits_stops_the_replay_at_once(tmp_path, lockstep_run, domain):
    bag = lockstep_run / 'run.mcap'
    deaf = start([sys.executable, str(HERE / 'deaf_answerer.py'), '1', '3'], domain)
    try:
        proc = sim('replay', str(bag), '--topics', c.STATE_NED.name, '--wait-for', c.RUDDER.name,
                   '--rate', '0', '--wait-timeout', '1', domain=domain)
    finally:
        rc, out, err = stop(deaf)
    assert rc == 0, err
    assert len(json.loads(out.strip().splitlines()[-1])) >= 3
    assert proc.returncode == 1
    assert f'error: {c.RUDDER.name} has no publisher any more (did the node under test exit?)' \
        in proc.stderr
    assert proc.stderr.count('no answer on') <= 3  # not one per remaining state of the bag


def test_replay_paces_by_rate_skips_the_offset_remaps_drives_clock_and_loops(tmp_path,
                                                                             lockstep_run, domain):
    bag = lockstep_run / 'run.mcap'
    out = tmp_path / 'replayed.mcap'
    rec = recorder(out, domain, 'topics:=["/clock"]', 'regex:=/replayed/.*')
    try:
        t0 = time.monotonic()
        proc = sim('replay', str(bag), '--topics', c.STATE_NED.name, '--remap',
                   f'{c.STATE_NED.name}:=/replayed/ned', '--rate', '4', '--start-offset', '5',
                   '--wait-subscribers', '--delay', '0.5', domain=domain)
        wall = time.monotonic() - t0
    finally:
        rc, _, err = stop(rec)
    assert proc.returncode == 0 and rc == 0, proc.stderr + err
    states = [m for m in iter_raw(bag, [c.STATE_NED.name])]
    kept = {m.publish_time_ns for m in states if m.log_time_ns >= 5_000_000_000}
    got = list(iter_raw(out))
    ned = [m for m in got if m.topic == '/replayed/ned']
    # the states by their own time field: a remapped topic is no contract topic, so the recorder
    # stamps it with the latest /clock, which may already be the next step's
    assert sorted(c.stamp_ns(read_array_t(m.data)) for m in ned) == sorted(kept)
    clocks = {m.log_time_ns for m in got if m.topic == c.CLOCK.name}
    assert clocks == kept  # one /clock per step, from the bag's log times
    span = (max(kept) - min(kept)) / 1e9 / 4
    assert span + 0.5 <= wall < span + 20.0, (wall, span)  # paced, not as fast as possible

    log = tmp_path / 'looping.err'
    with log.open('w') as err_file:  # a file: the test reads it while the replay runs
        looping = subprocess.Popen([str(BIN / 'remus-sim'), 'replay', str(bag), '--topics',
                                    c.STATE_NED.name, '--rate', '0', '--loop'], env=ros_env(domain),
                                   stdout=subprocess.DEVNULL, stderr=err_file, text=True,
                                   start_new_session=True)
        try:  # playing once it has said what it leaves out (on a loaded machine, seconds after start)
            wait_until(lambda: 'pass 2 of' in log.read_text(), 60, 'the replay looping')
        finally:
            rc, _, _ = stop(looping)
    err = log.read_text()
    assert rc == 130 and 'passes' in err, err


def test_a_bag_of_foreign_topics_plays_what_it_can_and_says_what_it_skipped(tmp_path, domain):
    bag = tmp_path / 'foreign.mcap'
    with BagWriter(bag) as w:
        w.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
        w.add_topic('/vendor/blob', 'vendor_msgs/msg/Blob', definition='uint8[] data',
                    type_hash='')
        w.add_channel('/vendor/json', schema_name='', schema_encoding='', schema_data=b'',
                      message_encoding='json', metadata={})
        for i in range(20):
            ns = i * 100_000_000
            w.write('/clock', b'\x00\x01\x00\x00' + int(0).to_bytes(4, 'little')
                    + ns.to_bytes(4, 'little'), ns)
            w.write('/vendor/blob', b'\x00\x01\x00\x00\x01\x00\x00\x00\x07', ns)
            w.write('/vendor/json', b'{"a": 1}', ns)
    out = tmp_path / 'got.mcap'
    rec = recorder(out, domain, 'topics:=["/clock"]')
    proc = sim('replay', str(bag), '--rate', '10', '--wait-subscribers', domain=domain)
    rc, _, err = stop(rec)
    assert proc.returncode == 0, proc.stderr
    assert 'skipped /vendor/blob: type vendor_msgs/msg/Blob cannot be published' in proc.stderr
    assert "skipped /vendor/json: message encoding 'json'" in proc.stderr
    assert {t.name: t.message_count for t in bag_info(out).topics} == {'/clock': 20}


@pytest.fixture(scope='module')
def damaged(tmp_path_factory, lockstep_run) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp('damaged')
    # the run's messages rewritten in 16 KiB chunks: the short run fits one 768 KiB chunk
    chunked = _rechunked(lockstep_run / 'run.mcap', tmp / 'chunked.mcap', 16384)
    data = chunked.read_bytes()
    truncated, corrupt = tmp / 'truncated.mcap', tmp / 'corrupt.mcap'
    truncated.write_bytes(data[:len(data) * 2 // 3])
    info = bag_info(chunked)
    assert info.chunk_count >= 4
    middle = bytearray(data)
    with open(chunked, 'rb') as f:  # flip bytes inside the second chunk
        from mcap.reader import make_reader
        summary = make_reader(f).get_summary()
        second = sorted(summary.chunk_indexes, key=lambda i: i.chunk_start_offset)[1]
    at = second.chunk_start_offset + second.chunk_length // 2
    middle[at:at + 8] = bytes(b ^ 0xFF for b in middle[at:at + 8])
    corrupt.write_bytes(bytes(middle))
    return {'missing': tmp / 'missing.mcap', 'truncated': truncated, 'corrupt': corrupt}


def _rechunked(src: Path, dst: Path, chunk_size: int) -> Path:
    """``src``'s topics and messages written again by the project's writer in ``chunk_size``
    chunks (the scenario kept)."""
    info = bag_info(src)
    with BagWriter(dst, scenario_yaml=info.scenario, chunk_size=chunk_size) as writer:
        for t in info.topics:
            writer.add_topic(t.name, t.type_name, parse_offered_qos(t.qos_yaml) if t.qos_yaml else ())
        for m in iter_raw(src):
            writer.write(m.topic, m.data, m.log_time_ns, m.publish_time_ns)
    return dst


@pytest.mark.parametrize('kind, says', [
    ('missing', 'No such file'), ('truncated', 'Readable: '), ('corrupt', 'bag recover')])
@pytest.mark.parametrize('command', ['info', 'replay'])
def test_a_missing_truncated_or_corrupt_bag_is_one_clear_error(damaged, command, kind, says):
    proc = sim(command, str(damaged[kind]))
    assert proc.returncode == 2, proc.stdout + proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f'remus-sim {command}: error: {damaged[kind]}') and says in line


def test_bag_recover_salvages_the_truncated_run(tmp_path, damaged, lockstep_run):
    out = tmp_path / 'fixed.mcap'
    proc = sim('bag', 'recover', str(damaged['truncated']), str(out))
    assert proc.returncode == 0, proc.stderr
    fixed = bag_info(out)
    assert fixed.complete and 0 < fixed.message_count < bag_info(lockstep_run / 'run.mcap').message_count
    assert fixed.scenario == (lockstep_run / 'scenario.yaml').read_text()
    assert sim('bag', 'recover', str(damaged['truncated']), str(out)).returncode == 2  # no --force


@pytest.mark.parametrize('args, says', [
    (['--ping-period', '0.5'], '--ping-period only makes sense with --lockstep NAME'),
    (['--clock-interval', '1'], '--clock-interval only makes sense with --lockstep NAME'),
    (['--lockstep', 'rec', '--clock-interval', '-1'], '--clock-interval must be >= 0 s'),
])
def test_record_options_that_need_the_lockstep_or_a_sign_are_refused_before_recording(tmp_path, args,
                                                                                       says):
    bag = tmp_path / 'never.mcap'
    proc = sim('record', str(bag), *args)
    assert proc.returncode == 2 and says in proc.stderr, proc.stderr
    assert not bag.exists()


@pytest.mark.parametrize('args, says', [
    (['--resend-period', '0'], '--resend-period must be > 0 s'),
    (['--wait-timeout', '-1'], '--wait-timeout must be > 0 s'),
    (['--delay', '-0.5'], '--delay must be >= 0 s'),
    (['--start-offset', '999'], '--start-offset 999 s is past the end of'),
    (['--remap', '/remus/nosuch:=/x'], '--remap of /remus/nosuch: not among the topics played'),
    (['--topics', '/remus/state/ned', '--wait-for', '/my/rudder'],
     '--wait-for /my/rudder: neither recorded in'),
])
def test_replay_options_that_cannot_play_are_refused_before_playing(lockstep_run, args, says):
    proc = sim('replay', str(lockstep_run / 'run.mcap'), *args)
    assert proc.returncode == 2 and says in proc.stderr, proc.stderr
    assert 'published' not in proc.stderr


def test_info_and_replay_take_a_rosbag2_directory(tmp_path, lockstep_run, domain):
    folder = tmp_path / 'bag'
    folder.mkdir()
    (folder / 'run.mcap').write_bytes((lockstep_run / 'run.mcap').read_bytes())
    assert sim('bag', 'metadata', str(folder / 'run.mcap')).returncode == 0
    proc = sim('info', str(folder))
    assert proc.returncode == 0 and f'bag:       {folder / "run.mcap"}' in proc.stdout, proc.stderr
    proc = sim('replay', str(folder), '--topics', c.PATH.name, domain=domain)
    assert proc.returncode == 0 and 'published 2 messages on 2 topics' in proc.stderr, proc.stderr
    (folder / 'other.mcap').write_bytes(b'')
    proc = sim('info', str(folder))
    assert proc.returncode == 2 and 'exactly one .mcap file, found 2' in proc.stderr


def counts(bag: Path) -> dict[str, int]:
    return {t.name: t.message_count for t in bag_info(bag).topics if t.message_count}


def test_replay_publishes_exactly_the_topics_its_regex_topics_and_exclude_select_without_clock(
        tmp_path, lockstep_run, domain):
    bag = lockstep_run / 'run.mcap'
    recorded = counts(bag)
    regex, exclude, named = r'/remus/(state|sonar)/.*', r'/remus/sonar/scan', c.PATH.name
    expected = {t: n for t, n in recorded.items()
                if (t == named or re.fullmatch(regex, t)) and not re.fullmatch(exclude, t)}
    assert len(expected) >= 3 and c.CLOCK.name in recorded  # a selection, and a /clock to leave out
    out = tmp_path / 'seen.mcap'  # a witness of everything on the domain, /clock subscribed at once
    rec = recorder(out, domain, 'use_sim_time:=false', 'topics:=["/clock"]', 'regex:=/.*',
                   'exclude:=/rosout|/parameter_events')
    proc = sim('replay', str(bag), '--topics', named, '--regex', regex, '--exclude', exclude, '--no-clock',
               '--rate', '10', '--wait-subscribers', '--delay', '1', domain=domain)
    rc, _, err = stop(rec)
    assert proc.returncode == 0 and rc == 0, proc.stderr + err
    assert f'published {sum(expected.values())} messages on {len(expected)} topics' in proc.stderr
    assert counts(out) == expected  # no /clock, nothing unselected, every selected message
    assert all(s['missing'] == 0 for s in ledger(out).values())


def test_record_holds_exactly_the_topics_its_topics_or_exclude_select(tmp_path, lockstep_run, domain):
    bag = lockstep_run / 'run.mcap'
    played = (c.STATE_NED.name, c.POINTS.name, c.SCAN.name, c.RUDDER.name, c.PATH.name)
    named, exclude = (c.STATE_NED.name, c.SCAN.name), r'/remus/sonar/scan|/remus/state/.*'
    contract = {t.name for t in c.TOPICS}
    # every played topic has exactly one of the two as its subscriber: --wait-subscribers then
    # waits for the very recorder that must hold it
    assert all(re.fullmatch(exclude, t) for t in named)
    assert set(played) == set(named) | {t for t in played if not re.fullmatch(exclude, t)}
    outs = {'topics': tmp_path / 'topics.mcap', 'exclude': tmp_path / 'exclude.mcap'}
    outs['topics'].write_bytes(b'an old bag')  # replaced with --force (its success path)
    refused = sim('record', str(outs['topics']), '--topics', *named, domain=domain)
    assert refused.returncode == 2 and 'exists (use --force' in refused.stderr
    recs = {'topics': start([str(BIN / 'remus-sim'), 'record', str(outs['topics']), '--topics', *named,
                             '--force', '--domain-id', str(domain)], domain),
            'exclude': start([str(BIN / 'remus-sim'), 'record', str(outs['exclude']), '--exclude', exclude,
                              '--domain-id', str(domain)], domain)}
    try:
        # paced at 10x: a passive recorder keeps up; as fast as possible a starved one can fall
        # behind the players' history and lose messages (it says so: 94 once under a CPU hog)
        proc = sim('replay', str(bag), '--topics', *played, '--rate', '10', '--wait-subscribers',
                   '--delay', '1', domain=domain)
    finally:
        stopped = {k: stop(r) for k, r in recs.items()}
    assert proc.returncode == 0, proc.stderr
    for k, (rc, _, err) in stopped.items():
        assert rc == 0, (k, err)
    recorded = counts(bag)
    assert counts(outs['topics']) == {t: recorded[t] for t in named}
    got = counts(outs['exclude'])
    assert c.CLOCK.name in got  # the replay's /clock: a contract topic not excluded
    got.pop(c.CLOCK.name)
    assert got == {t: recorded[t] for t in played if t in contract and not re.fullmatch(exclude, t)}
    for out in outs.values():
        assert all(s['missing'] == 0 for s in ledger(out).values()), out
