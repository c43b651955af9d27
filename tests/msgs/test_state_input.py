"""The shared state subscription (remus_msgs_py.ros.state_input) with a stand-in node: which
topic per state_input, bit-exact NED states, Odometry headings unwrapped, bad messages counted."""
import math

import pytest

from remus_msgs_py import contract as c
from remus_msgs_py.params import ConfigError
from remus_msgs_py.ros import convert as cv
from remus_msgs_py.ros.nodes import BadMessages
from remus_msgs_py.ros.state_input import StateInput


class StandInNode:
    """Keeps what create_subscription was given."""

    def __init__(self):
        self.subscriptions = []

    def create_subscription(self, msg_type, topic, callback, qos, raw=False):
        self.subscriptions.append((msg_type, topic, callback, raw))
        return self.subscriptions[-1]


class Log:
    def __init__(self):
        self.lines = []

    def warning(self, line):
        self.lines.append(line)


def _input(kind):
    node, got, bad = StandInNode(), [], BadMessages(Log())
    state = StateInput(node, kind, lambda t, ns, x: got.append((t, ns, x)), bad, source='test')
    return node, state, got, bad


def test_ned_reads_the_raw_state_array_bit_exactly():
    node, state, got, bad = _input('ned')
    [(_, topic, callback, raw)] = node.subscriptions
    assert topic == c.STATE_NED.name and raw and callback == state.on_ned
    x = (1.0 / 3.0, -2.0e-17, 7.0 * math.pi, 0.1, -0.01)
    callback(cv.state_ned_cdr(12.5, x))
    callback(cv.state_ned_cdr(float('nan'), x))
    assert got == [(12.5, c.stamp_ns(12.5), x)] and bad.count == 1


def test_odometry_headings_are_unwrapped_to_the_previous_one():
    node, state, got, bad = _input('odometry')
    [(_, topic, callback, raw)] = node.subscriptions
    assert topic == c.STATE.name and not raw
    headings = [3.0, 3.1, 3.2, 6.0, 9.0, 9.3 - 4.0 * math.pi]  # turning to starboard; the last wrapped
    for i, psi in enumerate(headings):
        callback(cv.odometry_msg(i * 100_000_000, (10.0, 20.0, psi, 0.0, 0.0), 1.5))
    psi = [x[2] for _, _, x in got]
    assert psi[:5] == pytest.approx(headings[:5], abs=1e-9)
    assert psi[5] == pytest.approx(9.3, abs=1e-9)  # the turn nearest the 9.0 rad before it
    assert [ns for _, ns, _ in got] == [i * 100_000_000 for i in range(6)] and bad.count == 0


def test_an_unknown_state_input_names_the_parameter():
    with pytest.raises(ConfigError, match="state_input: expected one of \\('ned', 'odometry', 'estimate'\\), got 'pose'"):
        _input('pose')
