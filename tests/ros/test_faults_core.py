"""The faults added to issue 13's first set, without ROS: ``rudder:jitter`` and ``state:drop``
(their keyed draws, their laws, the runner), the realtime command watchdog's stages, the
process faults' schedule (``NODE:kill`` / ``NODE:stop``) and the launcher's root cause of a
failed run, read from fake children's logs."""
from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from remus_dynamics.faults import (RudderFaults, apply_rudder_faults, initial_rudder_faults,
                                   jitter_steps, state_dropped, watchdog_stage)
from remus_mission.faults import (ProcessAction, ProcessFault, ProcessState, parse_faults, process_actions,
                                  stop_wall)
from remus_mission.launch.orchestrate import root_cause
from remus_mission.launch.procs import Child, ProcessSpec, is_stopped, last_error
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario
from remus_msgs_py.params import ConfigError
from remus_msgs_py.draws import Purpose, uniform_scalar

DT = 0.0625


def _applied(f: RudderFaults, commands: list[float]) -> list[float]:
    state, out = initial_rudder_faults(f, DT), []
    for i, cmd in enumerate(commands):
        delta, state = apply_rudder_faults(f, state, i, DT, cmd)
        out.append(delta)
    return out


def test_the_dynamics_draws_are_streams_of_their_own():
    """Jitter and state drop draw from remus_msgs_py.draws, the sonar's function, on purposes
    no sonar draw uses: adding them moved no ping's draw."""
    assert len({int(p) for p in Purpose}) == len(Purpose)
    for step in (0, 1, 12345):
        values = {uniform_scalar(3, step, p) for p in Purpose}
        assert len(values) == len(Purpose)


def test_jitter_delays_each_command_by_zero_to_jitter_steps_drawn_per_step_and_seeded():
    f = RudderFaults(jitter=0.25, seed=3)  # 4 steps
    assert jitter_steps(f, DT) == 4
    commands = [float(i + 1) for i in range(4000)]  # command i+1 answers state i: its value names it
    applied = _applied(f, commands)
    lags = [i + 1 - a for i, a in enumerate(applied) if a > 0.0]
    assert set(lags) == {0, 1, 2, 3, 4}  # every lag in 0..4 steps, nothing beyond
    counts = Counter(lags)
    assert all(abs(n / len(lags) - 0.2) < 0.03 for n in counts.values()), counts  # uniform
    assert all(a in (0.0, *commands[:i + 1]) for i, a in enumerate(applied[:4]))  # rest before the first
    assert _applied(f, commands) == applied  # a pure function of (seed, step)
    assert _applied(RudderFaults(jitter=0.25, seed=4), commands) != applied


def test_jitter_adds_to_the_delay_and_no_jitter_is_the_plain_delay():
    commands = [float(i + 1) for i in range(500)]
    both = _applied(RudderFaults(delay=0.125, jitter=0.125, seed=1), commands)
    lags = {i + 1 - a for i, a in enumerate(both) if a > 0.0}
    assert lags == {2, 3, 4}
    assert _applied(RudderFaults(delay=0.125, jitter=0.0, seed=9), commands) == \
        _applied(RudderFaults(delay=0.125), commands)


def test_a_state_is_dropped_by_a_draw_keyed_on_the_seed_and_step():
    f = RudderFaults(state_drop=0.1, seed=5)
    dropped = [state_dropped(f, i) for i in range(5000)]
    assert abs(sum(dropped) / 5000 - 0.1) < 0.015
    assert dropped == [state_dropped(f, i) for i in range(5000)]
    assert dropped != [state_dropped(RudderFaults(state_drop=0.1, seed=6), i) for i in range(5000)]
    assert not any(state_dropped(RudderFaults(), i) for i in range(100))


def test_the_new_specs_parse_and_only_a_drawing_block_carries_the_seed():
    f = parse_faults(['rudder:jitter=0.2', 'state:drop=0.05', 'autopilot:kill=100',
                      'sonar:stop=10:20', 'sonar:stop=30:40'], 'x.yaml', seed=7)
    assert f.rudder == RudderFaults(jitter=0.2, state_drop=0.05, seed=7)
    assert f.process == (ProcessFault('autopilot', 'kill', 100.0, 100.0),
                         ProcessFault('sonar', 'stop', 10.0, 20.0), ProcessFault('sonar', 'stop', 30.0, 40.0))
    assert parse_faults(['rudder:offset=1'], 'x.yaml', seed=7).rudder == RudderFaults(offset_deg=1.0)


@pytest.mark.parametrize('spec, why', [
    ('rudder:jitter=-1', '>= 0'), ('state:drop=1', 'probability'), ('state:drop=0.1:2', 'takes 1'),
    ('sonar:stop=20:10', '0 <= T0 < T1'), ('pilot:kill=3', 'unknown fault'), ('sonar:kill=-1', '>= 0'),
    ('autopilot:stop=5', 'takes 2'),
])
def test_a_bad_new_spec_is_one_error_naming_the_entry_and_the_grammar(spec, why):
    with pytest.raises(ConfigError, match=rf'^x\.yaml: faults\[0\]: .*{why}.*NODE:stop=T0:T1'):
        parse_faults([spec], 'x.yaml')


