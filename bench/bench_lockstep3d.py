"""Lockstep node suite with the recorder in 3-D against 2-D on the same mission, one run (issue 11).

    .venv/bin/python bench/bench_lockstep3d.py [--repeat 3] [--mission appendix_a] [--mode corrected]

The 2-D side is the planar mission (default the Appendix A mission, corrected mode); the 3-D
side is its ``vertical: true`` twin (``bench_core3d.vertical_twin``): the same waypoints and
obstacles at the start depth, a flat seabed 200 m down (out of the sonar's reach), the depth law
holding 5 m, every 3-D piece on. Its horizontal trajectory is the planar one to the bit (checked
here in-process before timing), so both suites run the same mission step for step, and the
3-D side pays for what 3-D adds to a step: the 13-value state, the 3-D ping and its 40-byte
points, the stern-plane and speed answers the dynamics waits for, the 3-D autopilot step, the
diving and surge models, and the recorder taking two more topics. We chose this pairing over
seamount_crossing because that scenario has no planar counterpart: its cost is the gridded
seabed, a different mission.

Each suite is ``remus-sim run``'s (``bench_lockstep.run_suite``: the launcher's API, the real
recorder writing an MCAP bag, lockstep, pinned as ``remus-sim run`` pins), on a ROS domain locked
for this benchmark. steps/s = states / the dynamics' stepping time (first step to stop, from
its log); the steady part is 10-90 % of the mission. ``--repeat N`` interleaves 2-D and 3-D N
times and prints every pair; the ratio is of the fastest of each (load only slows a run) and the
median of the pairs. On a shared machine the wall rates swing with the load, so it also prints
states per CPU second of the whole run (every process), a per-step cost ratio the load moves
less; it includes each process's start-up (imports, discovery), alike on both sides, which pulls
that ratio towards 1. The issue's goal: 3-D at least 0.8 of the 2-D rate. Nothing asserts a time.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from bench_core3d import vertical_twin
from bench_lockstep import run_suite
from remus_mission.launch.cpu import pin_nodes
from remus_mission.launch.domain import acquire_domain
from remus_mission.launch.orchestrate import run_clock_period
from remus_mission.runner import compile_scenario, run
from remus_mission.runner3d import compile_scenario3d, run3d
from remus_mission.scenario import find_scenario, load_scenario, resolved_mapping


def write_pair(mission: str, mode: str, folder: Path) -> tuple[Path, Path]:
    """The planar mission and its vertical twin as scenario files in ``folder``, after checking
    in-process that the twin's horizontal trajectory is the planar one to the bit."""
    planar = load_scenario(find_scenario(mission), {'mode': mode})
    twin = vertical_twin(mission, mode)
    log2, log3 = run(compile_scenario(planar)), run3d(compile_scenario3d(twin))
    if not np.array_equal(log3.data[:, :log2.data.shape[1]], log2.data):
        raise SystemExit(f'{mission} {mode}: the vertical twin does not fly the planar mission')
    paths = []
    for name, s in ((f'{mission}_2d', planar), (f'{mission}_3d', twin)):
        data = dict(resolved_mapping(s), name=name)
        path = folder / f'{name}.yaml'
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        paths.append(path)
    return paths[0], paths[1]


def timed_suite(path: Path, domain: int, cpus: list[int] | None,
                clock_period: float) -> dict[str, float]:
    """``run_suite`` of ``path`` with the recorder, plus ``cpu_steps_per_s``: states per CPU
    second of every process of the run (the launcher here and its reaped children: nodes and
    recorder), which other load on the machine changes far less than the wall rate."""
    before = os.times()
    result = run_suite(str(path), domain, cpus, True, 'real', clock_period)
    after = os.times()
    cpu = sum(getattr(after, k) - getattr(before, k)
              for k in ('user', 'system', 'children_user', 'children_system'))
    return dict(result, cpu=cpu, cpu_steps_per_s=result['steps'] / cpu)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--repeat', type=int, default=3, help='interleaved 2-D / 3-D pairs (default 3)')
    ap.add_argument('--mission', default='appendix_a', help='planar built-in scenario (default appendix_a)')
    ap.add_argument('--mode', choices=('corrected', 'thesis'), default='corrected')
    a = ap.parse_args()
    pinning = pin_nodes(None, pin=True, lockstep=True)  # as remus-sim run; held to the end
    cpus = list(pinning.cpus) if pinning.cpus else None
    lock = acquire_domain()
    print(f'ROS domain {lock.domain_id}, nodes pinned to CPU {cpus}'
          + (' (another run holds it too)' if pinning.shared else ''), file=sys.stderr)
    clock_period = run_clock_period('lockstep', None)
    load_before = os.getloadavg()
    runs: dict[str, list[dict[str, float]]] = {'2d': [], '3d': []}
    try:
        with tempfile.TemporaryDirectory() as tmp:
            files = dict(zip(('2d', '3d'), write_pair(a.mission, a.mode, Path(tmp))))
            for _ in range(max(1, a.repeat)):
                for side, path in files.items():
                    runs[side].append(timed_suite(path, lock.domain_id, cpus, clock_period))
    finally:
        lock.release()
    load_after = os.getloadavg()
    best = {side: max(r['steps_per_s'] for r in rs) for side, rs in runs.items()}
    steady = {side: max(r['steady_steps_per_s'] for r in rs) for side, rs in runs.items()}
    pairs = [d3['steps_per_s'] / d2['steps_per_s'] for d2, d3 in zip(runs['2d'], runs['3d'])]
    cpu = {side: max(r['cpu_steps_per_s'] for r in rs) for side, rs in runs.items()}
    cpu_pairs = [d3['cpu_steps_per_s'] / d2['cpu_steps_per_s']
                 for d2, d3 in zip(runs['2d'], runs['3d'])]
    steps = runs['2d'][0]['steps']
    print(f'lockstep suite with the recorder, {a.mission} {a.mode} ({steps} states) vs its '
          f'vertical twin; load average {load_before[0]:.2f} before, {load_after[0]:.2f} after')
    for side in ('2d', '3d'):
        print(f"{side.upper()}: steps/s " + ' '.join(f"{r['steps_per_s']:.0f}" for r in runs[side])
              + f"; fastest {best[side]:.0f}, steady part fastest {steady[side]:.0f}")
    print('3-D / 2-D of each back-to-back pair: ' + ' '.join(f'{p:.2f}' for p in pairs)
          + f' (median {statistics.median(pairs):.2f})')
    for side in ('2d', '3d'):
        print(f"{side.upper()}: states per CPU second of the whole run " + ' '.join(
            f"{r['cpu_steps_per_s']:.0f}" for r in runs[side]) + f"; fastest {cpu[side]:.0f}")
    print('3-D / 2-D per CPU second, each pair: ' + ' '.join(f'{p:.2f}' for p in cpu_pairs)
          + f" (median {statistics.median(cpu_pairs):.2f}); fastest {cpu['3d'] / cpu['2d']:.3f}")
    ratio = best['3d'] / best['2d']
    print(f"3-D / 2-D fastest: {ratio:.3f}, steady part {steady['3d'] / steady['2d']:.3f} "
          '(goal >= 0.8)')
    print(json.dumps({'mission': a.mission, 'mode': a.mode, 'steps': steps, 'runs': runs,
                      'ratio': ratio, 'steady_ratio': steady['3d'] / steady['2d'],
                      'pair_median': statistics.median(pairs), 'cpu_ratio': cpu['3d'] / cpu['2d'],
                      'cpu_pair_median': statistics.median(cpu_pairs), 'cpus': cpus,
                      'load_before': load_before, 'load_after': load_after}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
