"""3-D batch core against the planar batch core on the same mission, timed in the same run (issue 11).

    .venv/bin/python bench/bench_batch3d.py [--runs 200] [--repeat 3]

The vertical twin idea of bench/bench_core3d.py, for the vectorised cores: the Appendix A
mission (both modes) on ``--runs`` seeded random fields (the default field of ``remus-sim
batch``), simulated by the planar batch core (``analysis.batch_core.simulate_fleet``) and, as a
``vertical: true`` twin (the same waypoints and fields, the fields at the start depth, a flat
seabed 200 m down, the depth law holding the start depth, every 3-D piece on), by the 3-D
batch core (``analysis.batch_core3d.simulate_fleet3d``). The twin's horizontal trajectories
are the planar ones (the level 3-D ping is the 2-D ping; checked here on the step counts and
outcomes), so both cores do the same vehicle-steps. Prints vehicle-steps/s of each and the
ratio 3-D / 2-D; process CPU time, best of ``--repeat`` (interleaved), packing excluded. Then
the four 3-D scenarios' own batch rate (different missions, for scale). Nothing asserts a time.

``--phases`` adds, per mode, where the 3-D core's time goes: each law the core calls is wrapped
in a process-time timer for one more run (the wrappers add a little; shares, not rates).
"""
from __future__ import annotations

import argparse
import collections
import dataclasses
import os
import time
from typing import Any, Callable

import numpy as np

from bench_core3d import SCENARIOS_3D, interleaved, vertical_twin
from remus_mission.analysis.batch_core import simulate_fleet
import remus_mission.analysis.batch_core3d as core3d
from remus_mission.analysis.batch_core3d import simulate_fleet3d
from remus_mission.analysis.fields import FieldSpec, random_field, run_generator
from remus_mission.analysis.fleet import pack
from remus_mission.analysis.fleet3d import pack3d
from remus_mission.obstacles import compile_obstacles, compile_world
from remus_mission.runner import compile_scenario
from remus_mission.runner3d import compile_scenario3d
from remus_mission.scenario import Scenario, find_scenario, load_scenario
from remus_sonar.gated3d import compile_fan3d
from remus_sonar.sonar import Sonar


def fields(s: Scenario, runs: int, seed: int) -> list:
    return [random_field(FieldSpec(), (s.start.north, s.start.east),
                         [(w.north, w.east) for w in s.waypoints], run_generator(seed, i))
            for i in range(runs)]


def planar_fleet(mode: str, runs: int, seed: int):
    s = load_scenario(find_scenario('appendix_a'), {'mode': mode})
    base = compile_scenario(s)
    sims = []
    for specs in fields(s, runs, seed):
        sf = dataclasses.replace(s, obstacles=compile_obstacles(specs, s.obstacle_layout),
                                 obstacle_specs=specs)
        sims.append(dataclasses.replace(base, scenario=sf, sonar=Sonar.from_params(s.sonar, sf.points)))
    return pack(sims)


def vertical_fleet(mode: str, runs: int, seed: int):
    s = vertical_twin('appendix_a', mode)
    base = compile_scenario3d(s)
    assert s.world is not None
    sims = []
    for specs in fields(s, runs, seed):
        obstacles = compile_obstacles(specs, s.obstacle_layout)
        world = compile_world(obstacles, [], [], s.world.seabed, depth=s.start.depth)
        sf = dataclasses.replace(s, obstacles=obstacles, obstacle_specs=specs, world=world)
        fan = compile_fan3d(s.sonar, world.points, world.seabed, base.sonar_reach)
        sims.append(dataclasses.replace(base, scenario=sf, fan=fan, sonar=fan.sonar,
                                        open_water=fan.open_water))
    return pack3d(sims)


PHASES = ('batch_gated_ping', '_autopilot3d', 'batch_advance3d', 'accumulate3d',
          'batch_avoidance_term', 'accumulate', 'pair_hull_clearance', 'body_axis', '_cull',
          'batch_seabed_depth', 'batch_fin_angles', '_next_leg')
"""The callees of the 3-D core's step loop that :func:`phase_table` times."""


def phase_table(fleet) -> list[tuple[str, float]]:
    """Process time [s] of each of :data:`PHASES` over one run of ``fleet``, then the loop's own
    (``'loop itself'``) and the total; the core's module is restored afterwards."""
    spent: collections.Counter[str] = collections.Counter()

    def timed(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def call(*args: Any, **kwargs: Any) -> Any:
            t0 = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[name] += time.process_time() - t0
        return call

    saved = {name: getattr(core3d, name) for name in PHASES}
    try:
        for name, fn in saved.items():
            setattr(core3d, name, timed(name, fn))
        t0 = time.process_time()
        core3d.simulate_fleet3d(fleet)
        total = time.process_time() - t0
    finally:
        for name, fn in saved.items():
            setattr(core3d, name, fn)
    rows = sorted(spent.items(), key=lambda kv: -kv[1])
    return rows + [('loop itself', total - sum(spent.values())), ('total', total)]


def print_phases(mode: str, fleet) -> None:
    rows = phase_table(fleet)
    total = rows[-1][1]
    print(f'  where the 3-D core\'s time goes, appendix_a {mode} (instrumented run, {total:.2f} s)')
    for name, spent in rows[:-1]:
        print(f'    {name:24s} {spent:7.3f} s {100 * spent / total:5.1f} %')


def bench_same_mission(runs: int, repeat: int, seed: int, phases: bool = False) -> None:
    print(f'same mission on {runs} random fields: planar batch core vs 3-D batch core (vertical twin)')
    print(f"{'mission':24s} {'vehicle-steps':>14s} {'2-D steps/s':>12s} {'3-D steps/s':>12s} "
          f"{'3-D / 2-D':>10s}")
    for mode in ('corrected', 'thesis'):
        f2, f3 = planar_fleet(mode, runs, seed), vertical_fleet(mode, runs, seed)
        r2, r3 = simulate_fleet(f2), simulate_fleet3d(f3)
        assert np.array_equal(r2.steps, r3.planar.steps), 'not the same mission'
        assert np.array_equal(r2.completed, r3.planar.completed), 'not the same mission'
        steps = int(r2.steps.sum())
        t = interleaved(repeat, {'2d': lambda: simulate_fleet(f2), '3d': lambda: simulate_fleet3d(f3)})
        s2, s3 = steps / t['2d'], steps / t['3d']
        print(f"{'appendix_a ' + mode:24s} {steps:14d} {s2:12.0f} {s3:12.0f} {s3 / s2:10.2f}")
        if phases:
            print_phases(mode, f3)


def bench_scenarios(runs: int) -> None:
    print(f'\nthe 3-D scenarios, {runs} copies each in one fleet (their own missions)')
    print(f"{'scenario':24s} {'vehicle-steps':>14s} {'steps/s':>10s}")
    for name in SCENARIOS_3D:
        sim = compile_scenario3d(load_scenario(find_scenario(name)))
        fleet = pack3d([sim] * runs)
        t0 = time.process_time()
        steps = int(simulate_fleet3d(fleet).planar.steps.sum())
        print(f'{name:24s} {steps:14d} {steps / (time.process_time() - t0):10.0f}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--runs', type=int, default=200)
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--scenario-runs', type=int, default=20)
    parser.add_argument('--phases', action='store_true',
                        help="also time each law the 3-D core calls (shares of one run)")
    args = parser.parse_args()
    print(f'load average {os.getloadavg()[0]:.2f}')
    bench_same_mission(args.runs, args.repeat, args.seed, args.phases)
    bench_scenarios(args.scenario_runs)


if __name__ == '__main__':
    main()
