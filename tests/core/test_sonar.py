"""The forward-look sonar: window, range, quantisation, the appendix's unwrapped bearing, the index."""
import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from remus_sonar.sonar import NO_QUIET_ZONE, Sonar, SonarParams, ping, ping_quiet

PARAMS = dict(max_range=110.0, field_of_view_deg=120.0)


def _sonar(points, **kw):
    return Sonar.from_params(SonarParams(**{**PARAMS, **kw}), np.array(points, dtype=float))


def test_detects_inside_the_fan_only():
    pts = [[50, 0], [50, 80], [50, 90], [-50, 0], [0, 109.5], [0, 111]]  # north, east
    c = ping(_sonar(pts), 0.0, 0.0, 0.0)
    # 50 m ahead; 80 m east of 50 m north is 58 deg; 90 m is 60.9 deg (outside); astern; 90 deg.
    assert_array_equal(c.point, [0, 1])
    assert_allclose(c.range, [50.0, math.hypot(50, 80)])
    assert_allclose(c.bearing, [0.0, math.atan2(80, 50)])


def test_bearing_is_positive_to_starboard_and_relative_to_the_heading():
    c = ping(_sonar([[10, 10]]), 0.0, 0.0, math.radians(90.0))  # heading east
    assert math.degrees(c.bearing[0]) == pytest.approx(-45.0)


def test_quantises_to_one_degree_and_one_metre():
    s = _sonar([[30.4, 3.1]], bearing_resolution_deg=1.0, range_resolution=1.0)
    c = ping(s, 0.0, 0.0, 0.0)
    assert c.range[0] == 31.0  # hypot = 30.56
    assert math.degrees(c.bearing[0]) == pytest.approx(6.0)  # 5.82 deg


def test_appendix_window_sees_all_around_and_keeps_bearings_unwrapped():
    s = _sonar([[-10, 0.0001], [10, 0]], apply_field_of_view=False, wrap_bearing=False)
    c = ping(s, 0.0, 0.0, math.radians(-170.0))
    assert_array_equal(c.point, [0, 1])  # the point astern is seen too
    # atan2(.., -10) = 179.99 deg, minus psi = -170 deg: 349.99 deg, not -10 deg
    assert math.degrees(c.bearing[0]) == pytest.approx(349.99, abs=0.01)


def test_max_range_argument_narrows_but_never_widens():
    s = _sonar([[5, 0], [15, 0], [105, 0]])
    assert_array_equal(ping(s, 0, 0, 0, max_range=10.0).point, [0])
    assert_array_equal(ping(s, 0, 0, 0, max_range=500.0).point, [0, 1, 2])


def test_grid_index_gives_the_same_contacts_as_brute_force():
    rng = np.random.default_rng(7)
    pts = rng.uniform(-300, 300, size=(5000, 2))
    s = _sonar(pts)
    for n, e, psi in rng.uniform(-250, 250, size=(40, 3)):
        c = ping(s, n, e, psi)
        d = pts - [n, e]
        dist = np.hypot(d[:, 0], d[:, 1])
        brg = np.mod(np.arctan2(d[:, 1], d[:, 0]) - psi + np.pi, 2 * np.pi) - np.pi
        expected = np.flatnonzero((dist <= 110.0) & (np.abs(brg) <= math.radians(60.0)))
        assert_array_equal(c.point, expected)
        assert_allclose(c.range, dist[expected])


def test_no_obstacles_means_no_contacts():
    c = ping(_sonar(np.empty((0, 2))), 0.0, 0.0, 0.0)
    assert len(c) == 0


@pytest.mark.parametrize('field, value, message', [
    ('max_range', 0.0, 'max_range must be > 0'),
    ('field_of_view_deg', 400.0, r'field_of_view_deg must be in \(0, 360\]'),
    ('range_resolution', -1.0, 'range_resolution must be a finite number >= 0'),
])
def test_bad_settings_are_rejected_by_name(field, value, message):
    with pytest.raises(ValueError, match=message):
        SonarParams(**{**PARAMS, field: value})


