"""The batch core with the realistic sonar is the scalar runner with it, run by run: the same
keyed draws (remus_msgs_py.draws, vectorised over seeds), the same four laws
(remus_sonar.batch_realism beside remus_sonar.realism), the same trajectories to round-off."""
import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from remus_msgs_py.draws import (Purpose, normal, normal_seeds, seed_keys, uniform, uniform_keyed,
                                uniform_seeds, uniform_seeds_multi)
from remus_msgs_py.params import ConfigError
from remus_mission.analysis.batch import export_run, make_plan, run_batch, sonar_seed
from remus_mission.analysis.batch_core import simulate_fleet
from remus_mission.analysis.fleet import pack
from remus_mission.results import summarize
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import (find_scenario, load_scenario, require_ideal_sonar,
                                    scenario_from_mapping)
from remus_sonar.batch_realism import (BatchRealism, batch_poisson, batch_sense, poisson_table,
                                       realism_numbers, switches_of)
from remus_sonar.realism import (ClutterParams, DetectionParams, MeasurementParams,
                                 OcclusionParams, RealismParams, sense)

BLOCKS = ('detection', 'measurement', 'clutter', 'occlusion')
TOL = 1e-9  # m, rad: the batch core's standard (tests/analysis/test_batch_core.py)
BITING = {'detection': {'detection_threshold': 100.0}}
"""The shipped sonar detects everything within the avoidance law's reach: 100 dB of
threshold makes Pd fall across it, so detection changes the runs."""


def cluttered(blocks, seed, duration=60.0, **sonar):
    """cluttered_field with only ``blocks`` of the realistic sonar on, seeded ``seed``."""
    blocks_on = {b: {'enabled': b in blocks} for b in BLOCKS}
    for b, extra in sonar.items():
        blocks_on[b].update(extra)
    s = load_scenario(find_scenario('cluttered_field'), {'duration': duration, 'sonar': blocks_on})
    return dataclasses.replace(s, seed=seed)


def assert_same_runs(scenarios):
    sims = [compile_scenario(s) for s in scenarios]
    res = simulate_fleet(pack(sims), record=True)
    logs = [run(sim) for sim in sims]
    for k, (s, log) in enumerate(zip(scenarios, logs)):
        m = summarize(s, log)
        assert res.logs[k].shape == log.data.shape, k
        assert_allclose(res.logs[k], log.data, rtol=0, atol=TOL, err_msg=f'run {k}')
        assert res.completed[k] == log.completed
        assert res.collision[k] == m.collision
        assert res.waypoints_reached[k] == len(log.reached)
        assert res.rudder_reversals_deadband[k] == m.rudder_reversals_deadband
    return logs


@pytest.mark.parametrize('blocks', [(b,) for b in BLOCKS] + [BLOCKS], ids=lambda b: '+'.join(b))
def test_batch_rows_equal_the_runner_with_each_effect_alone_and_all_four(blocks):
    logs = assert_same_runs([cluttered(blocks, seed, **BITING) for seed in (0, 1, 7)])
    ideal = run(compile_scenario(cluttered((), 0)))
    assert any(log.data.shape != ideal.data.shape or not np.array_equal(log.data, ideal.data)
               for log in logs), 'the effect changed nothing: the test could not tell'
    if blocks != ('occlusion',):  # occlusion draws nothing; the others differ seed to seed
        rows = min(len(logs[0].data), len(logs[1].data))
        assert not np.array_equal(logs[0].data[:rows], logs[1].data[:rows])


def test_a_fleet_sweeping_the_detection_threshold_and_the_clutter_rate_equals_the_runner():
    assert_same_runs([cluttered(BLOCKS, 2, detection={'detection_threshold': dt},
                                clutter={'rate': rate}, measurement={'range_sigma': sigma})
                      for dt, rate, sigma in ((10.0, 2.0, 0.05), (100.0, 0.0, 0.0),
                                              (110.0, 6.0, 0.3))])


def test_a_pd_table_fleet_equals_the_runner():
    table = [[0.0, 1.0], [10.0, 0.6], [30.0, 0.1]]
    assert_same_runs([cluttered(('detection',), seed, detection={'pd_table': table})
                      for seed in (0, 3)])


