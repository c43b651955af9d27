"""Metrics on hand-made tracks whose answers are known in closed form."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from remus_mission.metrics import (RUDDER_DEADBAND, Track, avoidance_episodes, clearance, collides,
                                   compute_metrics, rudder_reversals)


def straight_line(n=201):
    """North 0 m, east from 0 to 100 m in 0.5 m steps, heading east (psi = 90 deg)."""
    east = np.linspace(0.0, 100.0, n)
    return np.column_stack([np.zeros(n), east]), np.full(n, math.pi / 2)


@pytest.mark.parametrize('offset', [0.5, 3.0, 17.25])
def test_clearance_of_a_straight_line_past_a_point_is_its_offset(offset):
    pos, _ = straight_line()
    assert_allclose(clearance(pos, np.array([[offset, 50.25]])), offset, rtol=0, atol=1e-12)


def test_clearance_to_a_point_beyond_the_end_is_the_distance_to_the_end():
    pos, _ = straight_line()
    assert_allclose(clearance(pos, np.array([[3.0, 104.0]])), 5.0, atol=1e-12)


@pytest.mark.parametrize('rudder, plain, outside_deadband', [
    ([0.1, 0.2, -0.1, 0.3, -0.2], 3, 3),
    ([0.1, 0.0, -0.1], 1, 1),                     # zeros are skipped, not a sign
    ([0.1, 1e-14, -1e-14, 0.2], 2, 0),            # round-off around zero: only the plain count
    ([-0.1, -0.2, -0.3], 0, 0),
    ([], 0, 0),
])
def test_rudder_reversals_count_sign_changes(rudder, plain, outside_deadband):
    r = np.array(rudder, dtype=float)
    assert rudder_reversals(r) == plain
    assert rudder_reversals(r, RUDDER_DEADBAND) == outside_deadband


def test_avoidance_episodes_count_runs_of_nonzero_psi_oa():
    assert avoidance_episodes(np.array([0, 1, 1, 0, 0, 2, 0, 3, 3.0])) == 3
    assert avoidance_episodes(np.array([1.0, 0.0])) == 1
    assert avoidance_episodes(np.zeros(5)) == 0


@pytest.mark.parametrize('north, hit', [(0.0, True), (0.09, True), (0.2, False), (-0.5, False)])
def test_collision_is_a_point_inside_the_hull_rectangle(north, hit):
    pos, psi = straight_line()
    # hull 1.33 m x 0.191 m: half diameter 0.0955 m across the track
    assert collides(pos, psi, np.array([[north, 50.3]]), 1.33, 0.191) is hit


def test_compute_metrics_on_a_hand_made_run():
    pos, psi = straight_line(101)  # 1 m steps
    t = np.arange(101) * 0.5
    rudder = np.zeros(101)
    limit = math.radians(9.0)
    rudder[10:20] = limit          # 10 rows saturated
    rudder[20:25] = -0.01          # one reversal
    psi_oa = np.zeros(101)
    psi_oa[30:40] = 0.2
    psi_oa[60:65] = -0.1           # two episodes, 15 active rows
    track = Track(start=(0.0, 0.0), waypoints=((0.0, 100.0),), obstacle_names=('a', 'b'),
                  obstacle_points=(np.array([[2.0, 40.0]]), np.array([[-0.05, 70.0]])),
                  hull_length=1.33, hull_diameter=0.191, rudder_limit=limit)
    m = compute_metrics(track, t, pos[:, 0], pos[:, 1], psi, rudder, psi_oa,
                        np.zeros(101), [(0, 50.0)], True)
    assert m.completed and m.mission_time == 50.0
    assert_allclose(m.path_length, 100.0, atol=1e-12)
    assert_allclose(m.clearance, (2.0, 0.05), atol=1e-12)
    assert m.min_clearance == pytest.approx(0.05) and m.nearest_obstacle == 'b'
    assert m.collision
    assert m.rudder_reversals == 1 and m.rudder_reversals_deadband == 1
    assert m.saturated_fraction == pytest.approx(10 / 101)
    assert m.saturated_time == pytest.approx(5.0)
    assert m.psi_oa_episodes == 2 and m.psi_oa_active_time == pytest.approx(7.5)
    assert m.psi_oa_first_time == 15.0
    assert m.psi_oa_max == pytest.approx(0.2) and m.psi_oa_max_time == 15.0
    assert m.psi_oa_mean == pytest.approx((10 * 0.2 + 5 * 0.1) / 15)
    assert m.cte_max == (0.0,)
    doc = m.as_json()
    assert doc['psi_oa_max_deg'] == pytest.approx(math.degrees(0.2))
    assert doc['psi_oa_mean_deg'] == pytest.approx(math.degrees(m.psi_oa_mean))
