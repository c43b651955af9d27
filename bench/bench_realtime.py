"""Realtime health of the node suite: sonar-to-rudder latency and pacing at 1x, 5x and 20x (issue 13).

    .venv/bin/python bench/bench_realtime.py [--rates 1,5,20] [--scenario tests/ros/data/short_obstacle.yaml]

Each rate runs ``remus-sim run SCENARIO --mode realtime --rate R --no-record`` once and reads the
dynamics' ``realtime.json`` in the run folder (remus_dynamics.health): the answer latency (a
state's publication to the rudder command answering it: state -> sonar -> autopilot -> rudder),
the command age when applied (that plus the wait for the next tick), the pacing lateness, held
and late steps. The issue's goal: answer latency p99 under 5 ms at 1x. It reports the machine's
load average beside the figures. Nothing asserts a time.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--rates', default='1,5,20')
    parser.add_argument('--scenario', default=str(ROOT / 'tests' / 'ros' / 'data' / 'short_obstacle.yaml'))
    args = parser.parse_args()
    print(f'{Path(args.scenario).name}, realtime, load average {os.getloadavg()[0]:.2f} at start')
    print(f"{'rate':>5s} {'steps':>6s} {'answer latency p50/p99/max ms':>30s} {'command age p99 ms':>19s} "
          f"{'lateness p99 ms':>16s} {'held':>5s} {'late':>5s}")
    with tempfile.TemporaryDirectory() as tmp:
        for rate in (float(r) for r in args.rates.split(',')):
            run_dir = Path(tmp) / f'rate{rate:g}'
            proc = subprocess.run([str(BIN / 'remus-sim'), 'run', args.scenario, '--mode', 'realtime',
                                   '--rate', f'{rate:g}', '--no-record', '--json', '--run-dir', str(run_dir)],
                                  capture_output=True, text=True)
            if proc.returncode not in (0, 1):
                raise SystemExit(f'rate {rate:g}: remus-sim run failed: {proc.stderr}')
            h = json.loads((run_dir / 'realtime.json').read_text())
            lat = h['answer_latency_ms']
            print(f"{rate:5g} {h['steps']:6d} {lat['p50']:9.2f} / {lat['p99']:7.2f} / {lat['max']:7.2f}"
                  f"       {h['command_age_ms']['p99']:12.2f} {h['lateness_ms']['p99']:16.2f} "
                  f"{h['held_steps']:5d} {h['late_steps']:5d}")
    print(f'load average {os.getloadavg()[0]:.2f} at the end; goal: answer latency p99 < 5 ms at 1x')


if __name__ == '__main__':
    main()
