"""In-process speed with the realistic sonar against the ideal one, timed in the same run (issue 12).

    .venv/bin/python bench/bench_realism.py [--repeat 5] [--scenario appendix_a]

Runs the scenario with the ideal sonar (the baseline), with each of the four effects of
remus_sonar.realism alone at its shipped defaults (clutter at 2 returns per ping), and with all
four, and prints each one's steps/s and its ratio to the baseline. The issue's goal: every effect
on keeps at least half the ideal sonar's steps/s. Times are process CPU time, best of
``--repeat`` rounds, interleaved so every case sees the same machine. Nothing asserts a time.
"""
from __future__ import annotations

import argparse
import time
from typing import Callable

from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario

EFFECTS = ('occlusion', 'detection', 'measurement', 'clutter')


def cases(name: str) -> dict[str, dict[str, object]]:
    """Each case's sonar overrides: none (ideal), one effect on, every effect on."""
    out: dict[str, dict[str, object]] = {'ideal': {}}
    out.update({e: {e: {'enabled': True}} for e in EFFECTS})
    out['all four'] = {e: {'enabled': True} for e in EFFECTS}
    return out


def best_cpu(jobs: dict[str, Callable[[], int]], repeat: int) -> tuple[dict[str, float], dict[str, int]]:
    """Each job's best process CPU time of ``repeat`` interleaved rounds (every case sees the
    same machine) and the steps it returned."""
    best = {k: float('inf') for k in jobs}
    steps: dict[str, int] = {}
    for _ in range(repeat):
        for k, job in jobs.items():
            t0 = time.process_time()
            steps[k] = job()
            best[k] = min(best[k], time.process_time() - t0)
    return best, steps


def print_ratios(best: dict[str, float], steps: dict[str, int], unit: str = 'steps') -> None:
    """One line per case: its steps, steps per CPU second and the ratio to ``ideal``'s."""
    base = steps['ideal'] / best['ideal']
    print(f"{'sonar':12s} {unit:>9s} {unit + '/s':>11s} {'/ ideal':>8s}")
    for k in best:
        rate = steps[k] / best[k]
        print(f'{k:12s} {steps[k]:9d} {rate:11.0f} {rate / base:8.2f}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--scenario', default='appendix_a')
    args = parser.parse_args()
    sims = {k: compile_scenario(load_scenario(find_scenario(args.scenario), {'sonar': v} if v else None))
            for k, v in cases(args.scenario).items()}
    best, steps = best_cpu({k: (lambda sim=sim: len(run(sim).data)) for k, sim in sims.items()},
                           args.repeat)
    print(f'{args.scenario}, best of {args.repeat} (process CPU time)')
    print_ratios(best, steps)


if __name__ == '__main__':
    main()
