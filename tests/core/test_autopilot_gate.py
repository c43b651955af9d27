"""The autopilot node's answering rule (remus_autopilot.gate), without ROS: what waits for what,
repeats, older stamps, held contacts, the watchdog, a new mission, realtime, and the runner's answers."""
import math

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from remus_autopilot.autopilot import build_autopilot, initial_state, step
from remus_autopilot.gate import (AnswerGate, GatePlan, Older, Overdue, Reply, debug_values, gate_contacts,
                                  gate_mission, gate_state, overdue)
from remus_autopilot.params import load_autopilot
from remus_dynamics.model import VehicleState
from remus_dynamics.params import load_vehicle
from remus_msgs_py.contract import DEBUG_FIELDS, stamp_ns

AP = build_autopilot(load_autopilot(), load_vehicle(), (0.0, 0.0), [(200.0, 0.0), (400.0, 50.0)])
LOCKSTEP = GatePlan(lockstep=True, ping_period=0.0, timeout=5.0)
X = VehicleState(1.0, 2.0, 0.1, 0.0, 0.0)
RNG, BRG = np.array([40.0, 25.0]), np.array([0.1, -0.2])
NONE = np.empty(0)


def _state(gate, i, *, plan=LOCKSTEP, now=0.0, x=X):
    return gate_state(plan, gate, i * 0.1, stamp_ns(i * 0.1), x, now)


def _contacts(gate, i, rng=RNG, brg=BRG, *, plan=LOCKSTEP):
    return gate_contacts(plan, gate, stamp_ns(i * 0.1), rng, brg)


def test_a_lockstep_state_waits_for_the_mission_and_its_contacts_in_either_order():
    expected = step(AP, X, initial_state(), RNG, BRG)[0]
    for order in ('state first', 'contacts first'):
        gate = AnswerGate()
        gate, action = gate_mission(LOCKSTEP, gate, AP)
        assert action is None  # nothing to answer yet
        first, second = (_state, _contacts) if order == 'state first' else (_contacts, _state)
        gate, action = first(gate, 0)
        assert action is None
        gate, reply = second(gate, 0)
        assert isinstance(reply, Reply) and reply.ns == 0 and reply.debug.rudder == expected.rudder
        assert gate.pending is None and gate.answered.ns == 0 and not gate.early

    gate, _ = _state(AnswerGate(), 0)
    gate, action = _contacts(gate, 0)
    assert action is None  # contacts are in, the mission is not
    gate, reply = gate_mission(LOCKSTEP, gate, AP)
    assert isinstance(reply, Reply) and reply.debug.rudder == expected.rudder


def test_the_gate_is_a_value_a_step_leaves_the_old_one_as_it_was():
    gate = gate_mission(LOCKSTEP, AnswerGate(), AP)[0]
    before = gate
    after, _ = _state(gate, 0)
    assert gate is before and gate.pending is None and after.pending is not None


def test_a_repeated_stamp_gets_the_same_reply_and_an_older_one_is_dropped_by_name():
    gate = gate_mission(LOCKSTEP, AnswerGate(), AP)[0]
    gate, reply = _contacts(_state(gate, 5)[0], 5)
    assert isinstance(reply, Reply)
    again, repeat = _state(gate, 5, x=VehicleState(9.0, 9.0, 1.0, 0.0, 0.0))  # not recomputed
    assert repeat is reply and again is gate
    gate, older = _state(gate, 4)
    assert older == Older(stamp_ns(0.4), stamp_ns(0.5)) and gate.pending is None
    gate, action = _contacts(gate, 5)  # contacts of an answered state: held nowhere
    assert action is None and not gate.early and gate.latest[0] is RNG


def test_contacts_for_a_later_state_wait_and_those_of_a_passed_one_are_forgotten():
    gate = gate_mission(LOCKSTEP, AnswerGate(), AP)[0]
    gate, _ = _contacts(gate, 1, np.array([11.0]), np.array([0.0]))
    gate, _ = _contacts(gate, 2, np.array([22.0]), np.array([0.0]))
    gate, action = _state(gate, 2)  # the dynamics moved on without state 1 reaching us
    assert isinstance(action, Reply) and action.debug.nearest_contact == 22.0
    assert not gate.early
    gate, action = _state(gate, 3)
    assert action is None and gate.pending is not None and gate.pending.ns == stamp_ns(0.3)


def test_between_pings_the_contacts_of_the_last_ping_are_held():
    plan = GatePlan(lockstep=True, ping_period=0.25)
    gate = gate_mission(plan, AnswerGate(), AP)[0]
    gate, _ = _state(gate, 0, plan=plan)
    gate, reply = _contacts(gate, 0, plan=plan)
    assert reply.debug.nearest_contact == 25.0 and gate.next_ping == 0.25
    for i in (1, 2):  # no ping due at 0.1 and 0.2 s: answered at once, with the held contacts
        gate, reply = _state(gate, i, plan=plan)
        assert isinstance(reply, Reply) and reply.debug.nearest_contact == 25.0
    gate, action = _state(gate, 3, plan=plan)  # 0.3 s: a ping is due, wait for it
    assert action is None
    gate, reply = _contacts(gate, 3, NONE, NONE, plan=plan)
    assert reply.debug.nearest_contact == math.inf and gate.next_ping == pytest.approx(0.55)


