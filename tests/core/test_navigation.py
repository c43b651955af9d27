"""The navigation estimate (remus_dynamics.navigation, issue 12 item 9): dead reckoning with
noise and bias between periodic fixes; the autopilot steers on it, the metrics keep the truth."""
from __future__ import annotations

import math

import numpy as np
import pytest

from remus_dynamics.navigation import NavigationParams, advance_estimate, initial_estimate
from remus_mission.results import summarize
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario
from remus_msgs_py.params import ConfigError


def _run(**nav):
    s = load_scenario(find_scenario('appendix_a'), {'navigation': nav} if nav else None)
    log = run(compile_scenario(s))
    return s, log, summarize(s, log)


def test_off_the_run_is_the_thesis_run_and_reports_no_navigation_error():
    _, log, m = _run()
    assert log.estimate is None and 'navigation_error' not in m.as_json()
    _, off, _ = _run(enabled=False, heading_bias_deg=5.0)
    assert np.array_equal(off.data, log.data)


def test_a_perfect_dead_reckoning_stays_within_its_integration_error():
    _, log, m = _run(enabled=True, speed_noise=0.0, heading_noise_deg=0.0, fix_period=0.0)
    err = m.navigation_error
    assert err is not None and err.max < 0.5, err  # Euler DR against the exact model over 7 km
    assert log.estimate.shape == (len(log.data), 2)


def test_a_heading_bias_drifts_the_truth_off_the_track_the_autopilot_believes_it_is_on():
    _, _, plain = _run()
    _, _, biased = _run(enabled=True, speed_noise=0.0, heading_noise_deg=0.0, heading_bias_deg=3.0,
                        fix_period=0.0)
    assert biased.navigation_error.max > 10.0
    assert max(biased.cte_max) > max(plain.cte_max) + 3.0  # measured on the truth
    _, _, fixed = _run(enabled=True, speed_noise=0.0, heading_noise_deg=0.0, heading_bias_deg=3.0,
                       fix_period=20.0, fix_error=0.0)
    assert fixed.navigation_error.max < biased.navigation_error.max / 3  # fixes bound the drift


def test_a_fix_lands_within_its_error_of_the_truth_and_the_draws_follow_the_seed():
    p = NavigationParams(enabled=True, fix_period=10.0, fix_error=2.0)
    est = initial_estimate(0.0, 0.0)
    off = [advance_estimate(p, est, seed, 160, 10.0, 0.0625, 0.0, 1.5, 0.0, 100.0, 50.0)
           for seed in (0, 0, 1)]
    assert off[0] == off[1] and off[0] != off[2]
    assert off[0].last_fix == 10.0 and math.hypot(off[0].north - 100.0, off[0].east - 50.0) < 12.0
    between = advance_estimate(p, off[0], 0, 161, 10.0625, 0.0625, 0.0, 1.5, 0.0, 100.1, 50.0)
    assert between.last_fix == 10.0 and between.north > off[0].north  # dead reckoning north


def test_the_estimate_is_the_same_for_one_seed_and_differs_for_another():
    s = load_scenario(find_scenario('appendix_a'), {'navigation': {'enabled': True}})
    a, b = run(compile_scenario(s)), run(compile_scenario(s))
    assert np.array_equal(a.estimate, b.estimate) and np.array_equal(a.data, b.data)
    other = load_scenario(find_scenario('appendix_a'), {'navigation': {'enabled': True}, 'seed': 4})
    c = run(compile_scenario(other))
    assert c.estimate.shape != a.estimate.shape or not np.array_equal(c.estimate, a.estimate)


@pytest.mark.parametrize('field, value, message', [
    ('speed_noise', -0.1, 'expected a finite number >= 0'),
    ('fix_period', float('nan'), 'expected a finite number'),
    ('heading_bias_deg', float('inf'), 'expected a finite number'),
])
def test_bad_navigation_values_are_refused_naming_the_field(field, value, message):
    with pytest.raises(ConfigError, match=rf'navigation.*{field}.*{message}'):
        load_scenario(find_scenario('appendix_a'), {'navigation': {'enabled': True, field: value}})


def test_where_it_is_not_built_yet_it_is_refused_in_one_line():
    from remus_mission.scenario import require_true_navigation
    s = load_scenario(find_scenario('appendix_a'), {'navigation': {'enabled': True}})
    with pytest.raises(ConfigError, match=r'navigation\.enabled: the navigation estimate is not in '
                       r'remus-sim batch yet \(its vectorised core steers on the true position\)'):
        require_true_navigation(s, 'batch')
    with pytest.raises(ConfigError, match=r'navigation\.enabled: the navigation estimate is planar'):
        load_scenario(find_scenario('depth_change'), {'navigation': {'enabled': True}})
