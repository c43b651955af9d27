"""The realistic sonar (issue 12, items 1-4): keyed draws, occlusion, detection, noise, clutter,
and the runner's use of them with the scenario's seed."""
from __future__ import annotations

import dataclasses
import json
import math
import textwrap

import numpy as np
import pytest
import yaml

from remus_mission.cli import main as cli_main
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario, resolved_mapping
from remus_msgs_py.params import ConfigError
from remus_msgs_py.draws import Purpose, normal, uniform, uniform_scalar
from remus_sonar.realism import (ClutterParams, DetectionParams, MeasurementParams, OcclusionParams,
                                 RealismParams, clutter, detection_probability, occluded, sense)
from remus_sonar.sonar import NO_QUIET_ZONE, Sonar, load_sonar, ping, ping_real

ALL_ON = ['--set', 'sonar.detection.enabled=true', '--set', 'sonar.measurement.enabled=true',
          '--set', 'sonar.clutter.enabled=true', '--set', 'sonar.occlusion.enabled=true']


# --- draws -------------------------------------------------------------------------------------

def test_a_draw_depends_on_its_own_key_only():
    many = uniform(3, 17, Purpose.DETECT, np.arange(1000))
    assert np.array_equal(uniform(3, 17, Purpose.DETECT, [5, 999]), many[[5, 999]])
    assert ((0.0 <= many) & (many < 1.0)).all()
    for other in (uniform(4, 17, Purpose.DETECT, np.arange(1000)),
                  uniform(3, 18, Purpose.DETECT, np.arange(1000)),
                  uniform(3, 17, Purpose.CLUTTER_RANGE, np.arange(1000))):
        assert np.mean(other == many) < 0.01  # a new seed, step or purpose is a new stream


def test_draws_are_uniform_and_normal_in_distribution():
    u = uniform(0, 1, Purpose.DETECT, np.arange(200_000))
    assert abs(u.mean() - 0.5) < 0.005 and abs(u.var() - 1 / 12) < 0.002
    hist, _ = np.histogram(u, bins=20, range=(0, 1))
    assert hist.min() > 0.95 * 10_000 and hist.max() < 1.05 * 10_000
    z = normal(0, 1, (Purpose.RANGE_NOISE_A, Purpose.RANGE_NOISE_B), np.arange(200_000))
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1.0) < 0.01
    assert abs(np.mean(np.abs(z) < 1.0) - 0.6827) < 0.005


# --- the four effects ----------------------------------------------------------------------------

def test_a_cluster_is_seen_by_its_near_face():
    # a 3 x 3 cluster 1 m apart, 60 m ahead: only the row facing the sonar is not shadowed
    north, east = np.meshgrid([60.0, 61.0, 62.0], [-1.0, 0.0, 1.0], indexing='ij')
    rng = np.hypot(north, east).ravel()
    brg = np.arctan2(east, north).ravel()
    shadow = occluded(rng, brg, OcclusionParams(enabled=True))
    assert np.array_equal(~shadow, north.ravel() == 60.0)
    # a point beside the beam (2 deg off at 60 m) is not shadowed by a nearer one
    two = occluded(np.array([60.0, 70.0]), np.radians([0.0, 2.0]), OcclusionParams(enabled=True))
    assert not two.any()
    same = occluded(np.array([60.0, 60.3]), np.radians([0.0, 0.2]), OcclusionParams(enabled=True))
    assert not same.any()  # within the shadow gap: the same face


def test_pd_falls_with_range_and_is_one_half_where_the_signal_excess_is_zero():
    p = DetectionParams(enabled=True)
    r = np.linspace(1.0, 200.0, 400)
    pd = detection_probability(r, np.full_like(r, p.target_strength), p)
    assert (np.diff(pd) <= 0.0).all() and pd[0] == 1.0 and pd[-1] < 1e-6
    lo, hi = 1.0, 200.0  # bisect SE(r) = 0 from the equation's terms
    for _ in range(60):
        mid = (lo + hi) / 2
        se = (p.source_level - 2 * (20 * math.log10(mid) + p.absorption * mid) + p.target_strength
              - (p.noise_level - p.directivity_index) - p.detection_threshold)
        lo, hi = (mid, hi) if se > 0 else (lo, mid)
    assert detection_probability(np.array([lo]), np.array([p.target_strength]), p)[0] == pytest.approx(0.5, abs=1e-6)
    louder = detection_probability(np.array([lo]), np.array([p.target_strength + 5.0]), p)[0]
    assert louder == pytest.approx(0.8413, abs=1e-3)  # one sigma more excess


