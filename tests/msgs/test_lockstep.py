"""The lockstep bookkeeping: what the dynamics waits for, strict and lagging participants."""
from remus_msgs_py.lockstep import RUDDER_ANSWER, Await, Lagging, ping_due


def test_a_step_waits_for_the_rudder_and_every_strict_ack_of_its_own_stamp():
    aw = Await.start(100, frozenset({'mission'}))
    assert aw.pending == {'mission', RUDDER_ANSWER} and not aw.done
    aw = aw.with_rudder(99, 0.1).with_ack(99, 'mission')  # answers to another state
    assert not aw.done
    aw = aw.with_rudder(100, 0.2).with_rudder(100, 0.3)  # a repeat does not replace the answer
    assert aw.delta == 0.2 and not aw.done
    assert aw.with_ack(100, 'mission').done


def test_lagging_acks_are_cumulative_and_never_go_back():
    lag = Lagging.start(frozenset({'recorder', 'logger'}))
    assert lag.behind(0) == ['logger', 'recorder']
    lag = lag.with_ack(500, 'recorder').with_ack(200, 'recorder').with_ack(300, 'stranger')
    assert lag.behind(500) == ['logger'] and lag.behind(501) == ['logger', 'recorder']
    assert lag.with_ack(700, 'logger').behind(500) == []


def test_a_ping_is_due_first_and_then_from_its_period_on():
    assert ping_due(0.0, None) and not ping_due(0.4, 0.5) and ping_due(0.5, 0.5)
