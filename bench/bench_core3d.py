"""In-process speed in 3-D against 2-D on the same mission, timed in the same run (issue 11).

    .venv/bin/python bench/bench_core3d.py [--repeat 5]

1. The Appendix A mission (both modes) and the figure eight, each run by the planar runner and
   by the 3-D runner as a ``vertical: true`` twin: the same waypoints and obstacles at the start
   depth, a flat seabed far below, the depth law holding the start depth, every 3-D piece on
   (3-D fan with its 4961 seabed beams, diving, surge, speed schedule, fins off as in the
   planar file). The twin's horizontal trajectory is the planar one to the bit (checked here and
   in tests/core/test_runner3d.py), so the two runners do the same mission step for step.
   The issue's goal: 3-D at least half the 2-D steps/s.
2. The four 3-D scenarios' own steps/s (different missions; for scale only).

Times are process CPU time, best of ``--repeat`` (interleaved, so both runners see the same
machine). Nothing asserts a time; it prints a table.
"""
from __future__ import annotations

import argparse
import os
import time
from typing import Callable

import numpy as np
import yaml

from remus_mission.runner import compile_scenario, run
from remus_mission.runner3d import compile_scenario3d, run3d
from remus_mission.scenario import Scenario, find_scenario, load_scenario, scenario_from_mapping

SCENARIOS_3D = ('seamount_crossing', 'mixed_height_field', 'terrain_following', 'depth_change')


def vertical_twin(name: str, mode: str, depth: float = 5.0) -> Scenario:
    """``name`` as a 3-D scenario at ``depth`` over a flat seabed 200 m down (see the docstring)."""
    data = yaml.safe_load(find_scenario(name).read_text())
    data['mode'] = mode
    return scenario_from_mapping(dict(
        data, vertical=True, start=dict(data['start'], depth=depth), seabed={'flat': 200.0},
        autopilot={**data.get('autopilot', {}), 'depth': {'enabled': True, 'depth': depth}},
        sonar={**data.get('sonar', {}), 'fan3d': {'enabled': True}}), f'{name} made vertical')


def interleaved(repeat: int, fns: dict[str, Callable[[], object]]) -> dict[str, float]:
    """Shortest process CPU time [s] of each function over ``repeat`` interleaved rounds."""
    best = {k: float('inf') for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.process_time()
            fn()
            best[k] = min(best[k], time.process_time() - t0)
    return best


def bench_same_mission(repeat: int) -> None:
    print('same mission, planar runner vs 3-D runner (vertical twin)')
    print(f"{'mission':24s} {'steps':>6s} {'2-D steps/s':>12s} {'3-D steps/s':>12s} {'3-D / 2-D':>10s}")
    for name, mode in (('appendix_a', 'corrected'), ('appendix_a', 'thesis'),
                       ('figure_eight', 'corrected')):
        sim2 = compile_scenario(load_scenario(find_scenario(name), {'mode': mode}))
        sim3 = compile_scenario3d(vertical_twin(name, mode))
        log2, log3 = run(sim2), run3d(sim3)
        assert np.array_equal(log3.data[:, :log2.data.shape[1]], log2.data), 'not the same mission'
        t = interleaved(repeat, {'2d': lambda: run(sim2), '3d': lambda: run3d(sim3)})
        steps = len(log2.data)
        r2, r3 = steps / t['2d'], steps / t['3d']
        print(f'{name + " " + mode:24s} {steps:6d} {r2:12.0f} {r3:12.0f} {r3 / r2:10.2f}')


def bench_scenarios(repeat: int) -> None:
    print('\nthe 3-D scenarios (their own missions)')
    print(f"{'scenario':24s} {'steps':>6s} {'steps/s':>10s}")
    for name in SCENARIOS_3D:
        sim = compile_scenario3d(load_scenario(find_scenario(name)))
        steps = len(run3d(sim).data)
        t = interleaved(max(1, repeat // 2), {'3d': lambda: run3d(sim)})
        print(f'{name:24s} {steps:6d} {steps / t["3d"]:10.0f}')


def load_average() -> str:
    """The host's 1, 5 and 15 minute load averages, for the table's header (a shared machine)."""
    return ', '.join(f'{x:.2f}' for x in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--repeat', type=int, default=5)
    args = parser.parse_args()
    print(f'load average at the start: {load_average()}')
    bench_same_mission(args.repeat)
    bench_scenarios(args.repeat)
    print(f'\nload average at the end: {load_average()}')


if __name__ == '__main__':
    main()