def test_a_pd_table_is_interpolated_and_held_beyond_its_ends():
    p = DetectionParams(enabled=True, pd_table=((10.0, 1.0), (50.0, 0.5), (100.0, 0.0)))
    got = detection_probability(np.array([0.0, 10.0, 30.0, 75.0, 150.0]), np.zeros(5), p)
    assert got.tolist() == [1.0, 1.0, 0.75, 0.25, 0.0]


def test_detections_happen_as_often_as_pd_says():
    p = RealismParams(detection=DetectionParams(enabled=True, pd_table=((0.0, 0.3), (200.0, 0.3))))
    seen = 0
    for step in range(4000):
        rng, _, _ = sense(p, 11, step, np.array([50.0]), np.array([0.0]), np.array([4]),
                          np.array([-15.0]), 110.0, 1.0)
        seen += rng.size
    assert abs(seen / 4000 - 0.3) < 4 * math.sqrt(0.3 * 0.7 / 4000)


def test_range_and_bearing_noise_have_their_sigmas_and_clutter_its_rate():
    p = RealismParams(measurement=MeasurementParams(enabled=True, range_sigma=0.4, bearing_sigma_deg=2.0),
                      clutter=ClutterParams(enabled=True, rate=3.0))
    dr, db, counts = [], [], []
    for step in range(3000):
        rng, brg, point = sense(p, 5, step, np.array([40.0]), np.array([0.1]), np.array([0]),
                                np.array([-15.0]), 110.0, math.radians(60.0))
        assert point[0] == 0 and (point[1:] == -1).all()  # the return first, clutter after
        dr.append(rng[0] - 40.0)
        db.append(math.degrees(brg[0] - 0.1))
        counts.append(point.size - 1)
        assert (rng[1:] <= 110.0).all() and (np.abs(brg[1:]) <= math.radians(60.0)).all()
    assert np.std(dr) == pytest.approx(0.4, rel=0.05) and abs(np.mean(dr)) < 0.03
    assert np.std(db) == pytest.approx(2.0, rel=0.05)
    assert np.mean(counts) == pytest.approx(3.0, rel=0.05)
    assert np.var(counts) == pytest.approx(3.0, rel=0.15)  # Poisson: variance = mean


def test_clutter_is_uniform_over_the_fans_area():
    rngs = np.concatenate([clutter(1, s, ClutterParams(enabled=True, rate=5.0), 100.0, 1.0)[0]
                           for s in range(2000)])
    assert np.mean(rngs < 100.0 / math.sqrt(2.0)) == pytest.approx(0.5, abs=0.02)  # half the area


# --- the sonar and the runner ---------------------------------------------------------------------

def _sonar(**blocks):
    params = load_sonar(overrides={k: {'enabled': True, **v} for k, v in blocks.items()})
    pts = np.array([[30.0, 0.0], [31.0, 0.0], [60.0, 5.0], [80.0, -20.0]])
    return Sonar.from_params(params, pts)


def test_with_every_effect_off_a_real_ping_is_the_ideal_ping():
    sonar = _sonar()
    got, _ = ping_real(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.1, seed=1, step=3)
    want = ping(sonar, 0.0, 0.0, 0.1)
    assert np.array_equal(got.range, want.range) and np.array_equal(got.bearing, want.bearing)
    assert np.array_equal(got.point, want.point)


def test_a_real_ping_is_quantised_after_its_noise_and_keyed_on_seed_and_step():
    sonar = _sonar(measurement={'range_sigma': 0.3}, occlusion={})
    a, _ = ping_real(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.0, seed=1, step=3)
    again, _ = ping_real(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.0, seed=1, step=3)
    assert np.array_equal(a.range, again.range) and np.array_equal(a.point, again.point)
    assert 1 not in a.point and 0 in a.point  # 31 m is behind 30 m in the same beam
    assert np.array_equal(a.range, np.round(a.range))  # 1 m range bins
    later = [ping_real(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.0, seed=1, step=s)[0].range for s in range(4, 40)]
    assert any(not np.array_equal(r, a.range) for r in later)  # 0.3 m noise crosses a bin edge


def _local(capsys, *args):
    assert cli_main(['local', 'appendix_a', '--json', *args]) == 0
    return json.loads(capsys.readouterr().out)


