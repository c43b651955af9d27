"""Long runs (issue 13): a lawnmower mission of many hours through the node suite, watched for growth.

    .venv/bin/python bench/bench_soak.py [--hours 10] [--realtime-hours 1] [--rate 20] [--short-hours 1]

It writes a lawnmower scenario (``--leg`` m legs ``--spacing`` m apart, enough of them for about
``--hours`` of simulated time at the 1.55 m/s it makes good, ``--obstacles`` small clusters beside the
track spread over the mission) and runs ``remus-sim run`` on it: once in lockstep (recorder on,
the default), once in realtime at ``--rate`` for ``--realtime-hours``, and once in lockstep for
``--short-hours`` (the short bag to compare the long one's readers against). While each runs, it
samples every process's resident memory (``VmRSS`` in ``/proc/PID/status``; the children's pids
from ``launcher.log``, plus the launcher itself) and the simulated time in ``progress.json``,
every ``--sample`` seconds. It prints, per run:

- each process's RSS at the start (the first sample after the first step), the middle and the
  end (the last sample while the mission runs), end / start and the run's peak;
- the step rate per tenth of the simulated time and the drift (last tenth / first tenth);
- the bag's size and bytes per step;

and then the peak RSS of ``remus-sim info BAG`` and ``remus-sim metrics BAG`` (``os.wait4``'s
``ru_maxrss`` of each command) on the long bag against the short one. The issue's goals: memory
flat within 10 % (end / start <= 1.10) and the readers bounded (long / short close to 1). It
reports the load average beside the figures; nothing asserts. With ``--keep DIR`` the run folders
stay, with each run's samples in ``DIR/NAME.samples.json``. Figures: docs/performance.md, "Soak".
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

BIN = Path(sys.executable).parent
SPEED = 1.55
"""[m/s] what a lawnmower of 500 m legs makes good, turns included (measured: 1.56), to size it."""
DT = 0.0625
_STARTED = re.compile(r'started (\S+) \(pid (\d+)')


def lawnmower(hours: float, leg: float, spacing: float, obstacles: int) -> dict[str, Any]:
    """A scenario of legs east and west, ``spacing`` m apart northwards, about ``hours`` long."""
    legs = max(2, round(hours * 3600.0 * SPEED / (leg + spacing)))
    wps: list[list[float]] = []
    for i in range(legs):
        north = i * spacing
        ends = (0.0, leg) if i % 2 == 0 else (leg, 0.0)
        if i > 0:
            wps.append([north, ends[0]])
        wps.append([north, ends[1]])
    every = max(1, legs // max(obstacles, 1))
    clusters = [{'name': f'cluster {k}', 'north': i * spacing + 1.5, 'east': leg / 2.0, 'width': 3, 'length': 3}
                for k, i in enumerate(range(every // 2, legs, every)) if k < obstacles]
    return {'name': f'soak_{hours:g}h', 'mode': 'corrected',
            'description': f'bench_soak: {legs} legs of {leg:g} m, {spacing:g} m apart',
            'start': {'north': 0.0, 'east': -20.0, 'psi_deg': 90.0},
            'waypoints': wps, 'obstacles': clusters, 'dt': DT,
            'duration': math.ceil(hours * 3600.0 * 1.3)}


def write_yaml(path: Path, scenario: dict[str, Any]) -> None:
    """JSON is YAML: no extra dependency."""
    path.write_text(json.dumps(scenario, indent=1) + '\n', encoding='utf-8')


def rss_kib(pid: int) -> int | None:
    """VmRSS of ``pid`` [KiB], None once it is gone."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    except (OSError, ValueError):
        return None
    return None


@dataclass
class Sample:
    wall: float
    t: float
    state: str
    rss: dict[str, int]


@dataclass
class Soak:
    """One run's samples and outcome."""

    label: str
    run_dir: Path
    samples: list[Sample] = field(default_factory=list)
    wall: float = 0.0
    code: int = 0
    summary: dict[str, Any] = field(default_factory=dict)


def children(run_dir: Path) -> dict[str, int]:
    """Node name -> pid, from the launcher's 'started NAME (pid N, ...)' lines."""
    try:
        text = (run_dir / 'launcher.log').read_text()
    except OSError:
        return {}
    return {m.group(1): int(m.group(2)) for m in _STARTED.finditer(text)}


