"""The player's pure core: selection, per-step order, timing, offset with latched topics, remaps."""
from __future__ import annotations

import pytest

import remus_msgs_py.contract as c
from remus_mission.recording.bag import OfferedQos, RawMessage, offered_qos_yaml
from remus_mission.recording.replay import (Readers, ReplayOptions, Settle, clock_cdr, is_latched,
                                           new_matches, parse_remaps, plan_steps, publisher_gone,
                                           select_topics, unmatched)

LATCHED = offered_qos_yaml([OfferedQos(durability='transient_local', depth=1)])
DT = 62_500_000


def msg(topic: str, log_ns: int, tag: bytes = b'') -> RawMessage:
    return RawMessage(topic, '', tag or topic.encode(), log_ns, log_ns, '')


def step(i: int, order: tuple[str, ...]) -> list[RawMessage]:
    return [msg(t, i * DT, f'{t}#{i}'.encode()) for t in order]


RECORDED = [('/clock', 'rosgraph_msgs/msg/Clock', 'cdr'),
            ('/remus/state/ned', 'std_msgs/msg/Float64MultiArray', 'cdr'),
            ('/remus/sonar/points', 'sensor_msgs/msg/PointCloud2', 'cdr'),
            ('/vendor/blob', 'vendor_msgs/msg/Blob', 'cdr'),
            ('/vendor/json', 'vendor/Json', 'json')]


def test_foreign_types_and_encodings_are_skipped_with_the_reason():
    playable = {'rosgraph_msgs/msg/Clock', 'std_msgs/msg/Float64MultiArray',
                'sensor_msgs/msg/PointCloud2'}
    sel = select_topics(RECORDED, ReplayOptions(), playable)
    assert [n for n, _ in sel.play] == ['/clock', '/remus/state/ned', '/remus/sonar/points']
    reasons = dict(sel.skipped)
    assert 'not installed' in reasons['/vendor/blob'] and 'json' in reasons['/vendor/json']


def test_topics_are_chosen_by_name_or_regex_minus_exclusions_and_typos_are_reported():
    opts = ReplayOptions(topics=('/clock', '/remus/rudder'), regex=r'/remus/.*',
                         exclude=r'/remus/sonar/.*')
    sel = select_topics(RECORDED, opts)
    assert [n for n, _ in sel.play] == ['/clock', '/remus/state/ned']
    assert dict(sel.skipped)['/remus/sonar/points'] == 'excluded'
    assert dict(sel.skipped)['/remus/rudder'] == 'not in the bag'
    assert dict(sel.skipped)['/vendor/blob'] == 'not selected'


def test_within_a_step_the_clock_then_the_state_then_the_contacts_go_out():
    recorded = step(0, ('/remus/sonar/points', '/remus/rudder', '/remus/state/ned', '/clock',
                        '/vendor/x', '/remus/state/ned'))
    (only,) = plan_steps(recorded, ReplayOptions(), first_ns=0)
    assert [t for t, _, _ in only.messages] == ['/clock', '/remus/state/ned', '/remus/state/ned',
                                                '/remus/sonar/points', '/remus/rudder',
                                                '/vendor/x']
    assert only.clock is None  # the bag's own /clock is played


def test_steps_are_due_at_their_log_time_over_the_rate_with_a_clock_each():
    recorded = [m for i in range(4) for m in step(i, ('/remus/state/ned',))]
    steps = list(plan_steps(recorded, ReplayOptions(rate=2.0), first_ns=0))
    assert [s.due for s in steps] == pytest.approx([0.0, 0.03125, 0.0625, 0.09375], abs=1e-12)
    assert [s.clock for s in steps] == [clock_cdr(i * DT) for i in range(4)]
    fast = list(plan_steps(recorded, ReplayOptions(rate=0.0, clock=False), first_ns=0))
    assert [s.due for s in fast] == [0.0] * 4 and all(s.clock is None for s in fast)


