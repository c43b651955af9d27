"""The recorder's pure core: topic selection, stamps read from CDR, the lockstep gate, loss counts."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

import remus_msgs_py.contract as c
from remus_mission.recording.bag import message_definition
from remus_mission.recording.recorder import (LockstepParams, RecorderParams, SequenceLedger, StepGate,
                                    TopicFilter, ack_key, gate_expire, gate_plan, gate_receive,
                                    join_topics, read_array_t, read_frame_id, read_stamp,
                                    stamp_rule, drain_quiet_needed, COMPLETE_QUIET_S)
from remus_msgs_py.ros import convert as cv
from remus_msgs_py.params import ConfigError, build

NS = 1_234_567_891_011


def contract_messages(ns: int) -> dict[str, object]:
    """One message per contract topic stamped ``ns`` where the type has a stamp."""
    t = ns / 1e9
    x = (1.0, 2.0, 0.3, 0.0, 0.01)
    rng, brg = np.array([10.0, 20.0]), np.array([0.1, -0.2])
    return {
        c.CLOCK.name: cv.clock_msg(ns), c.STATE.name: cv.odometry_msg(ns, x, 1.5),
        c.STATE_NED.name: cv.state_ned_msg(t, x), c.POSE.name: cv.pose_msg(ns, x),
        c.PATH.name: cv.path_msg((0.0, 0.0), [(10.0, 0.0)]),
        c.OBSTACLES.name: cv.obstacle_markers(['a'], [np.array([[1.0, 2.0]])]),
        c.STATUS.name: cv.status_msg('running', 0, 1, t),
        c.POINTS.name: cv.pointcloud_from_contacts(ns, rng, brg),
        c.SCAN.name: cv.laserscan_from_contacts(ns, rng, brg, max_range=110.0, half_fov=1.0),
        c.RUDDER.name: cv.rudder_msg(ns, 0.1),
        c.DEBUG.name: cv.debug_msg([t] + [0.0] * (len(c.DEBUG_FIELDS) - 1)),
        c.ACK.name: cv.ack_msg(ns, 'recorder'),
        c.DIAGNOSTICS.name: _diagnostics(ns),
    }


def _diagnostics(ns: int):
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    msg = DiagnosticArray()
    msg.header.stamp = Time(sec=ns // 10**9, nanosec=ns % 10**9)
    msg.status = [DiagnosticStatus(level=b'\x01', name=c.HEALTH_STATUS, message='m', hardware_id='h',
                                   values=[KeyValue(key='held_steps', value='3'),
                                           KeyValue(key='lateness_ms.p99', value='0.25')])]
    return msg


def test_a_diagnostic_array_from_rclpy_reads_back_with_the_contracts_reader():
    from remus_msgs_py.cdr import read_diagnostic_array
    ns, statuses = read_diagnostic_array(serialize_message(_diagnostics(NS)))
    assert ns == NS and len(statuses) == 1
    s = statuses[0]
    assert (s.level, s.name, s.message, s.hardware_id) == (1, c.HEALTH_STATUS, 'm', 'h')
    assert s.values == (('held_steps', '3'), ('lateness_ms.p99', '0.25'))


@pytest.mark.parametrize('topic', [t.name for t in c.TOPICS])
def test_the_sender_stamp_of_every_contract_topic_is_read_from_its_cdr_bytes(topic):
    spec = c.topic_by_name(topic)
    data = serialize_message(contract_messages(NS)[topic])
    rule = stamp_rule(topic, spec.type, message_definition(spec.type))
    expected = {c.PATH.name: 0, c.OBSTACLES.name: None, c.STATUS.name: None,
                c.STATE_NED.name: c.stamp_ns(NS / 1e9), c.DEBUG.name: c.stamp_ns(NS / 1e9)}
    assert read_stamp(rule, data) == expected.get(topic, NS)


def test_the_array_time_is_found_behind_layout_dimensions_and_in_big_endian():
    msg = Float64MultiArray(data=[12.5, 1.0, 2.0])
    msg.layout.dim = [MultiArrayDimension(label='rows', size=3, stride=3),
                      MultiArrayDimension(label='x', size=1, stride=1)]
    msg.layout.data_offset = 0
    assert read_array_t(serialize_message(msg)) == 12.5
    big = b'\x00\x00\x00\x00' + (0).to_bytes(4, 'big') + (0).to_bytes(4, 'big') \
        + (1).to_bytes(4, 'big') + bytes(4) + np.array([7.25], '>f8').tobytes()
    assert read_array_t(big) == 7.25
    assert read_array_t(serialize_message(Float64MultiArray())) is None
    assert read_array_t(b'\x00\x01') is None


def test_the_ack_participant_is_its_frame_id():
    assert read_frame_id(serialize_message(cv.ack_msg(NS, 'mission'))) == 'mission'
    assert read_frame_id(b'\x00\x01\x00\x00garbage') is None


def test_topics_are_selected_by_name_or_regex_and_excluded_by_regex():
    f = TopicFilter(frozenset({'/clock', '/remus/rudder'}), regex=r'/remus/sonar/.*',
                    exclude=r'/remus/sonar/scan')
    assert [f(t) for t in ('/clock', '/remus/rudder', '/remus/sonar/points', '/remus/sonar/scan',
                           '/remus/state', '/rosout')] == [True, True, True, False, False, False]


@pytest.mark.parametrize('data, field', [
    ({'flush_period': 0.0}, 'flush_period'),
    ({'regex': '(('}, 'regex'),
    ({'topics': [], 'regex': ''}, 'nothing to record'),
    ({'lockstep': {'timeout': -1.0}}, 'lockstep.timeout'),
    ({'lockstep': {'name': 'recorder', 'peers': ['recorder']}}, 'peers'),
    ({'lockstep': {'nmae': 'recorder'}}, 'lockstep.nmae'),
])
def test_bad_recorder_parameters_are_named(data, field):
    with pytest.raises(ConfigError, match=field.replace('.', r'\.')):
        build(RecorderParams, data, 'remus-recorder parameters')


def plan(**kw):
    names = [t.name for t in c.TOPICS]
    return gate_plan(LockstepParams(name='recorder', **kw), names)


def test_a_passive_recorder_or_one_without_the_state_topic_has_no_gate():
    assert gate_plan(LockstepParams(), [c.STATE_NED.name]) is None
    assert gate_plan(LockstepParams(name='r'), [c.RUDDER.name]) is None
    assert gate_plan(LockstepParams(name='r', acknowledge=False), [c.STATE_NED.name]) is None
    assert join_topics(LockstepParams(name='r', acknowledge=False),
                       [c.STATE_NED.name, c.PATH.name]) == {c.STATE_NED.name}


def test_the_join_awaits_the_missions_start_up_topics_but_no_step_does():
    # the path, obstacles and status are published once, before the first step: a recorder that
    # joined before matching them could miss them in a run shorter than discovery
    recorded = [c.STATE_NED.name, c.PATH.name, c.OBSTACLES.name, c.STATUS.name, c.CLOCK.name]
    at_start = (c.PATH.name, c.OBSTACLES.name, c.STATUS.name)
    assert join_topics(LockstepParams(name='r'), recorded) == {c.STATE_NED.name, c.CLOCK.name}
    assert set(at_start) <= join_topics(LockstepParams(name='r', at_start=at_start), recorded)
    assert join_topics(LockstepParams(), recorded) == frozenset()  # passive: never joins
    plan = gate_plan(LockstepParams(name='r', at_start=at_start), recorded)
    assert plan is not None and not ({c.PATH.name, c.OBSTACLES.name, c.STATUS.name}
                                     & (plan.per_step | plan.per_ping | plan.per_clock))


def test_a_step_is_acknowledged_only_when_every_expected_message_is_in():
    p = plan(ping_period=0.0)
    gate = StepGate()
    gate, acks = gate_receive(p, gate, c.CLOCK.name, 0)
    assert acks == ()
    gate, acks = gate_receive(p, gate, c.STATE_NED.name, 0, 0.0)
    assert acks == ()
    rest = [c.STATE.name, c.POSE.name, c.POINTS.name, c.SCAN.name, c.DEBUG.name, c.RUDDER.name]
    for name in rest[:-1]:
        gate, acks = gate_receive(p, gate, name, 0)
        assert acks == (), name
    gate, acks = gate_receive(p, gate, rest[-1], 0)
    assert acks == (0,) and gate.acked == 0 and not gate.open


def test_the_drain_ends_at_once_only_when_every_step_is_complete_and_the_mission_ended():
    p = plan(ping_period=0.0)
    complete = StepGate()
    opened, _ = gate_receive(p, complete, c.STATE_NED.name, 0, 0.0)
    early, _ = gate_receive(p, complete, c.RUDDER.name, 5)  # an answer before its state
    assert opened.open and early.early and not complete.open
    assert drain_quiet_needed(0.3, p, complete, True) == 0.0
    assert drain_quiet_needed(0.3, p, complete, False) == COMPLETE_QUIET_S
    assert drain_quiet_needed(0.05, p, complete, False) == 0.05
    for gate in (opened, early):  # a step still incomplete: wait the full quiet time
        assert drain_quiet_needed(0.3, p, gate, True) == 0.3
    assert drain_quiet_needed(0.3, None, complete, True) == 0.3  # not a lockstep participant


def test_the_mission_state_and_time_are_read_from_a_serialised_status_and_garbage_is_no_end():
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from remus_mission.recording.recorder_node import _mission_status
    for state in c.MISSION_STATES:
        data = serialize_message(cv.status_msg(state, 0, 1, 10.5625))
        assert _mission_status(data, DiagnosticStatus) == (state, 10.5625)
    assert _mission_status(b'\x00\x01\x00\x00garbage', DiagnosticStatus) == ('', None)
    assert _mission_status(serialize_message(DiagnosticStatus()), DiagnosticStatus) == ('', None)
    for bad in ('x', 'nan', '-1', '1e12'):  # a foreign status's t: logged at the current time
        msg = DiagnosticStatus(values=[KeyValue(key='state', value='running'), KeyValue(key='t', value=bad)])
        assert _mission_status(serialize_message(msg), DiagnosticStatus) == ('running', None)
    assert c.MISSION_ENDED == {'complete', 'aborted'}


def test_answers_that_arrive_before_their_state_count_and_stale_ones_do_not():
    p = plan(per_step=(c.STATE_NED.name, c.RUDDER.name), per_ping=(), per_clock=())
    gate = StepGate()
    gate, acks = gate_receive(p, gate, c.RUDDER.name, 62_500_000)  # before its state
    gate, acks = gate_receive(p, gate, c.STATE_NED.name, 0, 0.0)
    assert acks == ()
    gate, acks = gate_receive(p, gate, c.RUDDER.name, 0)
    assert acks == (0,)
    gate, acks = gate_receive(p, gate, c.STATE_NED.name, 62_500_000, 0.0625)
    assert acks == (62_500_000,)  # its rudder was already in
    gate, acks = gate_receive(p, gate, c.RUDDER.name, 0)  # a late repeat of an acked step
    assert acks == () and not gate.early


def steps_that_wait_for(p, topic: str, steps: int = 9) -> list[bool]:
    """Feed ``steps`` states at dt 0.0625 s; for each, whether its ack waited for ``topic``
    (which is then delivered and must release it)."""
    gate = StepGate()
    waited = []
    for i in range(steps):
        t = i * 0.0625
        ns = c.stamp_ns(t)
        gate, acks = gate_receive(p, gate, c.STATE_NED.name, ns, t)
        waited.append(acks == ())
        if acks == ():
            gate, acks = gate_receive(p, gate, topic, ns)
            assert acks == (ns,)
    return waited


def test_contacts_are_awaited_only_when_a_ping_is_due():
    p = plan(per_step=(c.STATE_NED.name,), per_ping=(c.POINTS.name,), ping_period=0.25, per_clock=())
    assert steps_that_wait_for(p, c.POINTS.name) == [True, False, False, False, True, False,
                                                     False, False, True]


def test_the_clock_is_awaited_only_with_the_states_the_dynamics_sends_it_with():
    p = plan(per_step=(c.STATE_NED.name,), per_ping=(), clock_interval=0.25)
    assert steps_that_wait_for(p, c.CLOCK.name) == [True, False, False, False, True, False,
                                                    False, False, True]
    every_state = plan(per_step=(c.STATE_NED.name,), per_ping=())  # clock_interval 0
    gate, acks = gate_receive(every_state, StepGate(), c.STATE_NED.name, 62_500_000, 0.0625)
    assert acks == ()


def test_a_resent_state_is_acknowledged_again_and_peers_are_awaited():
    p = plan(per_step=(c.STATE_NED.name,), per_ping=(), per_clock=(), peers=('mission',))
    gate, acks = gate_receive(p, StepGate(), c.STATE_NED.name, 0, 0.0)
    assert acks == ()
    gate, acks = gate_receive(p, gate, ack_key('mission'), 0)
    assert acks == (0,)
    gate, acks = gate_receive(p, gate, c.STATE_NED.name, 0, 0.0)
    assert acks == (0,)


def test_a_topic_that_never_comes_is_dropped_after_the_timeout():
    p = plan(per_step=(c.STATE_NED.name, c.RUDDER.name, c.DEBUG.name), per_ping=(), per_clock=())
    gate, _ = gate_receive(p, StepGate(), c.STATE_NED.name, 0, 0.0)
    gate, _ = gate_receive(p, gate, c.RUDDER.name, 0)
    p2, gate, acks, dropped = gate_expire(p, gate)
    assert acks == (0,) and dropped == {c.DEBUG.name}
    gate, acks = gate_receive(p2, gate, c.STATE_NED.name, 1, 1e-9)
    gate, acks = gate_receive(p2, gate, c.RUDDER.name, 1)
    assert acks == (1,)


def test_the_ledger_counts_gaps_per_writer():
    ledger = SequenceLedger()
    for seq in (1, 2, 3, 5, 6, 6):
        ledger.note('/a', seq)
    for seq in (4, 5):
        ledger.note('/b', seq)
    a, b = ledger.streams['/a'], ledger.streams['/b']
    assert (a.count, a.first, a.last, a.missing, a.disordered) == (6, 1, 6, 1, 1)
    assert (b.first, b.missing) == (4, 0)
    assert ledger.missing == 1
