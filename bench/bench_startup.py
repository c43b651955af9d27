"""Where the fixed cost of a ``remus-sim run`` goes: phase by phase, against a bare rclpy start.

Runs, in turn and ``--repeat`` times, a bare rclpy process (``rclpy.init``, one node, shutdown:
the baseline) and ``remus-sim run`` of: a tiny scenario (one 15 m leg, no obstacles, 63 steps)
with the recorder and without it; the Appendix A mission; a realtime run with a foreign sonar
driver in place of remus-sonar (``--no-sonar``, a plain rclpy LaserScan publisher on
/driver/scan); and ``remus-sim local`` of Appendix A. Every run is timed from the command to
its exit, and its phases are read from the timestamps in the run folder's logs: the launcher's
``launcher.log`` (each child started, signalled, exited), each node's ``up:`` line (with its
split into interpreter and imports, ``rclpy.init`` and building the node), the recorder joining
the lockstep, the dynamics' "all peers present; starting" (the first step), the mission's end,
the recorder's bag closed. Printed: the median of each phase over the repetitions, in seconds
and as a ratio to the baseline's median, and the issue's goals, met or not. ``--spawn
exec,fork`` runs every ``remus-sim run`` case once per way of starting the nodes in each
repetition, one after the other, and prints them side by side (before and after, in one
invocation). Usage::

    .venv/bin/python bench/bench_startup.py [--repeat 5] [--only tiny,appendix_a,...]
        [--spawn exec,fork] [--json FILE]

Not a test: nothing here asserts a time (docs/performance.md has the figures).
"""
from __future__ import annotations

import argparse
import json
import os
import importlib.util
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

BIN = Path(sys.executable).parent
SIM = str(BIN / 'remus-sim')
TINY = """name: tiny
description: Start-up benchmark, one 15 m leg north, no obstacles (63 steps, 3.9 s).
mode: corrected
start: {north: 0.0, east: 0.0, psi_deg: 0.0}
waypoints:
  - {north: 15.0, east: 0.0, watch_radius: 3.0}
dt: 0.0625
duration: 60.0
"""
BARE = ("import rclpy; rclpy.init(); n = rclpy.create_node('x'); n.destroy_node(); "
        "rclpy.shutdown()")
DRIVER = """
import math, sys
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import LaserScan
rclpy.init()
node = rclpy.create_node('foreign_sonar_driver')
pub = node.create_publisher(LaserScan, '/driver/scan', QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
def ping():
    scan = LaserScan()
    scan.header.frame_id = 'sonar'
    scan.header.stamp = node.get_clock().now().to_msg()
    scan.angle_min, scan.angle_increment, scan.angle_max = -1.0472, 0.017453, 1.0472
    scan.range_min, scan.range_max = 0.0, 110.0
    scan.ranges = [math.inf] * 121
    pub.publish(scan)
node.create_timer(0.25, ping)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
"""
GOALS = {  # the issue's goals [s], on a machine whose bare rclpy start took 0.57-0.66 s
    'command to first step (tiny, recorder)': 1.0,
    'mission end to command exit (tiny, recorder)': 0.3,
    'tiny end to end (recorder)': 1.5,
    'local appendix_a end to end': 0.5,
}
ISSUE_BARE = 0.615
"""The bare rclpy start on the issue's machine (middle of 0.57-0.66 s): a goal in seconds there
is this many bare starts, the ratio compared here."""
LINE = re.compile(r'^\[(\w+)\] \[(\d+\.\d+)\] \[([\w.]+)\]: (.*)$')