def progress(run_dir: Path) -> tuple[float, str] | None:
    try:
        p = json.loads((run_dir / 'progress.json').read_text())
    except (OSError, ValueError):
        return None
    return float(p['t']), str(p['state'])


def run_soak(label: str, yaml: Path, run_dir: Path, extra: list[str], period: float) -> Soak:
    """``remus-sim run`` with sampling until it exits."""
    soak = Soak(label, run_dir)
    out = open(run_dir.parent / f'{run_dir.name}.out', 'w')
    cmd = [str(BIN / 'remus-sim'), 'run', str(yaml), '--json', '--run-dir', str(run_dir), *extra]
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
    while proc.poll() is None:
        time.sleep(period)
        pids = {'launcher': proc.pid, **children(run_dir)}
        got = progress(run_dir)
        rss = {name: kib for name, pid in pids.items() if (kib := rss_kib(pid)) is not None}
        if got is not None:
            soak.samples.append(Sample(time.monotonic() - t0, got[0], got[1], rss))
    soak.wall = time.monotonic() - t0
    soak.code = proc.returncode
    (run_dir.parent / f'{run_dir.name}.samples.json').write_text(
        json.dumps([vars(s) for s in soak.samples]), encoding='utf-8')
    out.close()
    text = (run_dir.parent / f'{run_dir.name}.out').read_text()
    try:
        soak.summary = json.loads(text[text.index('{'):text.rindex('}') + 1])
    except ValueError:
        print(f'{label}: no JSON summary (exit {proc.returncode}):\n{text[-2000:]}')
    return soak


def running(soak: Soak) -> list[Sample]:
    """Samples after the first step and before the mission ended, while every process the
    first of them saw was alive."""
    live = [s for s in soak.samples if s.t > 0.0 and s.state == 'running']
    names = set(live[0].rss) if live else set()
    return [s for s in live if names <= set(s.rss)]


def report_memory(soak: Soak) -> None:
    live = running(soak)
    if len(live) < 3:
        print(f'  too few samples while running ({len(live)})')
        return
    start, end = live[0], live[-1]
    middle = min(live, key=lambda s: abs(s.t - (start.t + end.t) / 2.0))
    names = [n for n in start.rss if n in end.rss]
    print(f"  RSS [MiB] at t = {start.t:.0f} s / {middle.t:.0f} s / {end.t:.0f} s of simulated time")
    print(f"  {'process':>10s} {'start':>8s} {'middle':>8s} {'end':>8s} {'end/start':>10s} {'peak':>8s}")
    for n in names:
        peak = max(s.rss.get(n, 0) for s in soak.samples)
        print(f'  {n:>10s} {start.rss[n] / 1024:8.1f} {middle.rss.get(n, 0) / 1024:8.1f} '
              f'{end.rss[n] / 1024:8.1f} {end.rss[n] / start.rss[n]:10.3f} {peak / 1024:8.1f}')


def report_rate(soak: Soak) -> None:
    """Steps per wall second in each tenth of the simulated time (interpolated between samples)."""
    live = running(soak)
    if len(live) < 3:
        return
    t_a, t_b = live[0].t, live[-1].t

    def wall_at(t: float) -> float:
        for a, b in zip(live, live[1:]):
            if a.t <= t <= b.t:
                return a.wall + (b.wall - a.wall) * ((t - a.t) / (b.t - a.t) if b.t > a.t else 0.0)
        return live[-1].wall

    edges = [t_a + (t_b - t_a) * k / 10.0 for k in range(11)]
    rates = [(b - a) / DT / (wall_at(b) - wall_at(a)) for a, b in zip(edges, edges[1:])]
    print('  steps/s per tenth: ' + ' '.join(f'{r:.0f}' for r in rates))
    print(f'  drift (last tenth / first tenth): {rates[-1] / rates[0]:.3f}; '
          f'mean {(t_b - t_a) / DT / (live[-1].wall - live[0].wall):.0f} steps/s')


