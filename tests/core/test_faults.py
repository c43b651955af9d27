"""Faults and the degraded mode (issue 13), in-process: parsing, each law, each fault's effect
on the runner, the degraded policy and ``remus-sim local --fault``."""
from __future__ import annotations

import contextlib
import io
import json
import math

import numpy as np
import pytest

from remus_autopilot.degraded import SONAR_LOST, degraded_intervals, on_ping
from remus_autopilot.gate import (AnswerGate, GatePlan, Reply, gate_contacts, gate_lost, gate_mission,
                                  gate_state, overdue)
from remus_dynamics.faults import RudderFaults, apply_rudder_faults, delay_steps, initial_rudder_faults
from remus_dynamics.model import VehicleState
from remus_mission.cli import main as cli_main
from remus_mission.faults import Faults, parse_fault_args, parse_faults
from remus_mission.runner import compile_scenario, run
from remus_mission.runner import compile_scenario as _compile
from remus_mission.scenario import find_scenario, load_scenario, resolved_mapping, scenario_from_mapping
from remus_msgs_py.params import ConfigError
from remus_sonar.faults import SonarFaults, ping_lost


def _scenario(faults=(), **overrides):
    return load_scenario(find_scenario('appendix_a'), {'faults': list(faults), **overrides})


def _cli(*args):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = cli_main(list(args))
    return code, buf.getvalue()


# -- parsing ---------------------------------------------------------------------------------

def test_each_spec_gives_its_block_and_several_blackouts_add_up():
    f = parse_faults(['sonar:blackout=60:120', 'sonar:blackout=200:210.5', 'sonar:dropout=0.25',
                      'rudder:stuck=30', 'rudder:offset=-2', 'rudder:delay=0.5'], 'x.yaml')
    assert f.sonar == SonarFaults((60.0, 120.0, 200.0, 210.5), 0.25)
    assert f.rudder == RudderFaults(30.0, -2.0, 0.5)
    assert f.enabled and not Faults().enabled


@pytest.mark.parametrize('spec, why', [
    ('sonar:blackout=60', 'takes 2'), ('sonar:blackout=120:60', '0 <= T0 < T1'),
    ('sonar:dropout=1.5', 'probability'), ('sonar:jam=1', 'unknown fault'),
    ('rudder:offset', 'unknown fault'), ('rudder:delay=-1', '>= 0'), ('rudder:stuck=soon', 'numbers'),
    ('rudder:offset=nan', 'finite'), ('sonar blackout 1 2', 'unknown fault'), (3, 'expected a string'),
])
def test_a_bad_spec_is_one_error_naming_the_file_the_entry_and_the_grammar(spec, why):
    with pytest.raises(ConfigError, match=rf"^x\.yaml: faults\[1\]: .*{why}.*expected TARGET:KIND=ARGS") as exc:
        parse_faults(['rudder:offset=1', spec], 'x.yaml')
    assert '\n' not in str(exc.value)


def test_a_kind_given_twice_and_a_faults_block_that_is_no_list_are_refused():
    with pytest.raises(ConfigError, match=r'faults\[1\]: rudder:offset given twice'):
        parse_faults(['rudder:offset=1', 'rudder:offset=2'], 'x.yaml')
    with pytest.raises(ConfigError, match=r'^x\.yaml: faults: expected a list'):
        parse_faults('rudder:offset=1', 'x.yaml')  # type: ignore[arg-type]


def test_fault_arguments_are_checked_one_by_one_naming_the_option():
    assert parse_fault_args(['rudder:offset=2']) == ['rudder:offset=2']
    with pytest.raises(ConfigError, match=r'^--fault rudder:offst=2: unknown fault'):
        parse_fault_args(['rudder:offset=2', 'rudder:offst=2'])