def env(domain: int) -> dict[str, str]:
    out = dict(os.environ)
    out['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    out['ROS_DOMAIN_ID'] = str(domain)
    out.pop('ROS_LOCALHOST_ONLY', None)
    return out


def timed(argv: list[str], domain: int, **kw: Any
          ) -> tuple[float, float, subprocess.CompletedProcess[str], float]:
    """Run ``argv``; (epoch at the command, epoch at its exit, the finished process, the CPU
    seconds, user + system, of it and every descendant it waited for: the load-independent
    cost, where the wall times above depend on what else the two cores run)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    proc = subprocess.run(argv, capture_output=True, text=True, env=env(domain), **kw)
    t1 = time.time()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return t0, t1, proc, cpu


def bytecode_cached() -> str:
    """Whether the suite's modules have bytecode: without it (an editable install under
    PYTHONDONTWRITEBYTECODE) every run compiles them from source (``scripts/bootstrap`` compiles
    them)."""
    names = ['remus_mission.runner', 'remus_mission.recording.recorder_node', 'remus_sonar.sonar',
             'remus_autopilot.autopilot', 'remus_dynamics.model', 'remus_msgs_py.contract']
    have = 0
    for name in names:
        spec = importlib.util.find_spec(name)
        if spec and spec.cached and Path(spec.cached).exists():
            have += 1
    return f'{have} of {len(names)} sampled suite modules have a bytecode cache'



def events(run_dir: Path) -> list[tuple[float, str, str]]:
    """Every log line of the run folder as (epoch, logger, message), in time order."""
    out = []
    for log in run_dir.glob('*.log'):
        for line in log.read_text(encoding='utf-8', errors='replace').splitlines():
            m = LINE.match(line)
            if m:
                out.append((float(m.group(2)), m.group(3), m.group(4)))
    return sorted(out)


def first(evs: list[tuple[float, str, str]], logger: str | None, text: str) -> float | None:
    for t, who, msg in evs:
        if (logger is None or who == logger) and text in msg:
            return t
    return None


NODE_LOGGERS = {'mission': 'remus_mission', 'autopilot': 'remus_autopilot', 'sonar': 'remus_sonar',
                'dynamics': 'remus_dynamics', 'recorder': 'remus_recorder'}
UP = re.compile(r'up: (?:([\d.]+) s to main \(interpreter, imports\), )?([\d.]+) s rclpy.init, '
                r'([\d.]+) s building the node')


def phases(t0: float, t1: float, run_dir: Path) -> dict[str, float]:
    """The run's phases [s] from its logs (those whose events are missing are left out)."""
    evs = events(run_dir)
    started = {m.group(1): t for t, who, msg in evs if who == 'launcher'
               for m in [re.match(r'started (\w+) ', msg)] if m}
    up: dict[str, float] = {}
    split: dict[str, tuple[float, ...]] = {}
    for name, logger in NODE_LOGGERS.items():
        t = first(evs, logger, 'up: ')
        if t is None:  # before the up: line, a node's first log line is the end of its __init__
            t = next((t for t, who, _ in evs if who == logger), None)
        if t is not None:
            up[name] = t
        for tt, who, msg in evs:
            m = UP.match(msg) if who == logger else None
            if m:
                split[name] = tuple(float(g) for g in m.groups() if g is not None)
    out: dict[str, float] = {}

    def span(name: str, a: float | None, b: float | None) -> None:
        if a is not None and b is not None:
            out[name] = b - a
    launch = first(evs, 'launcher', 'writing the params files')
    preloaded = first(evs, 'launcher', 'preloaded ')
    first_step = first(evs, 'remus_dynamics', 'all peers present; starting')
    end = first(evs, 'remus_mission', 'mission complete') or first(evs, 'remus_mission', 'mission aborted')
    read = first(evs, 'launcher', 'read mission.json')
    closed = first(evs, 'remus_recorder', 'wrote ')
    stopped = first(evs, 'launcher', 'every child stopped')
    span('command to launcher (CLI imports, claims, run folder)', t0, launch)
    span('launcher to last child started (params files, spawning)', launch, max(started.values(), default=None))
    span('  launcher: params files, importing the first node (fork)', launch, preloaded)
    span('  launcher: importing the others, spawning (fork)', preloaded, max(started.values(), default=None))
    span('last child started to last node up (imports, init, params)', max(started.values(), default=None),
         max(up.values(), default=None))
    span('last node up to first step (discovery, matching, recorder join)', max(up.values(), default=None), first_step)
    span('first step to mission end (simulation)', first_step, end)
    span('mission end to mission.json read', end, read)
    span('mission.json read to bag closed', read, closed)
    span('bag closed / read to every child stopped', closed or read, stopped)
    span('every child stopped to command exit (summary, exit)', stopped, t1)
    span('TOTAL command to exit', t0, t1)
    span('command to first step', t0, first_step)
    span('mission end to command exit', end, t1)
    joined = first(evs, 'remus_recorder', 'joined the lockstep')
    span('  recorder: up to joined', up.get('recorder'), joined)
    span('  dynamics: joined to first step', joined, first_step)
    for name in NODE_LOGGERS:
        span(f'  {name}: started to up', started.get(name), up.get(name))
        parts = split.get(name)
        if parts and len(parts) == 3:
            out[f'  {name}:   interpreter + imports'] = parts[0]
            out[f'  {name}:   rclpy.init'] = parts[1]
            out[f'  {name}:   building the node'] = parts[2]
    for t, who, msg in evs:
        m = re.match(r'(\w+) exited with code', msg) if who == 'launcher' else None
        if m and read is not None:
            out.setdefault(f'  {m.group(1)}: mission.json read to exit', t - read)
    return out