def report(soak: Soak) -> None:
    s = soak.summary
    end_t = s.get('duration') or (soak.samples[-1].t if soak.samples else 0.0)
    steps = int(round(end_t / DT)) + 1
    print(f"\n{soak.label}: exit {soak.code}, {'completed' if s.get('completed') else 'NOT completed'}, "
          f'{end_t:.0f} s simulated ({end_t / 3600:.2f} h, {steps} steps) in {soak.wall:.0f} s wall, '
          f'{len(soak.samples)} samples')
    report_memory(soak)
    report_rate(soak)
    bag = soak.run_dir / 'run.mcap'
    if bag.exists():
        size = bag.stat().st_size
        print(f'  bag {size / 2**20:.1f} MiB, {size / steps:.0f} bytes/step')
    csv = soak.run_dir / 'trajectory.csv'
    if csv.exists():
        print(f'  trajectory.csv {csv.stat().st_size / 2**20:.1f} MiB')


def peak_rss(cmd: list[str]) -> tuple[int, float, int]:
    """(exit code, wall [s], peak RSS [KiB]) of one command, from ``os.wait4``."""
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, time.monotonic() - t0, usage.ru_maxrss


def report_readers(long_bag: Path, short_bag: Path) -> None:
    print(f'\nreaders: peak RSS [MiB] on the long bag ({long_bag.stat().st_size / 2**20:.0f} MiB) '
          f'against the short one ({short_bag.stat().st_size / 2**20:.0f} MiB)')
    for sub in (['info'], ['info', '--no-verify'], ['metrics']):
        results = [peak_rss([str(BIN / 'remus-sim'), *sub, str(bag)]) for bag in (long_bag, short_bag)]
        (c_l, w_l, m_l), (c_s, w_s, m_s) = results
        print(f"  {' '.join(sub):>16s}: long {m_l / 1024:7.1f} ({w_l:5.1f} s, exit {c_l}), "
              f'short {m_s / 1024:7.1f} ({w_s:5.1f} s, exit {c_s}), long/short {m_l / m_s:.2f}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--hours', type=float, default=10.0, help='lockstep mission [h] (0: skip)')
    parser.add_argument('--realtime-hours', type=float, default=1.0, help='realtime mission [h] (0: skip)')
    parser.add_argument('--rate', type=float, default=20.0, help='realtime rate factor')
    parser.add_argument('--short-hours', type=float, default=1.0,
                        help='lockstep mission whose bag the readers compare against [h]')
    parser.add_argument('--leg', type=float, default=500.0)
    parser.add_argument('--spacing', type=float, default=50.0)
    parser.add_argument('--obstacles', type=int, default=5)
    parser.add_argument('--sample', type=float, default=2.0, help='seconds between samples')
    parser.add_argument('--keep', type=Path, help='keep the run folders here (default: a temporary folder)')
    args = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    root = args.keep or Path(tempfile.mkdtemp(prefix='soak_'))
    root.mkdir(parents=True, exist_ok=True)
    print(f'bench_soak: load average {os.getloadavg()[0]:.2f} at start, run folders in {root}')
    plan = [('lockstep', args.hours, []), ('realtime', args.realtime_hours, ['--mode', 'realtime', '--rate', f'{args.rate:g}']),
            ('short', args.short_hours, [])]
    soaks: dict[str, Soak] = {}
    try:
        for label, hours, extra in plan:
            if hours <= 0.0:
                continue
            yaml = root / f'{label}.yaml'
            write_yaml(yaml, lawnmower(hours, args.leg, args.spacing, args.obstacles))
            run_dir = root / label
            if run_dir.exists():
                shutil.rmtree(run_dir)
            name = f'{label} {hours:g} h' + (f' at {args.rate:g}x' if label == 'realtime' else '')
            soaks[label] = run_soak(name, yaml, run_dir, extra, args.sample)
            report(soaks[label])
            print(f'  load average {os.getloadavg()[0]:.2f}', flush=True)
        bags = {k: s.run_dir / 'run.mcap' for k, s in soaks.items() if (s.run_dir / 'run.mcap').exists()}
        if 'lockstep' in bags and ('short' in bags or 'realtime' in bags):
            report_readers(bags['lockstep'], bags.get('short', bags.get('realtime')))
    finally:
        if args.keep is None:
            shutil.rmtree(root, ignore_errors=True)
    print(f'\nload average {os.getloadavg()[0]:.2f} at the end; goals: end/start <= 1.10 per process, '
          'readers long/short close to 1')


if __name__ == '__main__':
    main()
