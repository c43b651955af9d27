"""Lockstep speed of the node suite against a bare ring of processes, measured in one run.

1. **suite**: ``remus-sim run`` of a scenario (default: the Appendix A mission) in lockstep;
   steps/s = states / the dynamics node's stepping time (from its log: first step to stop), and
   the real-time factor = simulated time / that wall time.
2. **bare ring**: the same processes' message pattern with no computing: a ``dynamics`` stand-in
   publishes /clock, the NED state, the Odometry and the pose; a ``sonar`` answers each state
   with a PointCloud2 and a LaserScan; an ``autopilot`` answers state + contacts with the debug
   vector and a JointState rudder; a ``mission`` acks each state; the dynamics waits for rudder
   and ack, then sends the next state. Same topics, types, QoS, executor and use_sim_time as
   the suite; payloads are fixed messages of the suite's sizes.

Prints both rates and the ratio suite / ring (goal >= 0.9) and the suite's real-time factor
(goal >= 50x at dt = 0.0625 s), over the whole run and over its steady part (10-90 % of the
steps: for the suite between the progress samples the mission wrote there, for the ring
between its own marks), which leaves out the first seconds after discovery, when every process
of the suite is still taking graph updates and runs slower. Usage::

    /work/venv/bin/python bench/bench_lockstep.py [--scenario appendix_a] [--steps N] [--cpu N | --no-pin]
                                                 [--record [--recorder real|standin]] [--repeat N]
                                                 [--clock-period S] [--compute laws|lookup|both]

``--record`` adds the recorder ``remus-sim run`` starts (an MCAP bag, a lagging lockstep
participant that acks once it holds every message of the step; the dynamics, and the ring's,
run at most 32 steps ahead of it) to both the suite and the ring; ``--recorder standin`` uses
this file's raw subscriber acking on the state instead. Both sides are pinned as ``remus-sim
run`` pins a lockstep run: every process on one CPU (the least busy one no other run holds, or
``--cpu N``) and the recorder on the other CPUs; ``--no-pin`` pins nothing. Both sides publish and take the per-step messages as
hand-encoded CDR (:mod:`remus_msgs_py.cdr`), so the ring stays a fair baseline. ``--repeat N``
keeps the fastest of N alternating runs of each side (the machine may be shared).
``--clock-period S`` sets the simulated time between /clock messages on both sides (default:
``remus-sim run``'s lockstep default, :data:`remus_mission.launch.orchestrate.CLOCK_PERIOD`).
``--compute lookup`` runs the suite with the thesis's laws looked up in tables of the
in-process run instead of computed (``bench/lookup/sitecustomize.py``): the same messages and
bookkeeping, none of the laws' arithmetic. ``--compute both`` runs a suite of each kind in every
repetition and prints what the laws cost (laws / lookup) apart from the rest (lookup / ring).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROLES = ('dynamics', 'sonar', 'autopilot', 'mission', 'recorder')
RECORDER_LAG = 32  # as remus-sim run's (remus_mission.launch.recorder_spec.RECORDER_LAG)


# -- the bare ring (each role runs as its own process: bench_lockstep.py --role NAME) ----------

def ring_role(role: str, steps: int, out: str, skip: bool = True, clock_interval: float = 0.0) -> int:
    import numpy as np
    from rclpy.node import Node

    from remus_msgs_py import contract as c
    from remus_msgs_py.ros.convert import (ack_cdr, ack_from_cdr, clock_cdr, contacts_from_cdr, debug_cdr,
                                       debug_from_cdr, laserscan_cdr, odometry_cdr, pointcloud_cdr,
                                       pose_cdr, rudder_cdr, rudder_from_cdr, state_from_ned_cdr,
                                       state_ned_cdr)
    from remus_msgs_py.lockstep import clock_due
    from remus_msgs_py.ros.nodes import NodeExit, spin_node
    from remus_msgs_py.ros.qos import topic_profile
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState, LaserScan, PointCloud2
    from std_msgs.msg import Float64MultiArray, Header

    x = (1.0, 2.0, 0.5, 0.01, 0.001)
    rng = np.array([30.0, 31.0, 32.0])
    brg = np.array([0.1, 0.12, 0.14])

    class Ring(Node):
        def __init__(self) -> None:
            super().__init__(f'ring_{role}', parameter_overrides=[])
            self.k = 0
            if role == 'dynamics':
                self.clock = self.create_publisher(Clock, c.CLOCK.name, topic_profile(c.CLOCK))
                self.ned = self.create_publisher(Float64MultiArray, c.STATE_NED.name, topic_profile(c.STATE_NED))
                self.odom = self.create_publisher(Odometry, c.STATE.name, topic_profile(c.STATE))
                self.pose = self.create_publisher(PoseStamped, c.POSE.name, topic_profile(c.POSE))
                self.create_subscription(JointState, c.RUDDER.name, self.on_rudder, topic_profile(c.RUDDER),
                                         raw=True)
                self.create_subscription(Header, c.ACK.name, self.on_ack, topic_profile(c.ACK), raw=True)
                self.pending = 0
                self.done = False
                self.marks: list[tuple[int, float]] = []
                self.recorder_ns = -1  # newest state the (lagging) recorder acknowledged
                self.started = False
                self.t0 = 0.0
                self.last_send = 0.0
            elif role == 'sonar':
                self.points = self.create_publisher(PointCloud2, c.POINTS.name, topic_profile(c.POINTS))
                self.scan = self.create_publisher(LaserScan, c.SCAN.name, topic_profile(c.SCAN))
                self.create_subscription(Float64MultiArray, c.STATE_NED.name, self.on_state, topic_profile(c.STATE_NED),
                                         raw=True)
            elif role == 'autopilot':
                self.rudder = self.create_publisher(JointState, c.RUDDER.name, topic_profile(c.RUDDER))
                self.debug = self.create_publisher(Float64MultiArray, c.DEBUG.name, topic_profile(c.DEBUG))
                self.create_subscription(Float64MultiArray, c.STATE_NED.name, self.on_state, topic_profile(c.STATE_NED),
                                         raw=True)
                self.create_subscription(PointCloud2, c.POINTS.name, self.on_points, topic_profile(c.POINTS),
                                         raw=True)
                self.state_t = None
                self.points_ns = -1
            elif role == 'mission':
                self.ackp = self.create_publisher(Header, c.ACK.name, topic_profile(c.ACK))
                self.create_subscription(Float64MultiArray, c.STATE_NED.name, self.on_state, topic_profile(c.STATE_NED),
                                         raw=True)
                # as remus-mission with its own autopilot: the rudder comes with the debug vector
                self.create_subscription(Float64MultiArray, c.DEBUG.name, debug_from_cdr, topic_profile(c.DEBUG),
                                         raw=True)
            else:  # recorder stand-in: every contract topic as raw CDR, ack on the NED state
                import importlib
                self.ackp = self.create_publisher(Header, c.ACK.name, topic_profile(c.ACK))
                for topic in c.TOPICS:
                    pkg, _, name = topic.type.split('/')
                    cls = getattr(importlib.import_module(f'{pkg}.msg'), name)
                    if topic.name == c.STATE_NED.name:
                        self.create_subscription(cls, topic.name, self.on_raw_state, topic_profile(topic), raw=True)
                    else:
                        self.create_subscription(cls, topic.name, lambda m: None, topic_profile(topic), raw=True)

        # dynamics
        def send(self) -> None:
            t = self.k * 0.0625
            ns = c.stamp_ns(t)
            if clock_due(t, clock_interval):  # as the suite's clock_period
                self.clock.publish(clock_cdr(ns))
            self.ned.publish(state_ned_cdr(t, x))
            if not skip or self.odom.get_subscription_count():  # as the suite's skip_unsubscribed
                self.odom.publish(odometry_cdr(ns, x, 1.5))
            if not skip or self.pose.get_subscription_count():
                self.pose.publish(pose_cdr(ns, x))
            self.pending = 2  # the rudder and the mission's ack; a recorder lags (below)
            self.last_send = time.monotonic()

        def on_rudder(self, data: bytes) -> None:
            self.on_answer(rudder_from_cdr(data)[0])

        def on_ack(self, data: bytes) -> None:
            ns, name = ack_from_cdr(data)
            if name == 'recorder':  # a lagging participant, as the suite's dynamics treats it
                self.recorder_ns = max(self.recorder_ns, ns)
                self.on_answer(None)
            else:
                self.on_answer(ns)

        def on_answer(self, ns: int | None) -> None:
            if self.done:
                return
            if ns is not None:
                if ns != c.stamp_ns(self.k * 0.0625) or self.pending == 0:
                    return
                self.pending -= 1
            oldest = self.k - RECORDER_LAG
            if not skip and oldest >= 0 and self.recorder_ns < c.stamp_ns(oldest * 0.0625):
                return  # the recorder is more than the lag behind: its next ack comes back here
            if self.pending == 0:
                self.k += 1
                if self.k in (steps // 10, steps - steps // 10):  # the steady part, as the suite's
                    self.marks.append((self.k, time.monotonic()))
                if self.k >= steps:
                    wall = time.monotonic() - self.t0
                    (k0, w0), (k1, w1) = self.marks
                    Path(out).write_text(json.dumps({'steps': self.k, 'wall': wall,
                                                     'steady': (k1 - k0) / (w1 - w0)}))
                    self.done = True  # poll ends the process (an exit from a callback logs FATAL)
                    return
                self.send()

        # sonar / autopilot / mission
        def on_state(self, data: bytes) -> None:
            t = state_from_ned_cdr(data)[0]
            ns = c.stamp_ns(t)
            if role == 'sonar':  # the suite's encoders, fixed contacts
                self.points.publish(pointcloud_cdr(ns, rng, brg))
                if not skip or self.scan.get_subscription_count():
                    self.scan.publish(laserscan_cdr(ns, rng, brg, max_range=110.0, half_fov=math.radians(60)))
            elif role == 'autopilot':
                self.state_t = t
                self.try_answer()
            else:
                if self.get_publisher_count_ok():
                    self.ackp.publish(ack_cdr(ns, 'mission'))

        def on_raw_state(self, data: bytes) -> None:
            import struct
            t = struct.unpack_from('<d', data, len(data) - 48)[0]  # data[0] of [t, n, e, psi, v, r]
            self.ackp.publish(ack_cdr(c.stamp_ns(t), 'recorder'))

        def get_publisher_count_ok(self) -> bool:
            return True

        def on_points(self, data: bytes) -> None:
            self.points_ns = contacts_from_cdr(data)[0]
            self.try_answer()

        def try_answer(self) -> None:
            if self.state_t is None or c.stamp_ns(self.state_t) != self.points_ns:
                return
            t = self.state_t
            self.debug.publish(debug_cdr((t, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 30.0)))
            self.rudder.publish(rudder_cdr(c.stamp_ns(t), 0.0))
            self.state_t = None

        def poll_timeout(self) -> float:
            return 0.1

        def poll(self) -> None:
            if role != 'dynamics':
                return
            if self.done:
                raise NodeExit(0, f'ring: {self.k} steps')
            now = time.monotonic()
            if not self.started:
                if (self.ned.get_subscription_count() >= (3 if skip else 4) and self.count_publishers(c.RUDDER.name) >= 1
                        and self.count_publishers(c.ACK.name) >= (1 if skip else 2)):
                    time.sleep(1.0)
                    self.started = True
                    self.t0 = time.monotonic()
                    self.send()
            elif now - self.last_send > 0.5:
                self.send()  # resend, as the suite does

    return spin_node(Ring, [sys.argv[0], '--ros-args', '-p', 'use_sim_time:=' +
                            ('false' if role == 'dynamics' else 'true')])


# -- the driver ---------------------------------------------------------------------------------

def env_for(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    return env


def real_recorder(scenario: str, run_dir: Path) -> list:
    """The ProcessSpec ``remus-sim run`` adds for its recorder (bag in ``run_dir``)."""
    import shutil

    from remus_mission.cli import run as run_cli
    from remus_mission.scenario import find_scenario
    parser = argparse.ArgumentParser()
    run_cli.add_arguments(parser)
    args = parser.parse_args([scenario])
    shutil.copyfile(find_scenario(scenario), run_dir / 'scenario.yaml')  # the launcher writes it too
    return run_cli.recorder_processes(args, run_dir, run_cli.scenario_from_args(args))


def run_ring(steps: int, domain: int, cpus: list[int] | None, record: bool = False,
             recorder: str = 'standin', scenario: str = 'appendix_a', clock_interval: float = 0.0
             ) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'ring.json')
        procs = []
        pre = (lambda: os.sched_setaffinity(0, set(cpus))) if cpus else None
        apart = sorted(os.sched_getaffinity(0) - set(cpus or ())) or cpus  # as the launcher's cpus_for
        pre_apart = (lambda: os.sched_setaffinity(0, set(apart))) if cpus else None
        if record and recorder == 'real':
            for spec in real_recorder(scenario, Path(tmp)):
                procs.append(subprocess.Popen(list(spec.argv), env=env_for(domain), start_new_session=True,
                                              preexec_fn=pre_apart, stdout=subprocess.DEVNULL,
                                              stderr=subprocess.DEVNULL))
        for role in (('recorder',) if record and recorder != 'real' else ()) + (
                'mission', 'autopilot', 'sonar', 'dynamics'):
            procs.append(subprocess.Popen([sys.executable, __file__, '--role', role, '--steps', str(steps),
                                           '--out', out, '--clock-interval', str(clock_interval),
                                           *(['--record'] if record else [])],
                                          env=env_for(domain), start_new_session=True,
                                          preexec_fn=pre))
        try:
            procs[-1].wait(timeout=600)
        finally:
            for p in procs:
                if p.poll() is None:
                    p.send_signal(2)
            for p in procs:
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        data = json.loads(Path(out).read_text())
    return {'steps': data['steps'], 'wall': data['wall'], 'steps_per_s': data['steps'] / data['wall'],
            'steady_steps_per_s': data['steady']}


_STAMP = re.compile(r'\[(\d+\.\d+)\] \[remus_dynamics\]: (.*)')


def stepping(run_dir: Path) -> tuple[int, float]:
    """(states, stepping wall [s]) of a run, from mission.json and the dynamics' log lines."""
    start = stop = None
    for line in (run_dir / 'dynamics.log').read_text().splitlines():
        m = _STAMP.search(line)
        if not m:
            continue
        if 'starting' in m.group(2):
            start = float(m.group(1))
        if 'stopped stepping' in m.group(2) or 'duration' in m.group(2):
            stop = float(m.group(1))
    if start is None or stop is None:
        raise SystemExit(f'{run_dir}/dynamics.log: no stepping start or stop line')
    return int(json.loads((run_dir / 'mission.json').read_text())['states']), stop - start


