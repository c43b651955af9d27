"""remus_dynamics.health: the realtime run's lateness, command ages and counts (issue 13)."""
import pytest

from remus_dynamics.health import RealtimeHealth, flat, percentiles, unflat


def test_percentiles_and_their_empty_case():
    assert percentiles([]) == {'p50': None, 'p99': None, 'max': None}
    got = percentiles([float(v) for v in range(1, 101)])
    assert got['p50'] == pytest.approx(50.5) and got['p99'] == pytest.approx(99.01) and got['max'] == 100.0


def test_a_step_on_a_fresh_command_is_not_held_and_its_age_is_wall_time_since_its_state():
    h = RealtimeHealth(period=0.01)
    h.published(0, 10.000)
    h.answered(0, 10.002)
    h.integrated(0, wall=10.0101, due=10.0100, answered=0)  # on time, the answer to state 0
    h.published(1, 10.0102)
    h.integrated(1, wall=10.0350, due=10.0200, answered=0)  # 15 ms late, on state 0's answer
    s = h.summary()
    assert s['steps'] == 2 and s['held_steps'] == 1 and s['late_steps'] == 1
    assert s['command_age_steps'] == {'p50': 0.5, 'p99': pytest.approx(0.99), 'max': 1.0}
    assert s['command_age_ms']['max'] == pytest.approx(35.0)
    assert s['lateness_ms']['max'] == pytest.approx(15.0)
    assert s['answer_latency_ms']['max'] == pytest.approx(2.0)
    assert h.level() == 1  # half the steps held: WARN


def test_only_the_first_answer_to_a_state_counts_and_late_and_dropped_commands_are_counted():
    h = RealtimeHealth(period=0.01)
    h.published(3, 1.0)
    h.answered(3, 1.004)
    h.answered(3, 1.009)  # a resend or a second autopilot
    h.answered(7, 1.010)  # a state never published here
    h.late_command()
    h.dropped_command()
    h.integrated(3, wall=1.01, due=1.01, answered=None)  # before any command: the initial hold
    s = h.summary()
    assert s['answer_latency_ms']['max'] == pytest.approx(4.0) and len(h.answer_latency) == 1
    assert (s['late_commands'], s['dropped_commands'], s['no_command_steps'], s['held_steps']) == (1, 1, 1, 1)


def test_the_flat_form_is_key_value_strings():
    h = RealtimeHealth(period=0.01)
    h.integrated(0, 1.0, 1.0, None)
    kv = dict(flat(h.summary()))
    assert kv['held_steps'] == '1' and kv['lateness_ms.max'] == '0.0' and kv['command_age_ms.p99'] == ''
    h.integrated(1, 1.0 + 1 / 3, 1.0, 0)
    assert unflat(flat(h.summary())) == h.summary()  # exact both ways