def test_overdue_names_the_mission_then_the_contacts_and_counts_from_the_first_arrival():
    gate, _ = _state(AnswerGate(), 0, now=100.0)
    assert overdue(LOCKSTEP, gate, 105.0) is None
    assert overdue(LOCKSTEP, gate, 105.5) == Overdue(0.0, 5.5, 'mission')
    gate, _ = _state(gate, 0, now=104.0)  # a re-send of the same state does not restart the wait
    gate = gate_mission(LOCKSTEP, gate, AP)[0]
    assert overdue(LOCKSTEP, gate, 106.0) == Overdue(0.0, 6.0, 'contacts')
    gate, _ = _state(gate, 1, now=106.0)  # a newer state does
    assert overdue(LOCKSTEP, gate, 110.0) is None
    assert overdue(LOCKSTEP, _contacts(gate, 1)[0], 200.0) is None  # answered: nothing waits
    realtime = GatePlan(lockstep=False)
    assert overdue(realtime, _state(AnswerGate(), 0, plan=realtime, now=0.0)[0], 1e6) is None


def test_a_new_mission_starts_the_autopilot_over_and_keeps_the_answered_stamp():
    gate = gate_mission(LOCKSTEP, AnswerGate(), AP)[0]
    far = VehicleState(205.0, 0.0, 0.0, 0.0, 0.0)  # past the first waypoint: it switches
    gate, _ = _contacts(_state(gate, 0, x=far)[0], 0, NONE, NONE)
    assert gate.state.waypoint == 1
    other = build_autopilot(load_autopilot(), load_vehicle(), (0.0, 0.0), [(0.0, 300.0)])
    gate, action = gate_mission(LOCKSTEP, gate, other)
    assert action is None and gate.ap is other and gate.state == initial_state()
    assert gate.answered.ns == 0 and _state(gate, 0)[1] is gate.answered.answer


def test_realtime_answers_at_once_with_the_newest_contacts_whatever_their_stamp():
    plan = GatePlan(lockstep=False)
    gate = gate_mission(plan, AnswerGate(), AP)[0]
    gate, reply = _state(gate, 0, plan=plan)
    assert reply.debug.nearest_contact == math.inf  # nothing seen yet
    gate, action = _contacts(gate, 7, plan=plan)  # a stamp from the future: simply the newest
    assert action is None and not gate.early
    gate, reply = _state(gate, 1, plan=plan)
    assert reply.debug.nearest_contact == 25.0


def test_a_realtime_sonar_silent_too_long_degrades_the_autopilot_until_contacts_come_again():
    plan = GatePlan(lockstep=False, silence_ns=stamp_ns(0.5))
    gate = gate_mission(plan, AnswerGate(), AP)[0]
    gate, reply = _state(gate, 3, plan=plan)
    assert reply.debug.nearest_contact == math.inf  # before the first contacts: not silence
    gate, _ = _contacts(gate, 4, plan=plan)
    nearest = []
    for i in (5, 9, 10, 12):  # 0.1 s apart: contacts 0.1, 0.5, 0.6, 0.8 s old
        gate, reply = _state(gate, i, plan=plan)
        nearest.append(reply.debug.nearest_contact)
    assert nearest[:2] == [25.0, 25.0] and all(math.isnan(v) for v in nearest[2:])  # degraded
    gate, _ = _contacts(gate, 12, plan=plan)
    gate, reply = _state(gate, 13, plan=plan)
    assert reply.debug.nearest_contact == 25.0  # the sonar is back
    held = GatePlan(lockstep=False)  # silence_ns 0: the old zero-order hold, however old
    g = gate_mission(held, AnswerGate(), AP)[0]
    g, _ = _contacts(g, 1, plan=held)
    assert _state(g, 200, plan=held)[1].debug.nearest_contact == 25.0


def test_the_debug_vector_is_built_by_name_from_the_command():
    cmd = step(AP, X, initial_state(), RNG, BRG)[0]
    debug = debug_values(1.5, cmd, True, 25.0)
    assert debug._fields == DEBUG_FIELDS
    by_name = debug._asdict()
    assert by_name['t'] == 1.5 and by_name['complete'] == 1.0 and by_name['nearest_contact'] == 25.0
    for name in ('rudder', 'psi_oa', 'psi_track', 'cte', 'heading_error', 'sigma', 'waypoint',
                 'in_window', 'reached'):
        assert by_name[name] == float(getattr(cmd, name)), name


def test_fed_step_by_step_the_gate_answers_exactly_as_the_in_process_runner():
    from remus_mission.runner import compile_scenario, initial_vehicle_state, run
    from remus_mission.scenario import find_scenario, load_scenario
    from remus_sonar.sonar import NO_QUIET_ZONE, ping_quiet

    sim = compile_scenario(load_scenario(find_scenario('appendix_a')))
    expected = run(sim).column('rudder')
    plan = GatePlan(lockstep=True, ping_period=sim.sonar.ping_period)
    gate = gate_mission(plan, AnswerGate(), sim.autopilot)[0]
    x, memory, quiet, next_ping, rudder = initial_vehicle_state(sim.scenario), None, NO_QUIET_ZONE, None, []
    for i in range(len(expected)):
        t = i * sim.dt
        gate, reply = gate_state(plan, gate, t, stamp_ns(t), x, 0.0)
        if next_ping is None or t >= next_ping:  # the sonar's side, as remus-sonar does it
            contacts, quiet = ping_quiet(sim.sonar, quiet, x.north, x.east, x.psi, sim.sonar_reach)
            next_ping = t + sim.sonar.ping_period
            gate, reply = gate_contacts(plan, gate, stamp_ns(t), contacts.range, contacts.bearing)
        rudder.append(reply.debug.rudder)
        x, memory = sim.step_dynamics(x, memory, reply.debug.rudder)
    assert_array_equal(rudder, expected)  # bit-identical
    assert gate.state.complete