def steady_rate(seen: list[tuple[float, float]], sim: float, dt: float) -> float:
    """Steps/s between the progress samples nearest 10 % and 90 % of the mission's ``sim``
    time [s]: the suite's rate without its start and end, compared with the ring's over the same
    share of its steps (its rate right after discovery is lower; see docs/performance.md)."""
    inside = [(w, t) for w, t in seen if 0.1 * sim <= t <= 0.9 * sim]
    if len(inside) < 2 or inside[-1][0] <= inside[0][0]:
        return math.nan
    (w0, t0), (w1, t1) = inside[0], inside[-1]
    return (t1 - t0) / dt / (w1 - w0)


def run_suite(scenario: str, domain: int, cpus: list[int] | None, record: bool,
              recorder: str = 'standin', clock_period: float | None = None,
              lookup: bool = False) -> dict[str, float]:
    """The suite through the launcher's Python API (what ``remus-sim run`` calls); with ``record``
    a recorder stand-in (this file's ``recorder`` role: every contract topic, raw) is an extra
    lockstep participant, as the real recorder will be. With ``lookup`` the nodes look the
    laws' results up instead of computing them (``bench/lookup/sitecustomize.py``)."""
    from remus_mission.launch.orchestrate import RunPlan, execute
    from remus_mission.launch.procs import ProcessSpec
    from remus_mission.scenario import find_scenario, load_scenario

    s = load_scenario(find_scenario(scenario))
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp)
        if record and recorder == 'real':
            extra: tuple = tuple(real_recorder(scenario, run_dir))
        else:
            extra = (ProcessSpec('recorder', (sys.executable, __file__, '--role', 'recorder', '--record'),
                                 participant='recorder', lag=RECORDER_LAG, stop_first=True),) if record else ()
        seen: list[tuple[float, float]] = []  # (mission wall [s], sim time [s]) as it wrote them
        saved = {k: os.environ.get(k) for k in ('PYTHONPATH', 'REMUS_BENCH_LOOKUP')}
        if lookup:  # the children inherit these (remus_mission.launch.procs.child_env)
            os.environ['PYTHONPATH'] = os.pathsep.join(
                [str(Path(__file__).parent / 'lookup'), *filter(None, [saved['PYTHONPATH']])])
            os.environ['REMUS_BENCH_LOOKUP'] = scenario
        try:
            result = execute(RunPlan(scenario=s, run_dir=run_dir, domain_id=domain, extra=extra,
                                     cpus=tuple(cpus) if cpus else None, clock_period=clock_period),
                             progress=lambda p, _: seen.append((float(p['wall']), float(p['t']))))
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        if not result.ok:
            raise SystemExit(f'suite run failed: {result.message}\n' + (run_dir / 'dynamics.log').read_text()[-2000:])
        steps, wall = stepping(run_dir)
    sim = (steps - 1) * s.dt
    return {'steps': steps, 'wall': wall, 'steps_per_s': steps / wall, 'rtf': sim / wall,
            'steady_steps_per_s': steady_rate(seen, sim, s.dt),
            'launcher_wall': result.wall}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--role', choices=ROLES)
    ap.add_argument('--out', default='')
    ap.add_argument('--steps', type=int, default=0,
                    help="bare ring steps (default: as many as the suite's run, 3000 with --only ring)")
    ap.add_argument('--scenario', default='appendix_a')
    pin = ap.add_mutually_exclusive_group()
    pin.add_argument('--cpu', type=int, action='append', default=None,
                     help="pin every process (repeatable; default: as remus-sim run in lockstep, the "
                          'least busy CPU no other run holds)')
    pin.add_argument('--no-pin', action='store_true', help='pin nothing (remus-sim run --no-pin)')
    ap.add_argument('--domain-id', type=int, default=90 + os.getpid() % 10)
    ap.add_argument('--record', action='store_true',
                    help='add a recorder stand-in (subscribes to every contract topic, acks each state) '
                         'as a lockstep participant to both the suite and the ring')
    ap.add_argument('--recorder', choices=('standin', 'real'), default='real',
                    help="with --record: 'real' = remus-sim run's own recorder writing an MCAP bag "
                         "(default), 'standin' = this file's raw subscriber that acks on the state")
    ap.add_argument('--repeat', type=int, default=1,
                    help='measure each side N times, alternating, and keep the fastest (other load '
                         'on the machine only ever slows a run down)')
    ap.add_argument('--clock-period', type=float, default=None, metavar='S',
                    help="simulated seconds between /clock messages in both (default: remus-sim "
                         "run's lockstep default)")
    ap.add_argument('--clock-interval', type=float, default=0.0, help=argparse.SUPPRESS)  # a ring role's
    ap.add_argument('--only', choices=('ring', 'suite'), default=None, help='measure one side only')
    ap.add_argument('--compute', choices=('laws', 'lookup', 'both'), default='laws',
                    help="laws: the nodes compute the thesis's laws (default); lookup: they look "
                         'the results up in tables of the in-process run (bench/lookup/), which '
                         'leaves every message and all other per-step work as it is; both: a '
                         'suite of each kind in every repetition')
    a = ap.parse_args()
    if a.role:
        return ring_role(a.role, a.steps, a.out, not a.record, a.clock_interval)
    from remus_mission.launch.cpu import pin_nodes
    from remus_mission.launch.orchestrate import run_clock_period
    from remus_msgs_py.lockstep import clock_interval
    pinning = pin_nodes(a.cpu, pin=not a.no_pin, lockstep=True)  # as remus-sim run; claims held to the end
    a.cpu = list(pinning.cpus) if pinning.cpus else None
    print(f'pinned to CPU {a.cpu}' + (' (another run holds it too)' if pinning.shared else '')
          if a.cpu else 'not pinned', file=sys.stderr)
    clock_period = run_clock_period('lockstep', a.clock_period)
    interval = clock_interval(clock_period, 0.0625)  # the ring steps at the suite's dt
    rings, suites, lookups = [], [], []
    print(f'load average before: {os.getloadavg()[0]:.2f}', file=sys.stderr)
    for _ in range(max(1, a.repeat)):
        if a.only != 'ring':
            suites.append(run_suite(a.scenario, a.domain_id, a.cpu, a.record, a.recorder,
                                    clock_period, a.compute == 'lookup'))
        if a.only != 'ring' and a.compute == 'both':
            lookups.append(run_suite(a.scenario, a.domain_id, a.cpu, a.record, a.recorder,
                                     clock_period, lookup=True))
        if a.only != 'suite':  # as many steps as the suite ran, so both meet the same machine
            steps = a.steps or (suites[-1]['steps'] if suites else 3000)
            rings.append(run_ring(steps, a.domain_id, a.cpu, a.record, a.recorder, a.scenario,
                                  interval))
    best = lambda runs: max(runs, key=lambda r: r['steps_per_s'])  # noqa: E731
    if a.only == 'ring':
        ring = best(rings)
        print(f"bare ring : {ring['steps']:6d} steps in {ring['wall']:6.2f} s = {ring['steps_per_s']:7.1f} steps/s")
        return 0
    if a.only == 'suite':
        suite = best(suites)
        print(f"suite     : {suite['steps']:6d} steps in {suite['wall']:6.2f} s = {suite['steps_per_s']:7.1f} steps/s, "
              f"{suite['rtf']:.1f}x real time")
        return 0
    ring, suite = best(rings), best(suites)
    if a.repeat > 1:
        print('runs (steps/s): ring ' + ' '.join(f"{r['steps_per_s']:.0f}" for r in rings)
              + ', suite ' + ' '.join(f"{r['steps_per_s']:.0f}" for r in suites)
              + '; suite / ring of each back-to-back pair ' + ' '.join(
                  f"{s['steps_per_s'] / r['steps_per_s']:.2f}" for s, r in zip(suites, rings)))
    ratio = suite['steps_per_s'] / ring['steps_per_s']
    print(f"bare ring : {ring['steps']:6d} steps in {ring['wall']:6.2f} s = {ring['steps_per_s']:7.1f} steps/s")
    print(f"suite     : {suite['steps']:6d} steps in {suite['wall']:6.2f} s = {suite['steps_per_s']:7.1f} steps/s, "
          f"{suite['rtf']:.1f}x real time ({a.scenario}; launcher wall incl. start/stop {suite['launcher_wall']:.1f} s)")
    print(f"ratio suite / bare ring = {ratio:.3f}  (goal >= 0.90); real-time factor goal >= 50x")
    steady_ring = max(r['steady_steps_per_s'] for r in rings)
    steady_suite = max(r['steady_steps_per_s'] for r in suites)
    steady = steady_suite / steady_ring
    print(f"steady part (10-90 % of the steps): ring {steady_ring:.0f}, suite {steady_suite:.0f} steps/s, "
          f"ratio {steady:.3f}; pairs " + ' '.join(
              f"{s['steady_steps_per_s'] / r['steady_steps_per_s']:.2f}" for s, r in zip(suites, rings)))
    if lookups:
        pairs = [lk['steps_per_s'] / r['steps_per_s'] for lk, r in zip(lookups, rings)]
        laws = [su['steps_per_s'] / lk['steps_per_s'] for su, lk in zip(suites, lookups)]
        print(f"suite, laws looked up: fastest {best(lookups)['steps_per_s']:.0f} steps/s; per repetition "
              'lookup / ring ' + ' '.join(f'{v:.2f}' for v in pairs) + f' (median {statistics.median(pairs):.2f}), '
              'laws / lookup ' + ' '.join(f'{v:.2f}' for v in laws) + f' (median {statistics.median(laws):.2f})')
    pairs = [su['steps_per_s'] / r['steps_per_s'] for su, r in zip(suites, rings)]
    print(f'median of the pairs suite / ring: {statistics.median(pairs):.2f}')
    print(json.dumps({'ring': ring, 'suite': suite, 'ratio': ratio, 'steady_ratio': steady,
                      'lookup': best(lookups) if lookups else None,
                      'cpus': a.cpu, 'record': a.record,
                      'clock_period': clock_period, 'compute': a.compute,
                      'recorder': a.recorder if a.record else None}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