def test_the_vectorised_draw_equals_the_scalar_draw_bit_for_bit():
    rng = np.random.default_rng(5)
    seeds = np.concatenate([[0, 1, 3, 2**32 + 4, 2**62 + 9], rng.integers(0, 2**40, 300)])
    index = rng.integers(0, 5000, seeds.size)
    for step in (0, 1, 12345):
        for purpose in Purpose:
            got = uniform_seeds(seeds, step, purpose, index)
            one = [uniform(int(s), step, purpose, [int(i)])[0] for s, i in zip(seeds, index)]
            many = [uniform(int(s), step, purpose, np.full(9, i))[0] for s, i in zip(seeds, index)]
            assert got.tobytes() == np.array(one).tobytes() == np.array(many).tobytes()
            zero = [uniform(int(s), step, purpose, [0])[0] for s in seeds]
            keyed = uniform_keyed(seed_keys(seeds), step, (purpose,))[0]
            assert keyed.tobytes() == np.array(zero).tobytes()
        both = uniform_seeds_multi(seeds, step, (Purpose.DETECT, Purpose.CLUTTER_RANGE), index)
        alone = uniform_seeds(seeds, step, Purpose.CLUTTER_RANGE, index)
        assert both[1].tobytes() == alone.tobytes()
    pair = (Purpose.RANGE_NOISE_A, Purpose.RANGE_NOISE_B)
    got = normal_seeds(seeds, 77, pair, index)
    want = [normal(int(s), 77, pair, [int(i)])[0] for s, i in zip(seeds, index)]
    assert got.tobytes() == np.array(want).tobytes()


def _params(k):
    return RealismParams(
        DetectionParams(enabled=True, detection_threshold=60.0 + 15.0 * k, fluctuation=3.0 + k),
        MeasurementParams(enabled=True, range_sigma=0.1 * k, bearing_sigma_deg=0.5 + k),
        ClutterParams(enabled=True, rate=3.0 * k),
        OcclusionParams(enabled=True, beam_width_deg=1.0 + 2.0 * k, shadow_gap=0.3 * k))


def test_batch_sense_equals_sense_run_by_run_bit_for_bit():
    """Random exact returns of four runs with different numbers: each run's returns are the
    scalar law's, bits and order."""
    gen = np.random.default_rng(11)
    params = [_params(k) for k in range(4)]
    seeds = np.array([3, 0, 2**33 + 1, 9], dtype=np.int64)
    counts = [40, 0, 25, 60]
    rows = [realism_numbers(p, 60.0, math.radians(60.0)) for p in params]
    rp = BatchRealism(*(np.array([r[f] for r in rows]) for f in BatchRealism._fields))
    runs, rngs, brgs, points, tss = [], [], [], [], []
    for k, c in enumerate(counts):
        runs.append(np.full(c, k, dtype=np.intp))
        rngs.append(gen.uniform(0.5, 50.0, c))
        brgs.append(np.round(gen.uniform(-1.0, 1.0, c), 2))  # ties in bearing, shadows
        points.append(np.sort(gen.choice(500, c, replace=False)).astype(np.intp))
        tss.append(gen.uniform(-30.0, 0.0, c))
    for step in (0, 41, 999):
        pairs = (np.concatenate(a) for a in (runs, rngs, brgs, points, tss))
        b_run, b_rng, b_brg = batch_sense(switches_of(params[0]), rp, seed_keys(seeds), step,
                                          *pairs, poisson_table(rp.clutter_rate))
        for k in range(4):
            rng, brg, _ = sense(params[k], int(seeds[k]), step, rngs[k], brgs[k], points[k],
                                tss[k], 60.0, math.radians(60.0))
            assert b_rng[b_run == k].tobytes() == rng.tobytes(), (step, k)
            assert b_brg[b_run == k].tobytes() == brg.tobytes(), (step, k)
        assert np.all(np.diff(b_run) >= 0)


@pytest.mark.parametrize('rate', [0.0, 0.3, 2.0, 7.5, 40.0, 1000.0])
def test_the_clutter_count_table_is_the_scalar_inversion(rate):
    from remus_sonar.realism import _poisson
    u = np.concatenate([np.random.default_rng(3).random(2000),
                        [0.0, 1.0 - 2.0**-53, 1.0 - 2.0**-52, 0.5]])
    table = poisson_table(np.full(u.size, rate))
    assert batch_poisson(table, u).tolist() == [_poisson(rate, float(v)) for v in u]


