"""The sonar latency (issue 12, item 5; remus_sonar.latency): a ping's contacts reach the
autopilot a whole number of steps after the ping, in the runner and the nodes alike."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from remus_mission.runner import COLUMNS, compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario
from remus_sonar.latency import DelayLine, delivered, latency_ns, latency_steps, sent


def test_latency_is_taken_in_whole_steps_rounded_to_the_nearest():
    assert [latency_steps(s, 0.0625) for s in (0.0, 0.03, 0.04, 0.1, 0.25)] == [0, 0, 1, 2, 4]
    assert latency_ns(0.1, 0.0625) == 125_000_000


def test_contacts_are_held_until_due_and_the_newest_due_wins():
    line = sent(sent(DelayLine(100), 0, 'a'), 50, 'b')
    line, held = delivered(line, 99, 'old')
    assert held == 'old' and len(line.queue) == 2  # nothing due yet
    line, held = delivered(line, 100, held)
    assert held == 'a' and len(line.queue) == 1
    line, held = delivered(sent(line, 60, 'c'), 200, held)
    assert held == 'c' and line.queue == ()  # b and c were both due: c, the newer, is used


def _sim(latency: float):
    s = load_scenario(find_scenario('single_point_on_path'))
    return compile_scenario(dataclasses.replace(s, sonar=dataclasses.replace(s.sonar, latency=latency)))


def test_the_runner_uses_each_ping_latency_steps_late():
    """Until the first contact is used the two runs are the same vehicle; with a latency of n
    steps the avoidance begins exactly n steps later."""
    col = COLUMNS.index('in_window')
    first = []
    for latency in (0.0, 0.25):
        data = run(_sim(latency)).data
        first.append(int(np.argmax(data[:, col] > 0)))
    assert first[0] > 0 and first[1] == first[0] + 4


def test_zero_latency_is_the_thesis_sonar_exactly():
    np.testing.assert_array_equal(run(_sim(0.0)).data, run(compile_scenario(
        load_scenario(find_scenario('single_point_on_path')))).data)


@pytest.mark.parametrize('bad', [-0.1, float('nan'), float('inf')])
def test_a_bad_latency_is_refused_naming_the_field(bad):
    from remus_sonar.sonar import SonarParams
    with pytest.raises(ValueError, match='latency must be a finite number >= 0'):
        SonarParams(max_range=110.0, field_of_view_deg=120.0, latency=bad)