def test_quiet_zones_never_hide_a_contact_and_spare_most_empty_pings():
    rng = np.random.default_rng(3)
    pts = np.vstack([rng.uniform(-10, 10, size=(60, 2)) + [150.0, 40.0], [[75.0, 0.3]]])
    sonar = _sonar(pts, bearing_resolution_deg=1.0, range_resolution=1.0)
    quiet = NO_QUIET_ZONE
    spared = {'out of range': 0, 'abeam': 0}
    for k in range(3000):  # 0.1 m steps north-east, weaving, past the lone point and the field
        n, e, psi = 0.1 * k, 0.02 * k, 0.2 + 0.3 * math.sin(k / 150.0)
        if quiet.holds(n, e, psi, 20.0):
            spared['abeam' if math.isfinite(quiet.psi_tolerance) else 'out of range'] += 1
        remembered, quiet = ping_quiet(sonar, quiet, n, e, psi, 20.0)
        assert_array_equal(remembered.point, ping(sonar, n, e, psi, 20.0).point)
    assert spared['out of range'] > 1500 and spared['abeam'] > 50, spared


def test_quiet_zones_hold_while_turning_and_sliding_past_points_just_outside_the_fan():
    rng = np.random.default_rng(11)
    spared = 0
    for _ in range(200):
        pts = rng.uniform(-25.0, 25.0, size=(int(rng.integers(1, 6)), 2))
        sonar, quiet = _sonar(pts), NO_QUIET_ZONE
        n, e, psi = 0.0, 0.0, rng.uniform(-math.pi, math.pi)
        for _ in range(60):
            spared += quiet.holds(n, e, psi, 20.0)
            remembered, quiet = ping_quiet(sonar, quiet, n, e, psi, 20.0)
            assert_array_equal(remembered.point, ping(sonar, n, e, psi, 20.0).point)
            step, course = rng.uniform(0.0, 0.5), rng.uniform(-math.pi, math.pi)  # sway, current
            n, e, psi = n + step * math.cos(course), e + step * math.sin(course), psi + rng.normal(0.0, 0.02)
    assert spared > 1000


def test_a_quiet_zone_is_a_value_the_caller_keeps_and_holds_only_for_its_reach():
    s = _sonar([[30.0, 0.0]])
    seen, quiet = ping_quiet(s, NO_QUIET_ZONE, 0.0, 0.0, 0.0, 20.0)  # 30 m away: quiet around the origin
    assert len(seen) == 0 and quiet.holds(0.0, 0.0, 0.0, 20.0) and not quiet.holds(0.0, 0.0, 0.0, 40.0)
    assert ping_quiet(s, quiet, 0.0, 0.0, 0.0, 20.0)[1] is quiet  # a skipped ping learns nothing new
    assert len(ping_quiet(s, quiet, 0.0, 0.0, 0.0, 40.0)[0]) == 1
    assert ping(s, 0.0, 0.0, 0.0, 40.0).point.tolist() == [0]  # the sonar itself holds no memory
    assert ping_quiet(dataclasses.replace(s, quiet_zones=False), NO_QUIET_ZONE, 0.0, 0.0, 0.0,
                      20.0)[1] is NO_QUIET_ZONE


def test_quantisation_rounds_halves_away_from_zero_on_both_sides():
    from remus_sonar.sonar import quantise as _quantise
    values = np.concatenate([np.arange(-5.0, 5.25, 0.25), [-0.0, 0.0, 1e-300, -2.5000000000000004],
                             np.random.default_rng(2).normal(0.0, 40.0, 5000)])
    expected = np.copysign(np.floor(np.abs(values) + 0.5), values)  # the rule, written plainly
    assert_array_equal(_quantise(values, 1.0), expected)
    assert_array_equal(np.signbit(_quantise(values, 1.0)), np.signbit(expected))
    assert_array_equal(_quantise(np.array([2.5, -2.5, 0.49]), 1.0), [3.0, -3.0, 0.0])
