"""Monte Carlo throughput of the batch core, as ratios against the scalar runner timed in the same run.

    .venv/bin/python bench/bench_batch.py [--runs 2000] [--workers 2] [--full]

1. Baseline: the scalar in-process runner (``runner.run``) on the Appendix A mission, steps/s
   (best of three).
2. The batch core (``analysis.batch_core``) on one core: a fleet of ``--runs`` random fields of
   the Appendix A mission simulated in one call, vehicle-steps/s and runs/s (fleet packing
   excluded, it is timed apart).
3. ``remus-sim batch`` end to end (``analysis.batch.run_batch``: field generation, compiling,
   packing, the process pool) on ``--workers`` processes, runs/s and vehicle-steps/s.
4. ``--full``: the 10 000-run Monte Carlo of the Appendix A mission (about 69 million
   vehicle-steps), end to end on ``--workers`` processes; the goal is under three minutes on
   two cores.

Every line also gives the ratio to the scalar baseline. The machine's load average is printed
first, and the pool lines give the CPU seconds the workers used: on a shared machine the wall
time can be far above CPU time / workers. Nothing here asserts a time.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import resource
import time

from remus_mission.analysis.batch import make_plan, run_batch
from remus_mission.analysis.batch_core import simulate_fleet
from remus_mission.analysis.fields import FieldSpec, random_field, run_generator
from remus_mission.analysis.fleet import pack
from remus_mission.obstacles import compile_obstacles
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario
from remus_sonar.sonar import Sonar


def scalar_baseline(mode: str) -> float:
    """Steps/s of runner.run on the Appendix A mission (best of three)."""
    sim = compile_scenario(load_scenario(find_scenario('appendix_a'), {'mode': mode}))
    best = float('inf')
    steps = 0
    for _ in range(3):
        t0 = time.perf_counter()
        steps = len(run(sim).data)
        best = min(best, time.perf_counter() - t0)
    return steps / best


def fleet_of(mode: str, runs: int, seed: int):
    s = load_scenario(find_scenario('appendix_a'), {'mode': mode})
    base = compile_scenario(s)
    sims = []
    for i in range(runs):
        specs = random_field(FieldSpec(), (s.start.north, s.start.east),
                             [(w.north, w.east) for w in s.waypoints], run_generator(seed, i))
        sf = dataclasses.replace(s, obstacles=compile_obstacles(specs, s.obstacle_layout),
                                 obstacle_specs=specs)
        sims.append(dataclasses.replace(base, scenario=sf, sonar=Sonar.from_params(s.sonar, sf.points)))
    return pack(sims)


def _cpu() -> float:
    """CPU seconds used so far by this process and its finished children (the pool workers)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--runs', type=int, default=2000, help='fleet size for the one-core test')
    ap.add_argument('--workers', type=int, default=os.cpu_count() or 1)
    ap.add_argument('--mode', choices=('corrected', 'thesis'), default='corrected')
    ap.add_argument('--full', action='store_true', help='also time the 10 000-run Monte Carlo')
    args = ap.parse_args()

    print(f'machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; mode '
          f'{args.mode}; Appendix A mission, random fields {FieldSpec().describe()}')
    base = scalar_baseline(args.mode)
    print(f'{"scalar runner.run (baseline)":44s} {base:12,.0f} steps/s {base / 6914:8.2f} runs/s   1.0x')

    t0 = time.perf_counter()
    fleet = fleet_of(args.mode, args.runs, seed=1)
    t_pack = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = simulate_fleet(fleet)
    t_sim = time.perf_counter() - t0
    vsteps = int(res.steps.sum())
    rate = vsteps / t_sim
    print(f'{"batch core, 1 core, fleet of " + str(args.runs):44s} {rate:12,.0f} v-steps/s '
          f'{args.runs / t_sim:8.1f} runs/s {rate / base:5.1f}x  (packing {t_pack:.2f} s)')

    s = load_scenario(find_scenario('appendix_a'), {'mode': args.mode})
    total = args.runs
    plan = make_plan(s, [], FieldSpec(), runs=total, seed=2)
    t0, c0 = time.perf_counter(), _cpu()
    rows = run_batch(plan, workers=args.workers)
    el, cpu = time.perf_counter() - t0, _cpu() - c0
    vsteps = sum(r['steps'] for r in rows)
    print(f'{f"run_batch end to end, {args.workers} workers, {total} runs":44s} {vsteps / el:12,.0f} '
          f'v-steps/s {total / el:8.1f} runs/s {vsteps / el / base:5.1f}x  ({el:.1f} s wall, '
          f'{cpu:.1f} s CPU)')

    if args.full:
        plan = make_plan(s, [], FieldSpec(), runs=10_000, seed=3)
        t0, c0 = time.perf_counter(), _cpu()
        rows = run_batch(plan, workers=args.workers)
        el, cpu = time.perf_counter() - t0, _cpu() - c0
        vsteps = sum(r['steps'] for r in rows)
        print(f'{f"10 000-run Monte Carlo, {args.workers} workers":44s} {vsteps / el:12,.0f} '
              f'v-steps/s {10_000 / el:8.1f} runs/s {vsteps / el / base:5.1f}x')
        print(f'  {vsteps:,} vehicle-steps in {el:.1f} s wall, {cpu:.1f} s CPU (goal: under 180 s '
              f'on two cores); load average now {os.getloadavg()[0]:.2f}')


if __name__ == '__main__':
    main()