def run_case(case: str, work: Path, domain: int, k: int, spawn: str) -> tuple[dict[str, float], int]:
    """One run of ``case`` with ``--spawn spawn``: its phases and its step count (0 for none)."""
    run_dir = work / f'{case}-{spawn}-{k}'
    tiny = str(work / 'tiny.yaml')
    argv = {
        'tiny': [SIM, 'run', tiny, '--json'],
        'tiny_no_record': [SIM, 'run', tiny, '--json', '--no-record'],
        'appendix_a': [SIM, 'run', 'appendix_a', '--json'],
        'foreign_sonar': [SIM, 'run', tiny, '--json', '--mode', 'realtime', '--rate', '4', '--no-sonar',
                          '--param', 'autopilot:contacts_input:=scan',
                          '--remap', 'autopilot:/remus/sonar/scan:=/driver/scan'],
    }[case] + ['--run-dir', str(run_dir), '--domain-id', str(domain), '--spawn', spawn]
    driver = None
    if case == 'foreign_sonar':
        driver = subprocess.Popen([sys.executable, '-c', DRIVER], env=env(domain),
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.0)  # a driver that was there before the run, as on a vehicle
    try:
        t0, t1, proc, cpu = timed(argv, domain, timeout=300)
    finally:
        if driver is not None:
            driver.terminate()
            driver.wait()
    if proc.returncode != 0:
        raise SystemExit(f'{case}: exit code {proc.returncode}\n{proc.stderr[-2000:]}')
    mission = json.loads((run_dir / 'mission.json').read_text())
    return {**phases(t0, t1, run_dir), 'CPU s, every process (load-independent)': cpu}, int(
        mission['states'])