def test_jitter_changes_the_run_and_reruns_identically_while_a_dropped_state_changes_nothing_locally():
    def log(faults):
        s = load_scenario(find_scenario('appendix_a'), {'faults': faults, 'duration': 60.0})
        return run(compile_scenario(s)).data
    plain, jitter = log([]), log(['rudder:jitter=0.25'])
    assert plain.shape != jitter.shape or not np.array_equal(plain, jitter)
    np.testing.assert_array_equal(jitter, log(['rudder:jitter=0.25']))
    # lockstep's state:drop loses a state's first copy; its re-send delivers it (docs/faults.md)
    np.testing.assert_array_equal(log(['state:drop=0.2']), plain)


def test_the_watchdog_holds_then_centres_then_aborts():
    assert [watchdog_stage(s, 1.0, 10.0) for s in (0.0, 1.0, 1.01, 9.9, 10.01)] == \
        ['hold', 'hold', 'centre', 'centre', 'abort']
    assert watchdog_stage(5.0, -1.0, 10.0) == 'hold'  # centring off
    assert watchdog_stage(2.0, 3.0, 1.5) == 'abort'  # the abort comes first


def test_a_kill_fires_once_at_the_first_report_at_or_after_its_time_and_a_stop_ends_by_the_wall():
    faults = (ProcessFault('autopilot', 'kill', 100.0, 100.0), ProcessFault('sonar', 'stop', 10.0, 30.0))
    state = ProcessState.start(2)
    seen = []
    for t, wall in ((5.0, 0.0), (12.5, 1.0), (12.5, 1.5), (101.0, 2.0), (200.0, 3.0), (300.0, 20.0)):
        actions, state = process_actions(faults, state, t, wall, 10.0)
        seen.append(actions)
    assert seen == [[], [ProcessAction(1, 'sonar', 'stop')], [], [ProcessAction(0, 'autopilot', 'kill')],
                    [ProcessAction(1, 'sonar', 'cont')], []]
    assert stop_wall(faults[1], 10.0) == 2.0 and stop_wall(faults[1], 1.0) == 20.0
    assert all(state.over)


class _Popen:
    """What :class:`Child` needs of a process: a pid and a return code."""

    def __init__(self, pid: int, code: int | None) -> None:
        self.pid, self.returncode = pid, code

    def poll(self) -> int | None:
        return self.returncode


def _child(tmp_path: Path, name: str, log: str, pid: int = 2**22 + 1, code: int | None = None) -> Child:
    path = tmp_path / f'{name}.log'
    path.write_text(log, encoding='utf-8')
    return Child(ProcessSpec(name, ('x',)), _Popen(pid, code), path, io.BytesIO())  # type: ignore[arg-type]


def test_the_root_cause_is_the_publisher_of_the_topic_the_failed_node_names_last(tmp_path):
    autopilot = _child(tmp_path, 'autopilot', (
        '[INFO] [1.0] [remus_autopilot]: started\n'
        '[ERROR] [2.0] [remus_autopilot]: no sonar contacts on /remus/sonar/points for the state at '
        't=10.0 s after 5.0 s (is remus-sonar or the sonar driver running?)\n'), code=3)
    sonar, dynamics = _child(tmp_path, 'sonar', ''), _child(tmp_path, 'dynamics', '')
    assert last_error(autopilot).startswith('no sonar contacts on /remus/sonar/points')
    assert root_cause([dynamics, sonar, autopilot], autopilot) == \
        'the sonar went silent first (nothing on /remus/sonar/points); '
    assert root_cause([dynamics, autopilot], autopilot) == ''  # a sonar of the user's: not ours to name
    dyn = _child(tmp_path, 'dynamics', '[ERROR] [3.0] [remus_dynamics]: no rudder command on '
                 '/remus/rudder for 2.1 s (is remus-autopilot running?)\n', code=3)
    assert root_cause([dyn, autopilot], dyn) == 'the autopilot went silent first (nothing on /remus/rudder); '
    quiet = _child(tmp_path, 'autopilot_cmd', 'bye\n', code=3)
    assert root_cause([dyn, quiet], quiet) == ''


def test_a_stopped_process_is_the_root_cause(tmp_path):
    proc = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'], start_new_session=True)
    try:
        stopped = _child(tmp_path, 'sonar', '', pid=proc.pid)
        failed = _child(tmp_path, 'autopilot', '[ERROR] [2.0] [x]: no mission on /remus/mission/path\n', code=3)
        assert not is_stopped(stopped)
        os.kill(proc.pid, signal.SIGSTOP)
        end = time.monotonic() + 5
        while not is_stopped(stopped) and time.monotonic() < end:
            time.sleep(0.01)
        assert root_cause([stopped, failed], failed) == 'the sonar went silent first (stopped: SIGSTOP); '
    finally:
        os.kill(proc.pid, signal.SIGCONT)
        proc.kill()
        proc.wait()


def test_with_seed_keys_only_a_drawing_block_on_the_scenarios_seed():
    f = parse_faults(['rudder:jitter=0.2', 'rudder:offset=1'], 'x.yaml')
    assert f.with_seed(9).rudder == RudderFaults(offset_deg=1.0, jitter=0.2, seed=9)
    plain = parse_faults(['rudder:offset=1'], 'x.yaml')
    assert plain.with_seed(9) is plain
