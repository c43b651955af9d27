"""The contact tracker, its range rate and the closing-contact avoidance option (issue 12,
item 8; remus_autopilot.range_rate), unit by unit, without the autopilot."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from remus_autopilot.range_rate import (NO_TRACKS, RangeRateParams, avoidance_contacts,
                                        closing_ranges, predicted_contacts, track_contacts)
from remus_sonar.sonar import NO_QUIET_ZONE, Sonar, SonarParams, ping_quiet

DT = 0.0625


def _polar(points, north, east, psi):
    d = np.asarray(points, dtype=np.float64) - [north, east]
    return np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0]) - psi


def _follow(p, steps, vehicle, points):
    """Track exact contacts: ``vehicle(t)`` -> (north, east, psi, vn, ve), ``points(t)`` (k, 2)."""
    tracks, est = NO_TRACKS, None
    for i in range(steps):
        t = i * DT
        north, east, psi, vn, ve = vehicle(t)
        rng, brg = _polar(points(t), north, east, psi)
        tracks, est = track_contacts(p, tracks, t, north, east, psi, vn, ve, rng, brg)
    return tracks, est


def test_a_point_moving_at_constant_velocity_is_tracked_to_its_velocity_and_range_rate():
    v = np.array([0.0, -2.0])  # west at 2 m/s, from 80 m east and 10 m north of a still vehicle
    tracks, est = _follow(RangeRateParams(), 400, lambda t: (0.0, 0.0, 0.0, 0.0, 0.0),
                          lambda t: np.array([[10.0, 80.0]]) + v * t)
    # the default gains (beta 0.005 at 16 Hz) settle to 0.1 % in about 25 s: 1 cm/s here
    assert_allclose([tracks.v_north[0], tracks.v_east[0]], v, atol=1e-2)
    t = 399 * DT
    p = np.array([10.0, 80.0]) + v * t  # (10, 30.1): still closing
    u = p / np.hypot(*p)
    assert est.range_rate[0] == pytest.approx(u @ v, abs=1e-2)  # d|p|/dt
    assert est.closing[0] == pytest.approx(-(u @ v), abs=1e-2)  # it closes on its own
    assert_array_equal(est.track, [0])  # one track all along


def test_a_still_point_seen_from_a_moving_vehicle_closes_at_the_vehicles_speed_only():
    speed, psi = 1.5, math.radians(30.0)
    vn, ve = speed * math.cos(psi), speed * math.sin(psi)
    tracks, est = _follow(RangeRateParams(), 400,
                          lambda t: (vn * t, ve * t, psi, vn, ve), lambda t: np.array([[60.0, 20.0]]))
    assert np.hypot(tracks.v_north[0], tracks.v_east[0]) < 1e-6
    p = np.array([60.0, 20.0]) - [vn * 399 * DT, ve * 399 * DT]
    assert est.range_rate[0] == pytest.approx(-(p / np.hypot(*p)) @ [vn, ve], abs=1e-6)
    assert est.closing[0] == 0.0  # the obstacle itself does not move


def test_a_young_track_has_no_range_rate_and_no_closing_speed():
    p = RangeRateParams(min_age=16)
    tracks, est = _follow(p, 15, lambda t: (0.0, 0.0, 0.0, 0.0, 0.0),
                          lambda t: np.array([[30.0, 0.0 - 2.0 * t]]))
    assert tracks.age[0] == 15 and np.isnan(est.range_rate[0]) and est.closing[0] == 0.0
    tracks, est = track_contacts(p, tracks, 15 * DT, 0.0, 0.0, 0.0, 0.0, 0.0,
                                 *_polar([[30.0, -30.0 * DT]], 0.0, 0.0, 0.0))
    assert tracks.age[0] == 16 and np.isfinite(est.range_rate[0])


def test_tracks_keep_their_ids_a_new_contact_starts_one_and_a_lost_one_is_dropped():
    p = RangeRateParams()
    still = (0.0, 0.0, 0.0, 0.0, 0.0)
    tracks, est = track_contacts(p, NO_TRACKS, 0.0, *still, *_polar([[20.0, 0.0], [40.0, 5.0]], 0, 0, 0))
    assert_array_equal(est.track, [0, 1])
    # the second point is gone, a third appears, the first has moved 0.5 m (inside the gate)
    tracks, est = track_contacts(p, tracks, DT, *still,
                                 *_polar([[70.0, 0.0], [20.5, 0.0]], 0, 0, 0))
    assert_array_equal(est.track, [2, 0])
    assert_array_equal(tracks.age, [1, 2])
    assert tracks.next_id == 3


def test_the_nearest_pairs_are_associated_first_each_contact_and_track_once():
    p = RangeRateParams(gate=3.0)
    still = (0.0, 0.0, 0.0, 0.0, 0.0)
    tracks, _ = track_contacts(p, NO_TRACKS, 0.0, *still, *_polar([[20.0, 0.0], [22.0, 0.0]], 0, 0, 0))
    # both contacts are within the gate of both tracks: 21.8 goes to 22 (0.2 m), 20.9 to 20
    _, est = track_contacts(p, tracks, DT, *still, *_polar([[20.9, 0.0], [21.8, 0.0]], 0, 0, 0))
    assert_array_equal(est.track, [0, 1])


def test_closing_contacts_are_handed_nearer_by_closing_speed_times_horizon():
    p = RangeRateParams(horizon=5.0)
    assert_allclose(closing_ranges(p, np.array([30.0, 30.0, 3.0]), np.array([0.0, 2.0, 1.0])),
                    [30.0, 20.0, 0.0])


def test_the_predicted_mode_hands_a_moving_track_where_it_will_be_and_a_still_one_as_seen():
    p = RangeRateParams(horizon=10.0)
    v = np.array([1.0, 0.0])  # a point crossing the bow northwards, 30 m ahead of a vehicle heading east
    tracks, est = _follow(p, 800, lambda t: (0.0, 0.0, math.pi / 2, 0.0, 0.0),
                          lambda t: np.array([[-10.0, 30.0], [5.0, 50.0]]) + np.outer([1.0, 0.0], v) * t)
    t = 799 * DT
    rng, brg = _polar(np.array([[-10.0 + t, 30.0], [5.0, 50.0]]), 0.0, 0.0, math.pi / 2)
    got_r, got_b = predicted_contacts(p, tracks, 0.0, 0.0, math.pi / 2, rng, brg)
    ahead = np.array([-10.0 + t + 10.0, 30.0])
    assert got_r[0] == pytest.approx(np.hypot(*ahead), abs=1e-2)
    assert got_b[0] == pytest.approx(math.atan2(ahead[1], ahead[0]) - math.pi / 2, abs=1e-3)
    assert got_r[1] == rng[1] and got_b[1] == brg[1]  # the still point is handed as it is seen
    same_r, same_b = avoidance_contacts(p, tracks, est, 0.0, 0.0, math.pi / 2, rng, brg)
    assert_array_equal(same_r, got_r)
    nearer = avoidance_contacts(RangeRateParams(mode='nearer', horizon=10.0), tracks, est, 0.0,
                                0.0, math.pi / 2, rng, brg)
    assert_array_equal(nearer[1], brg)


def test_a_still_cluster_through_the_quantised_sonar_is_never_taken_for_a_closing_contact():
    # Appendix A's 5 x 3 cluster passed at 1.54 m/s: 1 m range bins and 1 deg bearings make a
    # still point jitter; the default filter and deadband keep it still
    pts = np.array([[40.0 + q, 100.0 + k] for k in range(3) for q in range(5)])
    sonar = Sonar.from_params(SonarParams(110.0, 120.0, 1.0, 1.0), pts)
    p, tracks, quiet = RangeRateParams(), NO_TRACKS, NO_QUIET_ZONE
    worst = 0.0
    for i in range(1400):
        t = i * DT
        north, east = 42.0 - 3.0, 1.54 * t  # eastwards, 3 m south of the cluster's middle
        contacts, quiet = ping_quiet(sonar, quiet, north, east, math.pi / 2)
        tracks, est = track_contacts(p, tracks, t, north, east, math.pi / 2, 0.0, 1.54,
                                     contacts.range, contacts.bearing)
        worst = max(worst, float(est.closing.max()) if len(est.closing) else 0.0)
    assert worst == 0.0


@pytest.mark.parametrize('kw, message', [
    ({'alpha': 0.0}, 'alpha: expected 0 < alpha <= 1'),
    ({'beta': 2.0}, 'beta: expected 0 <= beta < 2'),
    ({'gate': -1.0}, 'gate: expected a finite number >= 0'),
    ({'horizon': math.inf}, 'horizon: expected a finite number >= 0'),
    ({'min_age': 0}, 'min_age: expected an integer >= 1'),
])
def test_bad_tracker_settings_are_refused_naming_the_field(kw, message):
    with pytest.raises(ValueError, match=message):
        RangeRateParams(**kw)


# -- the option in the in-process runner (remus-sim local) and where it is refused ---------------

def _crossing(**range_rate):
    from remus_mission.runner import compile_scenario
    from remus_mission.scenario import find_scenario, load_scenario
    over = {'autopilot': {'range_rate': range_rate}} if range_rate else None
    return compile_scenario(load_scenario(find_scenario('crossing_contact'), over))


def _vessel_cpa(sim) -> float:
    from remus_mission.results import summarize
    from remus_mission.runner import run
    return next(a.distance for a in summarize(sim.scenario, run(sim)).cpa if a.name == 'vessel')


def test_the_predicted_mode_widens_the_crossing_vessels_closest_approach_in_the_runner():
    base = _vessel_cpa(_crossing())
    assert _vessel_cpa(_crossing(enabled=False, mode='predicted')) == base  # off: the thesis's law
    on = _vessel_cpa(_crossing(enabled=True, mode='predicted', horizon=5.0))
    assert on > base + 1.0, (on, base)


def test_the_batch_core_refuses_the_option_in_one_line():
    from remus_mission.scenario import require_ideal_sonar
    from remus_msgs_py.params import ConfigError
    with pytest.raises(ConfigError, match=r'autopilot\.range_rate\.enabled: the range-rate option '
                       r'is not in remus-sim batch yet \(its vectorised core does not track'):
        require_ideal_sonar(load_planar(enabled=True), 'batch')
    require_ideal_sonar(load_planar(enabled=False), 'batch')  # off: nothing to refuse


def load_planar(**range_rate):
    from remus_mission.scenario import find_scenario, load_scenario
    return load_scenario(find_scenario('appendix_a'), {'autopilot': {'range_rate': range_rate}})


def test_a_vertical_scenario_refuses_the_option_naming_the_field():
    from remus_mission.scenario import find_scenario, load_scenario
    from remus_msgs_py.params import ConfigError
    with pytest.raises(ConfigError, match=r'autopilot\.range_rate\.enabled: the range-rate option '
                       'is planar so far'):
        load_scenario(find_scenario('depth_change'), {'autopilot': {'range_rate': {'enabled': True}}})


def test_the_realtime_gate_tracks_each_ping_once_however_many_states_it_answers():
    from remus_autopilot.gate import AnswerGate, GatePlan, gate_contacts, gate_mission, gate_state
    from remus_dynamics.model import VehicleState
    sim = _crossing(enabled=True)
    plan = GatePlan(lockstep=False, range_rate=sim.scenario.autopilot.range_rate, speed=1.5)
    gate, _ = gate_mission(plan, AnswerGate(), sim.autopilot)
    gate, _ = gate_contacts(plan, gate, 0, np.array([10.0]), np.array([0.1]))
    for k in range(3):  # three states answered on the one ping
        x = VehicleState(north=0.1 * k, east=0.0, psi=0.0, v=0.0, r=0.0)
        gate, reply = gate_state(plan, gate, 0.0625 * k, 62_500_000 * k, x, 0.0)
        assert reply is not None
    assert gate.tracks.age.tolist() == [1]  # tracked once
    gate, _ = gate_contacts(plan, gate, 3 * 62_500_000, np.array([10.0]), np.array([0.1]))
    gate, _ = gate_state(plan, gate, 0.25, 4 * 62_500_000, VehicleState(0.4, 0.0, 0.0, 0.0, 0.0), 0.0)
    assert gate.tracks.age.tolist() == [2]  # the next ping continues the track