def test_a_scenario_file_names_itself_and_the_entry(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text(find_scenario('appendix_a').read_text() + "\nfaults: ['sonar:blackout=5:1']\n")
    with pytest.raises(ConfigError, match=rf'^{path}: faults\[0\]: blackout needs'):
        load_scenario(path)
    code = cli_main(['local', str(path)])
    assert code == 2


def test_faults_resolve_and_load_back_and_a_scenario_without_them_resolves_as_before():
    s = _scenario(['rudder:offset=2', 'sonar:dropout=0.1'])
    data = resolved_mapping(s)
    assert data['faults'] == ['rudder:offset=2', 'sonar:dropout=0.1']
    assert scenario_from_mapping(data, 'resolved').faults == s.faults
    assert 'faults' not in resolved_mapping(load_scenario(find_scenario('appendix_a')))


def test_a_vertical_scenario_refuses_faults():
    with pytest.raises(ConfigError, match=r'faults: faults are planar so far'):
        load_scenario(find_scenario('depth_change'), {'faults': ['rudder:offset=1']})


# -- the laws --------------------------------------------------------------------------------

def test_a_blackout_loses_the_pings_from_t0_up_to_but_not_at_t1():
    f = SonarFaults((60.0, 120.0))
    assert [ping_lost(f, 0, 0, t) for t in (59.9375, 60.0, 119.9375, 120.0)] == [False, True, True, False]


def test_a_dropout_is_a_pure_function_of_seed_and_step_at_about_its_rate():
    f = SonarFaults(dropout=0.3)
    a = [ping_lost(f, 7, i, i * 0.0625) for i in range(20000)]
    assert a == [ping_lost(f, 7, i, i * 0.0625) for i in range(20000)]
    assert a != [ping_lost(f, 8, i, i * 0.0625) for i in range(20000)]
    assert abs(np.mean(a) - 0.3) < 0.015  # 4.6 sigma of a binomial mean at n = 20000
    assert not any(ping_lost(SonarFaults(), 7, i, 1.0) for i in range(100))


def _applied(f, commands, dt=0.0625):
    state, out = initial_rudder_faults(f, dt), []
    for i, cmd in enumerate(commands):
        delta, state = apply_rudder_faults(f, state, i, dt, cmd)
        out.append(delta)
    return out


def test_an_offset_adds_to_every_applied_angle():
    assert _applied(RudderFaults(offset_deg=2.0), [0.0, 0.1]) == [math.radians(2.0), 0.1 + math.radians(2.0)]


def test_a_delay_applies_the_command_whole_steps_earlier_and_rest_before_the_first():
    f = RudderFaults(delay=0.15)  # 2.4 steps of 0.0625 s: rounded to 2
    assert delay_steps(f, 0.0625) == 2
    assert _applied(f, [1.0, 2.0, 3.0, 4.0]) == [0.0, 0.0, 1.0, 2.0]


def test_a_stuck_fin_holds_the_angle_it_had_at_t():
    f = RudderFaults(stuck_at=0.125)  # step 2
    assert _applied(f, [1.0, 2.0, 3.0, 4.0, 5.0]) == [1.0, 2.0, 3.0, 3.0, 3.0]
    assert _applied(RudderFaults(stuck_at=0.125, delay=0.0625), [1.0, 2.0, 3.0, 4.0]) == [0.0, 1.0, 2.0, 2.0]


def test_the_degraded_intervals_open_at_a_lost_ping_and_close_at_the_next_good_one():
    t = [0.0, 1.0, 2.0, 3.0, 4.0]
    assert degraded_intervals(t, ['', 'sonar_lost', 'sonar_lost', '', 'sonar_lost']) == [
        {'reason': 'sonar_lost', 't_start': 1.0, 't_end': 3.0},
        {'reason': 'sonar_lost', 't_start': 4.0, 't_end': 4.0}]
    assert degraded_intervals(t, [''] * 5) == []
    assert on_ping('keep_track', True) == (False, SONAR_LOST, False)
    assert on_ping('abort', True).abort and not on_ping('abort', False).abort


# -- the runner ------------------------------------------------------------------------------

def test_a_fault_that_changes_nothing_gives_the_unfaulted_run_to_the_bit():
    plain = run(compile_scenario(_scenario()))
    idle = run(compile_scenario(_scenario(['rudder:delay=0', 'sonar:dropout=0'])))
    np.testing.assert_array_equal(idle.data, plain.data)
    assert idle.reached == plain.reached and idle.degraded == () and plain.degraded == ()


def test_a_blackout_steers_the_track_without_avoidance_over_its_window():
    plain = run(compile_scenario(_scenario()))
    log = run(compile_scenario(_scenario(['sonar:blackout=60:120'])))
    assert log.degraded == ({'reason': 'sonar_lost', 't_start': 60.0, 't_end': 120.0},)
    t, psi_oa = log.column('t'), log.column('psi_oa')
    window = (t >= 60.0) & (t < 120.0)
    pt = plain.column('t')
    assert np.all(psi_oa[window] == 0.0)
    assert np.any(plain.column('psi_oa')[(pt >= 60.0) & (pt < 120.0)] != 0.0)
    np.testing.assert_array_equal(log.data[t < 60.0], plain.data[pt < 60.0])
    assert log.completed


def test_the_abort_policy_ends_the_run_at_the_first_lost_ping():
    log = run(compile_scenario(_scenario(['sonar:blackout=30:40'],
                                         autopilot={'on_sonar_loss': 'abort'})))
    assert not log.completed and log.column('t')[-1] == 30.0
    assert log.degraded == ({'reason': 'sonar_lost', 't_start': 30.0, 't_end': 30.0},)


def test_a_dropout_run_is_identical_on_rerun_and_differs_for_another_seed():
    a = run(compile_scenario(_scenario(['sonar:dropout=0.5'], seed=1)))
    again = run(compile_scenario(_scenario(['sonar:dropout=0.5'], seed=1)))
    other = run(compile_scenario(_scenario(['sonar:dropout=0.5'], seed=2)))
    np.testing.assert_array_equal(a.data, again.data)
    assert a.degraded == again.degraded and a.degraded != other.degraded
    assert not np.array_equal(a.data, other.data)


@pytest.mark.parametrize('spec', ['rudder:offset=2', 'rudder:delay=0.5', 'rudder:stuck=100'])
def test_a_rudder_fault_leaves_the_run_as_it_was_before_it_acts(spec):
    plain = run(compile_scenario(_scenario(duration=200.0)))
    log = run(compile_scenario(_scenario([spec], duration=200.0)))
    t = log.column('t')
    first = 100.0 if 'stuck' in spec else 0.0  # the state at step i shows the fin of step i - 1
    np.testing.assert_array_equal(log.data[t <= first], plain.data[t <= first])
    assert not np.array_equal(log.data, plain.data) and log.degraded == ()


def test_a_stuck_rudder_makes_the_commanded_rudder_fight_a_fixed_fin():
    log = run(compile_scenario(_scenario(['rudder:stuck=100'], duration=200.0)))
    plain = run(compile_scenario(_scenario(duration=200.0)))
    t = log.column('t')
    assert np.max(np.abs(log.column('cte')[t > 150.0])) > np.max(np.abs(plain.column('cte')[t > 150.0]))


# -- the autopilot's gate --------------------------------------------------------------------

def test_the_gate_answers_a_lost_ping_without_contacts_and_marks_it_and_silence_is_still_overdue():
    s = _scenario()
    plan = GatePlan(True, 0.0, 5.0)
    gate, _ = gate_mission(plan, AnswerGate(), _compile(s).autopilot)
    x = VehicleState(s.start.north, s.start.east, s.psi0, 0.0, 0.0)
    gate, action = gate_state(plan, gate, 0.0, 0, x, 0.0)
    assert action is None
    gate, action = gate_lost(plan, gate, 0)
    assert isinstance(action, Reply) and math.isnan(action.debug.nearest_contact)
    assert action.debug.psi_oa == 0.0
    gate, action = gate_state(plan, gate, 0.0625, 62_500_000, x, 1.0)
    assert action is None and overdue(plan, gate, 10.0) is not None  # silence: no answer
    gate, action = gate_contacts(plan, gate, 62_500_000, np.array([15.0]), np.array([0.0]))
    assert isinstance(action, Reply) and action.debug.nearest_contact == 15.0


# -- remus-sim local --------------------------------------------------------------------------

def test_local_with_a_blackout_completes_and_reports_the_window_as_degraded():
    code, out = _cli('local', 'appendix_a', '--fault', 'sonar:blackout=60:120', '--json')
    doc = json.loads(out)
    assert doc['completed'] and doc['degraded'] == [
        {'reason': 'sonar_lost', 't_start': 60.0, 't_end': 120.0}]
    assert code == (1 if doc['collision'] else 0)
    code, out = _cli('local', 'appendix_a', '--json')
    assert 'degraded' not in json.loads(out)  # no faults: the summary as before


def test_local_adds_fault_options_to_the_scenario_faults_and_refuses_a_bad_one(tmp_path, capsys):
    path = tmp_path / 'f.yaml'
    path.write_text(find_scenario('appendix_a').read_text() + "\nfaults: ['sonar:blackout=60:120']\n")
    _, out = _cli('local', str(path), '--fault', 'sonar:blackout=300:310', '--json')
    assert [d['t_start'] for d in json.loads(out)['degraded']] == [60.0, 300.0]
    assert cli_main(['local', 'appendix_a', '--fault', 'sonar:blackout=1']) == 2
    err = capsys.readouterr().err.strip()
    assert err.count('\n') == 0 and '--fault sonar:blackout=1' in err


def test_batch_refuses_a_scenario_with_faults():
    from remus_mission.scenario import require_ideal_sonar
    with pytest.raises(ConfigError, match=r'faults: faults are not in remus-sim batch'):
        require_ideal_sonar(_scenario(['rudder:offset=1']), 'batch')
    require_ideal_sonar(_scenario(), 'batch')
