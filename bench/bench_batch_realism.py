"""Batch-core speed with the realistic sonar against the ideal sonar, in the same run (issue 12).

    .venv/bin/python bench/bench_batch_realism.py [--runs 500] [--repeat 3] [--scenario appendix_a]

One fleet of ``--runs`` random fields (the batch's default field) of the scenario, run by the
batch core (``analysis.batch_core.simulate_fleet``, one core) with the ideal sonar (the
baseline), with each effect of remus_sonar.realism alone at its shipped defaults, and with all
four; run k draws with seed k. Prints each case's vehicle-steps/s and its ratio to the
baseline: the issue's goal is at least 0.5 with every effect on. Times are process CPU time,
best of ``--repeat`` rounds, interleaved so every case sees the same machine; packing is
excluded. Nothing asserts a time.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from pathlib import Path

from remus_mission.analysis.batch_core import simulate_fleet
from remus_mission.analysis.fields import FieldSpec, random_field, run_generator
from remus_mission.analysis.fleet import Fleet, pack
from remus_mission.obstacles import compile_obstacles
from remus_mission.runner import compile_scenario
from remus_mission.scenario import find_scenario, load_scenario
from remus_sonar.sonar import Sonar

sys.path.insert(0, str(Path(__file__).parent))
from bench_realism import best_cpu, cases, print_ratios  # noqa: E402  (the same cases and timing)



def fleet_of(name: str, sonar: dict[str, object], runs: int) -> Fleet:
    """``runs`` random fields of scenario ``name`` with the ``sonar`` overrides; run k seeded k."""
    s = load_scenario(find_scenario(name), {'sonar': sonar} if sonar else None)
    base = compile_scenario(s)
    sims = []
    for i in range(runs):
        specs = random_field(FieldSpec(), (s.start.north, s.start.east),
                             [(w.north, w.east) for w in s.waypoints], run_generator(1, i))
        sf = dataclasses.replace(s, obstacles=compile_obstacles(specs, s.obstacle_layout),
                                 obstacle_specs=specs, seed=i)
        sims.append(dataclasses.replace(base, scenario=sf, sonar=Sonar.from_params(
            s.sonar, sf.points, target_strength=sf.point_target_strength)))
    return pack(sims)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--runs', type=int, default=500)
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--scenario', default='appendix_a')
    args = parser.parse_args()
    fleets = {k: fleet_of(args.scenario, v, args.runs) for k, v in cases(args.scenario).items()}
    best, steps = best_cpu({k: (lambda f=f: int(simulate_fleet(f).steps.sum()))
                            for k, f in fleets.items()}, args.repeat)
    print(f'{args.scenario}, fleet of {args.runs} random fields ({FieldSpec().describe()}), '
          f'best of {args.repeat} (process CPU time), load average {os.getloadavg()[0]:.2f}')
    print_ratios(best, steps, 'v-steps')


if __name__ == '__main__':
    main()
