"""The 3-D batch core is runner3d, many vehicles at once: same trajectories and metrics to round-off."""
import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from remus_mission.analysis.batch import _field_scenario, make_plan
from remus_mission.analysis.batch_core3d import simulate_fleet3d
from remus_mission.analysis.fields import FieldSpec
from remus_mission.analysis.fleet3d import pack3d
from remus_mission.results import summarize3d
from remus_mission.runner3d import COLUMNS3D, compile_scenario3d, run3d
from remus_mission.scenario import find_scenario, load_scenario
from remus_sonar.gated3d import compile_fan3d

SCENARIOS_3D = ['seamount_crossing', 'mixed_height_field', 'terrain_following', 'depth_change']
TOL = 1e-9  # m, rad: numpy's SIMD atan2/tanh/sin may differ from math's in the last bit


def with_field(name, mode, seed, replicates, field=FieldSpec(clusters=(2, 5), corridor=8.0)):
    """``replicates`` compiled runs of ``name`` on the batch's random fields (at the start depth)."""
    s = load_scenario(find_scenario(name), {'mode': mode})
    plan = make_plan(s, [], field, runs=len(replicates), seed=seed)
    base = compile_scenario3d(s)
    sims = []
    for i in replicates:
        sf = _field_scenario(plan, s, i)
        fan = compile_fan3d(s.sonar, sf.world.points, sf.world.seabed, base.sonar_reach)
        sims.append(dataclasses.replace(base, scenario=sf, fan=fan, sonar=fan.sonar,
                                        open_water=fan.open_water))
    return sims


def _none(v):
    return math.nan if v is None else v


def assert_same_runs(sims):
    res = simulate_fleet3d(pack3d(sims), record=True)
    b = res.planar
    for k, sim in enumerate(sims):
        s = sim.scenario
        log = run3d(sim)
        m = summarize3d(s, log)
        assert b.logs[k].shape == log.data.shape, s.name
        assert_allclose(b.logs[k], log.data, rtol=0, atol=TOL, equal_nan=True,
                        err_msg=f'{s.name}: {COLUMNS3D}')
        assert b.completed[k] == log.completed
        assert b.collision[k] == m.planar.collision
        assert b.waypoints_reached[k] == len(log.reached)
        assert b.rudder_reversals_deadband[k] == m.planar.rudder_reversals_deadband
        assert_allclose(b.saturated_fraction[k], m.planar.saturated_fraction, atol=1e-12)
        assert_allclose(b.psi_oa_max[k], m.planar.psi_oa_max, atol=TOL)
        assert_allclose(b.path_length[k], m.planar.path_length, rtol=1e-12)
        clear = math.inf if m.planar.min_clearance is None else m.planar.min_clearance
        assert_allclose(b.clearance[k], clear, atol=TOL)
        if log.completed:
            assert b.mission_time[k] == log.reached[-1][1]
        legs = len(s.waypoints)
        assert_allclose(res.depth_error_max[k, :legs], [_none(v) for v in m.depth_error_max],
                        atol=TOL, equal_nan=True)
        assert_allclose(res.depth_error_rms[k, :legs], [_none(v) for v in m.depth_error_rms],
                        atol=TOL, equal_nan=True)
        assert_allclose(res.min_altitude[k], _none(m.min_altitude), atol=TOL, equal_nan=True)
        assert_allclose(res.seabed_clearance[k], _none(m.seabed_clearance), atol=TOL,
                        equal_nan=True)
        assert_allclose(res.max_pitch[k], m.max_pitch, atol=TOL)
        assert_allclose([res.min_depth[k], res.max_depth[k]], [m.min_depth, m.max_depth], atol=TOL)
        assert res.stern_plane_reversals[k] == m.stern_plane_reversals
        assert res.stern_plane_reversals_deadband[k] == m.stern_plane_reversals_deadband
        for name in ('stern_plane_saturated_time', 'over_time', 'around_time', 'guarded_time'):
            assert_allclose(getattr(res, name)[k], getattr(m, name), atol=1e-9, err_msg=name)


@pytest.mark.parametrize('mode', ['corrected', 'thesis'])
@pytest.mark.parametrize('name', SCENARIOS_3D)
def test_the_3d_batch_core_follows_runner3d_on_every_3d_scenario(name, mode):
    assert_same_runs([compile_scenario3d(load_scenario(find_scenario(name), {'mode': mode}))])


@pytest.mark.parametrize('mode', ['corrected', 'thesis'])
def test_the_3d_batch_core_follows_runner3d_on_random_fields(mode):
    assert_same_runs(with_field('mixed_height_field', mode, 3, range(4)))


def test_the_3d_batch_core_follows_runner3d_on_random_fields_over_a_seabed():
    assert_same_runs(with_field('terrain_following', 'corrected', 9, range(2),
                                FieldSpec(clusters=(3, 6), corridor=10.0)))