def test_steps_between_recorded_clocks_get_a_clock_of_their_own_unless_it_is_remapped_away():
    # the dynamics published /clock with every fourth state (clock_period)
    recorded = [m for i in range(8) for m in step(i, ('/clock',) * (i % 4 == 0) + ('/remus/state/ned',))]
    steps = list(plan_steps(recorded, ReplayOptions(), first_ns=0))
    assert [s.clock for s in steps] == [None if i % 4 == 0 else clock_cdr(i * DT) for i in range(8)]
    away = list(plan_steps(recorded, ReplayOptions(remap=(('/clock', '/bag/clock'),)), first_ns=0))
    assert [s.clock for s in away] == [clock_cdr(i * DT) for i in range(8)]


def test_an_offset_skips_data_but_keeps_the_last_latched_message():
    recorded = [msg('/remus/mission/path', 0, b'old'), msg('/remus/mission/path', DT, b'new')]
    recorded += [m for i in range(16) for m in step(i, ('/remus/state/ned',))]
    recorded.sort(key=lambda m: m.log_time_ns)
    steps = list(plan_steps(recorded, ReplayOptions(start_offset=0.5), first_ns=0,
                            latched={'/remus/mission/path'}))
    assert steps[0].messages == (('/remus/mission/path', b'new', DT),)
    assert steps[0].log_time_ns == 8 * DT
    assert [s.messages[0][1] for s in steps[1:]] == [f'/remus/state/ned#{i}'.encode()
                                                     for i in range(8, 16)]
    assert steps[1].due == 0.0


def test_remaps_and_options_are_checked():
    assert parse_remaps(['/a:=/b']) == (('/a', '/b'),)
    with pytest.raises(ValueError, match='expected /recorded/topic:=/published/topic'):
        parse_remaps(['/a=/b'])
    with pytest.raises(ValueError, match='two topics to one name'):
        ReplayOptions(remap=(('/a', '/c'), ('/b', '/c')))
    with pytest.raises(ValueError, match='rate must be >= 0'):
        ReplayOptions(rate=-1.0)
    with pytest.raises(ValueError, match='not a regular expression'):
        ReplayOptions(regex='[')


def test_latched_topics_are_recognised_from_the_recorded_qos():
    assert is_latched(LATCHED, 'x')
    assert not is_latched(offered_qos_yaml([OfferedQos()]), 'x')
    assert not is_latched('not: [valid', 'x')
    assert c.PATH.qos.durability == 'transient_local'


def test_a_contract_topic_is_latched_as_the_contract_says_not_as_its_recorded_offer():
    """A replay from an offset plays the last message before it only for the topics the
    contract latches, whatever a recorded publisher offered."""
    assert not is_latched(LATCHED, 'x', c.STATE_NED.name)
    assert is_latched(offered_qos_yaml([OfferedQos()]), 'x', c.PATH.name)
    assert is_latched(LATCHED, 'x', '/foreign/latched')


def test_the_player_waits_for_every_discovered_reader_and_a_graph_that_holds_still():
    view = [Readers('/clock', 2, 2), Readers('/remus/state/ned', 1, 1),
            Readers('/remus/sonar/points', 1, 0), Readers('/remus/mission/path', 0, 0)]
    assert unmatched(view) == ['/remus/sonar/points']  # discovered, not matched yet
    assert unmatched([Readers('/x', 1, 3)]) == []  # matched before the graph shows them
    settle = Settle(0.5)
    assert not settle.update(('a', 1), 10.0)
    assert not settle.update(('a', 1), 10.4)
    assert not settle.update(('a', 2), 10.6)  # a further endpoint: the wait starts over
    assert settle.update(('a', 2), 11.1)
    assert Settle(0.0).update('x', 0.0)


def test_a_new_match_is_noticed_and_gone_means_seen_then_vanished():
    assert new_matches({'/a': 1, '/b': 0}, {'/a': 1, '/b': 1}) == ['/b']
    assert new_matches({'/a': 2}, {'/a': 1}) == []  # a reader left
    assert new_matches({}, {'/a': 1}) == ['/a']
    assert not publisher_gone(set(), set())  # never seen: not yet discovered, not gone
    assert not publisher_gone({b'1'}, {b'1'})
    assert not publisher_gone({b'1'}, {b'2'})  # another publisher took over
    assert publisher_gone({b'1', b'2'}, set())