def test_a_run_with_the_realistic_sonar_depends_on_its_seed_only(capsys):
    s = load_scenario(find_scenario('appendix_a'), {
        'sonar': {'detection': {'enabled': True}, 'measurement': {'enabled': True},
                  'clutter': {'enabled': True, 'rate': 4.0}, 'occlusion': {'enabled': True}}})
    a = run(compile_scenario(s)).data
    b = run(compile_scenario(s)).data
    c = run(compile_scenario(dataclasses.replace(s, seed=1))).data
    ideal = run(compile_scenario(load_scenario(find_scenario('appendix_a')))).data
    assert np.array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)
    assert a.shape != ideal.shape or not np.array_equal(a, ideal)
    assert _local(capsys, *ALL_ON, '--set', 'sonar.clutter.rate=4', '--set', 'seed=1')['mission_time'] == pytest.approx(c[-1, 0])


def test_seed_and_target_strength_come_from_the_scenario_and_round_trip(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text(textwrap.dedent("""\
        name: ts
        seed: 42
        start: {north: 0.0, east: 0.0, psi_deg: 0.0}
        waypoints: [[100.0, 0.0]]
        obstacles:
          - {name: loud, north: 50.0, east: 3.0, target_strength: -5.0}
          - {name: default, north: 60.0, east: -3.0, width: 2}
        sonar: {detection: {enabled: true}}
        """))
    s = load_scenario(path)
    assert s.seed == 42
    assert s.point_target_strength[0] == -5.0 and np.isnan(s.point_target_strength[1:]).all()
    m = resolved_mapping(s)
    assert m['seed'] == 42 and m['obstacles'][0]['target_strength'] == -5.0
    assert 'target_strength' not in m['obstacles'][1] and m['sonar']['detection']['enabled']
    back = tmp_path / 'back.yaml'
    back.write_text(yaml.safe_dump(m))
    assert load_scenario(back).seed == 42 and load_scenario(back).sonar == s.sonar
    plain = resolved_mapping(load_scenario(find_scenario('appendix_a')))
    assert 'seed' not in plain and 'detection' not in plain['sonar']  # resolves as before


@pytest.mark.parametrize('block, field, value, why', [
    ('detection', 'pd_table', [[10.0, 0.5], [20.0, 0.9]], 'must not increase'),
    ('detection', 'pd_table', [[10.0, 1.5]], 'in [0, 1]'),
    ('detection', 'pd_table', [[20.0, 0.5], [10.0, 0.4]], 'ranges must increase'),
    ('measurement', 'range_sigma', -0.1, '>= 0'),
    ('clutter', 'rate', -1.0, 'rate must be in'),
    ('occlusion', 'beam_width_deg', 0.0, '> 0'),
])
def test_bad_realism_input_is_refused_naming_the_field(tmp_path, block, field, value, why):
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({'name': 'bad', 'start': {'north': 0.0, 'east': 0.0, 'psi_deg': 0.0},
                                    'waypoints': [[10.0, 0.0]], 'sonar': {block: {field: value}}}))
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert f'sonar.{block}' in str(err.value) and why in str(err.value) and 'bad.yaml' in str(err.value)


def test_the_python_and_numpy_paths_of_a_draw_give_the_same_bits():
    for seed, step in ((0, 0), (2**40 + 3, 123456789), (7, 2**31)):
        big = uniform(seed, step, Purpose.CLUTTER_RANGE, np.arange(100))  # numpy path
        small = [uniform(seed, step, Purpose.CLUTTER_RANGE, np.arange(i, i + 3)) for i in range(0, 99, 3)]
        assert np.array_equal(np.concatenate(small), big[:99])
        assert uniform_scalar(seed, step, Purpose.CLUTTER_RANGE, 42) == big[42]


def test_the_runners_shorter_reach_gives_the_full_pings_trajectory():
    s = load_scenario(find_scenario('appendix_a'), {
        'sonar': {'detection': {'enabled': True}, 'occlusion': {'enabled': True},
                  'measurement': {'enabled': True, 'range_sigma': 2.0}, 'clutter': {'enabled': True}}})
    sim = compile_scenario(s)
    assert sim.sonar_reach < s.sonar.max_range  # the relevance range plus the noise's reach
    full = dataclasses.replace(sim, sonar_reach=s.sonar.max_range)
    assert np.array_equal(run(sim).data, run(full).data)


def test_a_vertical_scenario_with_the_realistic_sonar_is_refused_naming_the_block(capsys):
    code = cli_main(['local', 'depth_change', '--set', 'sonar.clutter.enabled=true'])
    err = capsys.readouterr().err
    assert code == 2 and 'sonar.clutter.enabled' in err and 'planar so far' in err