def test_a_3d_run_does_not_depend_on_its_fleet_mates():
    sims = with_field('mixed_height_field', 'corrected', 2, range(5))
    together = simulate_fleet3d(pack3d(sims), record=True)
    alone = simulate_fleet3d(pack3d(sims[3:4]), record=True)
    np.testing.assert_array_equal(together.planar.logs[3], alone.planar.logs[0])
    assert together.min_altitude[3] == alone.min_altitude[0]
    assert together.planar.clearance[3] == alone.planar.clearance[0]


def test_pack3d_refuses_runs_of_different_structure():
    a = compile_scenario3d(load_scenario(find_scenario('depth_change'), {'mode': 'corrected'}))
    b = compile_scenario3d(load_scenario(find_scenario('depth_change'), {'mode': 'thesis'}))
    with pytest.raises(ValueError, match='differs in structure'):
        pack3d([a, b])


def test_a_3d_field_stands_at_the_start_depth_and_replaces_the_shapes():
    sims = with_field('mixed_height_field', 'corrected', 1, range(1))
    world = sims[0].scenario.world
    assert world.shapes == () and len(world.points) > 0
    assert np.all(world.points[:, 2] == sims[0].scenario.start.depth)
    assert world.seabed is not None


# The new batch twins against their scalar laws (each beside its scalar form, in its package).

def test_batch_level_elevation_is_the_scalar_one_run_by_run():
    from remus_autopilot.autopilot3d import level_elevation
    from remus_autopilot.batch import batch_level_elevation
    rng = np.random.default_rng(0)
    elev, brg = rng.uniform(-0.6, 0.4, 50), rng.uniform(-1.0, 1.0, 50)
    theta = np.repeat([0.0, 0.2, -0.3], [10, 20, 20])
    ours = batch_level_elevation(elev, brg, theta)
    for th in (0.0, 0.2, -0.3):
        k = theta == th
        assert_allclose(ours[k], level_elevation(elev[k], brg[k], th), rtol=0, atol=1e-15)


@pytest.mark.parametrize('name', ['terrain_following', 'mixed_height_field'])
def test_batch_gated_ping_is_each_runs_gated_ping(name):
    from remus_sonar.batch_gated3d import batch_gated_ping
    from remus_sonar.gated3d import NOT_QUIET, gated_ping
    sim = compile_scenario3d(load_scenario(find_scenario(name)))
    fan, s = sim.fan, sim.scenario
    rng = np.random.default_rng(1)
    n = 12
    north = rng.uniform(0.0, 250.0, n)
    east = rng.uniform(-20.0, 140.0, n) if name == 'terrain_following' else rng.uniform(-15.0, 15.0, n)
    z = rng.uniform(8.0, 16.0, n)
    psi = rng.uniform(-np.pi, np.pi, n)
    theta = np.where(np.arange(n) % 3 == 0, 0.0, rng.uniform(-0.3, 0.3, n))
    k = len(fan.sonar.depth)
    pairs = (np.repeat(np.arange(n, dtype=np.intp), k), np.tile(np.arange(k, dtype=np.intp), n))
    seen = batch_gated_ping(fan.sonar, fan.open_water, fan.reach, north, east, z, psi, theta, pairs)
    for i in range(n):
        one, _ = gated_ping(fan, NOT_QUIET, north[i], east[i], z[i], psi[i], theta[i])
        mine = seen.run == i
        assert np.array_equal(seen.point[mine], one.point) and np.array_equal(seen.beam[mine], one.beam)
        for a, b in ((seen.range, one.range), (seen.bearing, one.bearing),
                     (seen.elevation, one.elevation)):
            assert_allclose(a[mine], b, rtol=0, atol=1e-12, err_msg=s.name)


def test_the_schedule_table_holds_the_scalar_steppers_numbers():
    from remus_dynamics.batch_diving import BatchDiving, BatchDivingState, make_batch_diving_stepper
    from remus_dynamics.batch_plant3d import ScheduleTable
    from remus_dynamics.diving import DivingState
    x0 = (0.1, 0.02, 0.03, 5.0)
    sim = compile_scenario3d(load_scenario(find_scenario('depth_change')))
    v = sim.vehicle
    table = ScheduleTable([v], np.zeros(3, dtype=np.intp), 'exact')
    u = np.array([v.params.speed, 1.0, 1.2345])
    assert table.update(u) and not table.update(u)
    sched = table.schedule()
    for i, ui in enumerate(u):
        m = v.steering(float(ui)).matrices
        assert [z[i] for z in sched.zoh.full] == list(m.full.coefficients)
        assert [z[i] for z in sched.zoh.half] == list(m.half.coefficients)
        assert sched.steering.speed[i] == v.scheduled(float(ui))
        x = v.diving(float(ui))(DivingState(0.1, 0.02, 0.03, 5.0), 0.05)
        one = make_batch_diving_stepper('exact', sim.dt)(
            BatchDivingState(*(np.array([c]) for c in x0)), np.array([0.05]),
            BatchDiving(*(a[i:i + 1] for a in sched.diving)),
            tuple(c[i:i + 1] for c in sched.diving_zoh))
        assert [float(c[0]) for c in one] == list(x)
