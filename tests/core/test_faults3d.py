"""Sonar faults in 3-D and ``on_sonar_loss: slow`` (issue 13), in-process: the 3-D runner's
faulted loop, the slowed speed command, the gate's 3-D lost ping, and what is refused.

The scenario is ``tests/ros/data/short_dive3d.yaml`` (a box climbed over, a flat seabed in every
ping, a 1.2 m/s second leg). Faults are put on the loaded scenario with
:func:`remus_mission.faults.parse_faults`, as ``remus-sim local --fault`` does."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from remus_autopilot.autopilot3d import build_autopilot3d
from remus_autopilot.degraded import SONAR_LOST, check_sonar_loss, lost_speed, on_ping, slows
from remus_autopilot.gate import (AnswerGate, GatePlan, Reply, State3D, gate_lost, gate_mission,
                                  gate_state)
from remus_dynamics.diving import DivingState
from remus_dynamics.model import VehicleState
from remus_mission.cli import main as cli_main
from remus_mission.faults import check_vertical, parse_faults
from remus_mission.runner3d import COLUMNS3D, build_autopilot_of, compile_scenario3d, run3d
from remus_mission.scenario import Scenario, load_scenario
from remus_msgs_py.params import ConfigError

DIVE = Path(__file__).parents[1] / 'ros' / 'data' / 'short_dive3d.yaml'
T0, T1 = 15.0, 30.0
"""The blackout: over the first leg, while the box is in view (cruise U_o = 1.543 m/s)."""


def _dive(faults: list[str], policy: str = 'keep_track', seed: int = 3) -> Scenario:
    s = load_scenario(DIVE, {'seed': seed, 'autopilot': {'on_sonar_loss': policy}})
    return replace(s, faults=parse_faults(faults, 'test', seed=s.seed)) if faults else s


def _log(s: Scenario):
    return run3d(compile_scenario3d(s))


def _col(data: np.ndarray, name: str) -> np.ndarray:
    return data[:, COLUMNS3D.index(name)]


def _lost_rows(data: np.ndarray, degraded) -> np.ndarray:
    """Rows answered degraded: t_start <= t < t_end of each interval."""
    t = data[:, 0]
    mask = np.zeros(len(t), dtype=bool)
    for d in degraded:
        mask |= (t >= d['t_start']) & (t < d['t_end'])
    return mask


def test_a_fault_that_loses_no_ping_gives_the_unfaulted_3d_run_to_the_bit():
    clean = _log(_dive([]))
    late = _log(_dive(['sonar:blackout=1000:2000'], 'slow'))
    np.testing.assert_array_equal(late.data, clean.data)
    assert late.completed == clean.completed and late.reached == clean.reached
    assert late.degraded == ()


@pytest.mark.parametrize('policy', ['keep_track', 'slow'])
def test_a_3d_blackout_is_degraded_over_the_window_and_unchanged_before_it(policy):
    clean = _log(_dive([]))
    got = _log(_dive([f'sonar:blackout={T0:g}:{T1:g}'], policy))
    assert [(d['reason'], d['t_start'], d['t_end']) for d in got.degraded] == [(SONAR_LOST, T0, T1)]
    n = int(np.count_nonzero(clean.data[:, 0] < T0))
    np.testing.assert_array_equal(got.data[:n], clean.data[:n])
    inside = _lost_rows(got.data, got.degraded)
    assert inside.any() and np.all(_col(got.data, 'psi_oa')[inside] == 0.0)
    assert np.any(_col(clean.data, 'psi_oa')[n:n + inside.sum()] != 0.0)  # the box was in view
    assert not np.array_equal(got.data[n:n + 20], clean.data[n:n + 20])


def test_slow_commands_slow_fraction_of_the_cruise_speed_in_the_window_and_recovers_after():
    s = _dive([f'sonar:blackout={T0:g}:{T1:g}'], 'slow')
    log = _log(s)
    assert s.autopilot.speed is not None
    cruise = s.vehicle.speed  # the first leg's speed (U_o: the waypoint sets none)
    speed, t = _col(log.data, 'speed_command'), log.data[:, 0]
    inside = _lost_rows(log.data, log.degraded)
    np.testing.assert_array_equal(speed[inside], cruise * s.autopilot.speed.slow_fraction)
    assert speed[inside].max() < cruise
    after = (t >= T1) & (t < T1 + 5.0)
    np.testing.assert_array_equal(speed[after], cruise)  # speed block off: the leg's speed again
    u = _col(log.data, 'u')
    assert u[(t >= T1 - 0.5) & (t < T1)].max() < u[t < T0][-1] - 0.2  # the vehicle slowed down
    keep = _log(_dive([f'sonar:blackout={T0:g}:{T1:g}'], 'keep_track'))
    np.testing.assert_array_equal(_col(keep.data, 'speed_command')[_lost_rows(keep.data, keep.degraded)],
                                  cruise)


def test_a_3d_dropout_reruns_identically_and_another_seed_differs():
    a = _log(_dive(['sonar:dropout=0.2'], 'slow', seed=3))
    again = _log(_dive(['sonar:dropout=0.2'], 'slow', seed=3))
    b = _log(_dive(['sonar:dropout=0.2'], 'slow', seed=4))
    np.testing.assert_array_equal(a.data, again.data)
    assert a.degraded == again.degraded and a.degraded != b.degraded
    lost = np.count_nonzero(_lost_rows(a.data, a.degraded)) / len(a.data)
    assert 0.1 < lost < 0.3  # the rows holding a lost ping: near P = 0.2


def test_abort_in_3d_ends_the_log_at_the_first_lost_ping():
    log = _log(_dive([f'sonar:blackout={T0:g}:{T1:g}'], 'abort'))
    assert not log.completed and log.data[-1, 0] == T0
    assert log.degraded == ({'reason': SONAR_LOST, 't_start': T0, 't_end': T0},)


def test_the_policy_decides_slow_and_slow_needs_a_3d_run():
    assert slows('slow', True) and not on_ping('slow', True).avoid and not on_ping('slow', True).abort
    assert on_ping('slow', True).reason == SONAR_LOST
    assert not slows('keep_track', True) and not slows('abort', True) and not slows('slow', False)
    assert lost_speed(1.5, 0.5) == 0.75
    assert check_sonar_loss('slow', vertical=True) == ''
    assert 'needs a 3-D scenario with speed control' in check_sonar_loss('slow', vertical=False)
    with pytest.raises(ConfigError, match=r'autopilot.on_sonar_loss: .*needs a 3-D scenario'):
        check_vertical([], 'slow', 'appendix_a', vertical=False)
    with pytest.raises(ConfigError, match=r"faults: faults are planar so far.*faults\[1\] 'rudder:offset=1'"):
        check_vertical(['sonar:dropout=0.1', 'rudder:offset=1'], 'keep_track', 'f.yaml', vertical=True)
    check_vertical(['sonar:dropout=0.1', 'sonar:blackout=1:2'], 'slow', 'f.yaml', vertical=True)


def test_slow_without_a_speed_block_is_refused_by_the_3d_autopilot():
    s = _dive([], 'slow')
    params = replace(s.autopilot, speed=None)
    with pytest.raises(ValueError, match='on_sonar_loss: slow needs the autopilot.speed block'):
        build_autopilot3d(params, s.vehicle, (0.0, 0.0), [(70.0, 0.0)], depths=[10.0],
                          altitudes=[None], speeds=[None])


def test_the_gate_answers_a_lost_3d_ping_without_returns_and_slowed():
    s = _dive([], 'slow')
    ap = build_autopilot_of(s)
    plan = GatePlan(ping_period=s.sonar.ping_period, on_sonar_loss='slow')
    state = State3D(VehicleState(0.0, 0.0, 0.0, 0.0, 0.0), DivingState(0.0, 0.0, 0.0, 12.0), 25.0)
    gate, _ = gate_mission(plan, AnswerGate(), ap)
    gate, none = gate_state(plan, gate, 0.0, 0, state, now=0.0)
    assert none is None  # a ping is due: the state waits for it
    gate, reply = gate_lost(plan, gate, 0)
    assert isinstance(reply, Reply) and math.isnan(reply.debug.nearest_contact)
    assert reply.debug.speed_command == s.vehicle.speed * s.autopilot.speed.slow_fraction
    keep = replace(plan, on_sonar_loss='keep_track')
    gate, _ = gate_mission(keep, AnswerGate(), ap)
    gate, _ = gate_state(keep, gate, 0.0, 0, state, now=0.0)
    _, reply = gate_lost(keep, gate, 0)
    assert reply.debug.speed_command == s.vehicle.speed and math.isnan(reply.debug.nearest_contact)


def test_local_refuses_slow_in_a_planar_scenario_and_a_rudder_fault_in_3d(capsys):
    assert cli_main(['local', 'appendix_a', '--set', 'autopilot.on_sonar_loss=slow']) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'autopilot.on_sonar_loss' in err
    assert 'needs a 3-D scenario with speed control' in err
    assert cli_main(['local', str(DIVE), '--fault', 'rudder:offset=1']) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'faults are planar so far' in err and 'rudder:offset=1' in err


def test_local_runs_a_3d_scenario_with_a_sonar_fault_and_slow(tmp_path, capsys):
    out = tmp_path / 'dive.csv'
    code = cli_main(['local', str(DIVE), '--fault', f'sonar:blackout={T0:g}:{T1:g}', '--set',
                     'autopilot.on_sonar_loss=slow', '--set', 'seed=3', '--out', str(out)])
    assert code == 0, capsys.readouterr().err
    from remus_mission.results import read_csv
    got = read_csv(out)
    want = _log(_dive([f'sonar:blackout={T0:g}:{T1:g}'], 'slow'))
    np.testing.assert_array_equal(got['speed_command'], _col(want.data, 'speed_command'))