def goal_checks(medians: dict[str, dict[str, float]], steps: dict[str, int],
                b: float) -> list[tuple[str, str]]:
    """The issue's goals for one way of spawning: (goal, the measured value and met or not)."""
    out: list[tuple[str, str]] = []
    tiny = medians.get('tiny', {})
    checks: list[tuple[str, float | None, float]] = [
        ('command to first step (tiny, recorder)', tiny.get('command to first step'),
         GOALS['command to first step (tiny, recorder)'] / ISSUE_BARE),
        ('mission end to command exit (tiny, recorder)', tiny.get('mission end to command exit'),
         GOALS['mission end to command exit (tiny, recorder)'] / ISSUE_BARE),
        ('tiny end to end (recorder)', tiny.get('TOTAL command to exit'),
         GOALS['tiny end to end (recorder)'] / ISSUE_BARE)]
    for case in ('tiny_no_record', 'foreign_sonar'):
        if case in medians:
            checks.append((f'command to first step ({case})', medians[case].get('command to first step'),
                           GOALS['command to first step (tiny, recorder)'] / ISSUE_BARE))
    checks.append(('local appendix_a end to end', medians.get('local', {}).get('TOTAL command to exit'),
                   GOALS['local appendix_a end to end'] / ISSUE_BARE))
    for name, value, goal in checks:
        if value is not None:
            ratio, seconds = value / b, goal * ISSUE_BARE
            out.append((name, f'{value:6.3f} s (goal {seconds:.1f} s: '
                              f'{"met" if value <= seconds else "NOT met"}) = {ratio:5.2f} x bare '
                              f'(goal <= {goal:.2f} x: {"met" if ratio <= goal else "NOT met"})'))
    app = medians.get('appendix_a')
    if app and 'first step to mission end (simulation)' in app:
        n = steps['appendix_a']
        steady = n / app['first step to mission end (simulation)']
        e2e = n / app['TOTAL command to exit']
        out.append(('appendix_a end to end / steady rate', f'{e2e:6.0f} / {steady:.0f} steps/s = '
                    f'{e2e / steady:.2f} (goal >= 0.85): {"met" if e2e / steady >= 0.85 else "NOT met"}'))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--bare-repeat', type=int, default=3,
                        help='bare rclpy starts per repetition (default 3)')
    parser.add_argument('--only', default='tiny,tiny_no_record,appendix_a,foreign_sonar,local',
                        help='comma-separated cases')
    parser.add_argument('--spawn', default='fork',
                        help='comma-separated `remus-sim run --spawn` values, each run in every '
                             'repetition (default fork; exec,fork compares them)')
    parser.add_argument('--domain-id', type=int, default=150 + os.getpid() % 50)
    parser.add_argument('--json', type=Path, default=None, help='also write the medians here')
    parser.add_argument('--keep', type=Path, default=None, help='keep the run folders here')
    a = parser.parse_args()
    cases = [c for c in a.only.split(',') if c]
    spawns = [x for x in a.spawn.split(',') if x]
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix='bench-startup-'))
    work.mkdir(parents=True, exist_ok=True)
    (work / 'tiny.yaml').write_text(TINY, encoding='utf-8')
    bare: list[float] = []
    bare_cpu: list[float] = []
    keys = [(c, sp) for c in cases for sp in (['-'] if c == 'local' else spawns)]
    results: dict[tuple[str, str], list[dict[str, float]]] = {k: [] for k in keys}
    steps: dict[str, int] = {}
    for k in range(a.repeat):
        for _ in range(a.bare_repeat):  # the baseline is as noisy as the runs: several per round
            t0, t1, proc, cpu = timed([sys.executable, '-c', BARE], a.domain_id)
            assert proc.returncode == 0, proc.stderr
            bare.append(t1 - t0)
            bare_cpu.append(cpu)
        for case, spawn in keys:
            if case == 'local':
                t0, t1, proc, cpu = timed([SIM, 'local', 'appendix_a', '--json'], a.domain_id)
                assert proc.returncode == 0, proc.stderr
                results[case, spawn].append({'TOTAL command to exit': t1 - t0,
                                             'CPU s, every process (load-independent)': cpu})
                continue
            ph, n = run_case(case, work, a.domain_id, k, spawn)
            results[case, spawn].append(ph)
            steps[case] = n
        print(f'repetition {k + 1}/{a.repeat} done (bare rclpy {bare[-1]:.3f} s)', file=sys.stderr)
    b = statistics.median(bare)
    print(bytecode_cached())
    print(f'bare rclpy process (baseline): median {b:.3f} s of {len(bare)} '
          f'({", ".join(f"{x:.2f}" for x in bare)}); CPU {statistics.median(bare_cpu):.3f} s')
    medians: dict[str, dict[str, dict[str, float]]] = {sp: {} for sp in [*spawns, '-']}
    for case, spawn in keys:
        runs = results[case, spawn]
        names = list(dict.fromkeys(n for r in runs for n in r))
        medians[spawn][case] = {n: statistics.median([r[n] for r in runs if n in r]) for n in names}
    for case in cases:
        cols = ['-'] if case == 'local' else spawns
        print(f'\n{case}' + (f' ({steps[case]} steps)' if case in steps else '')
              + ('' if case == 'local' else f', --spawn {" / ".join(cols)}'))
        print(f'  {"phase":<68}' + ''.join(f' {"s":>7} {"x bare":>7}' for _ in cols))
        names = list(dict.fromkeys(n for sp in cols for n in medians[sp][case]))
        for n in names:
            row = ''
            for sp in cols:  # CPU against the bare start's CPU, every other row against its wall
                v = medians[sp][case].get(n)
                base = statistics.median(bare_cpu) if n.startswith('CPU') else b
                row += f' {v:7.3f} {v / base:7.2f}' if v is not None else f' {"-":>7} {"-":>7}'
            print(f'  {n:<68}{row}')
    print('\ngoals (the issue\'s seconds, and as ratios to the bare start at its 0.615 s):')
    for spawn in spawns:
        print(f'  --spawn {spawn}:')
        for name, text in goal_checks({**medians[spawn], **medians['-']}, steps, b):
            print(f'    {name:<48} {text}')
    if a.json:
        a.json.write_text(json.dumps({'bare': bare, 'bare_cpu': bare_cpu, 'medians': medians,
                                      'steps': steps}, indent=2))
    print(f'\nrun folders in {work}', file=sys.stderr)


if __name__ == '__main__':
    main()