def test_the_ideal_sonar_packs_as_before_and_equals_the_runner():
    s = load_scenario(find_scenario('appendix_a'), {'duration': 60.0})
    fleet = pack([compile_scenario(s)])
    assert fleet.structure.realism is None and fleet.seeds is None
    assert not any(k.startswith('realism_') for k in fleet.values)
    assert_same_runs([s])


def test_a_batch_row_with_the_realistic_sonar_is_its_exported_scenario_run_locally():
    s = cluttered(BLOCKS, 3, duration=40.0)
    plan = make_plan(s, [], None, runs=3, seed=1)
    rows = run_batch(plan, workers=1)
    assert len({(r['clearance'], r['rudder_reversals']) for r in rows}) == 3  # replicates differ
    for row in (0, 2):
        data = export_run(plan, row)
        assert data['seed'] == sonar_seed(plan, s, row) == 3 + 2**32 + row
        local = scenario_from_mapping(data, 'exported')
        log = run(compile_scenario(local))
        m = summarize(local, log)
        assert rows[row]['steps'] == len(log.data)
        assert rows[row]['rudder_reversals_deadband'] == m.rudder_reversals_deadband
        assert 0.0 <= rows[row]['clearance'] - m.min_clearance <= 2e-3  # vertex vs segment


def test_batch_accepts_the_four_blocks_and_the_latency_and_still_refuses_the_rest():
    require_ideal_sonar(cluttered(BLOCKS, 0), 'batch')
    base = find_scenario('appendix_a')
    require_ideal_sonar(load_scenario(base, {'sonar': {'latency': 0.125}}), 'batch')
    refused = [
        (load_scenario(find_scenario('crossing_contact')), r'obstacles\[\d+\]\.(velocity|track)'),
        (load_scenario(base, {'autopilot': {'range_rate': {'enabled': True}}}),
         'autopilot.range_rate.enabled'),
        (load_scenario(base, {'faults': ['rudder:offset=1']}), 'faults'),
    ]
    for s, field in refused:
        with pytest.raises(ConfigError, match=rf'{field}: .* not in remus-sim batch yet'):
            require_ideal_sonar(s, 'batch')


def test_remus_sim_batch_sweeps_a_detection_parameter_with_the_realistic_sonar(tmp_path, capsys):
    from remus_mission.cli import main as cli_main
    out = tmp_path / 'rows.csv'
    code = cli_main(['batch', 'appendix_a', '--runs', '2', '--workers', '1', '--no-progress',
                     '--set', 'duration=60', '--set', 'sonar.detection.enabled=true',
                     '--set', 'sonar.occlusion.enabled=true',
                     '--sweep', 'sonar.detection.detection_threshold=[10,120]', '--out', str(out)])
    assert code == 0, capsys.readouterr().err
    lines = out.read_text().splitlines()
    assert len(lines) == 5 and 'detection_threshold' in lines[0]


@pytest.mark.parametrize('latency, ping_period', [(0.25, 0.0), (0.3, 0.25)])
def test_batch_rows_equal_the_runner_with_a_sonar_latency(latency, ping_period):
    """The latency's batch twin (a DelayLine of each ping's avoidance output, keyed on the step,
    its runs dropped with the fleet's: remus_sonar.latency.take_runs) against the runner's line
    of contacts; two scenarios of different lengths, so the fleet is compacted mid-run."""
    over = {'sonar': {'latency': latency, 'ping_period': ping_period}}
    scenarios = [load_scenario(find_scenario(n), over) for n in ('appendix_a', 'multiple_single_points')]
    logs = assert_same_runs(scenarios)
    plain = run(compile_scenario(load_scenario(find_scenario('appendix_a'),
                                               {'sonar': {'ping_period': ping_period}})))
    assert logs[0].data.shape != plain.data.shape or not np.array_equal(logs[0].data, plain.data)
    noisy = cluttered(BLOCKS, 3)  # and with every realism effect on
    assert_same_runs([dataclasses.replace(noisy, sonar=dataclasses.replace(noisy.sonar, latency=latency))])
