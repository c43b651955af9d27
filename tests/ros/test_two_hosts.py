"""Two hosts (issue 14 item 5): the dynamics and the mission in one network namespace, the sonar,
the autopilot and the recorder in another, joined by a veth pair on 192.0.2.0/24 (a documentation
range, used only inside the two namespaces), in lockstep, equal to ``remus-sim local`` bit for bit.

The launcher runs in namespace A and starts the three others under ``--prefix NODE:'ip netns exec
B'``; ``ip netns exec`` execs in place, so the launcher's pid, signals and pinning hold. The DDS
settings are what two real hosts need (docs/two-hosts.md): ``--discovery-range subnet`` (multicast
discovery over the veth) and ``FASTDDS_BUILTIN_TRANSPORTS=UDPv4`` (no shared memory, so nothing
can bypass the veth). That the data crossed is read from B's veth counters: it received at least
the bag's size, and at least every byte the recorder (in B) holds from the nodes in A.
Skipped where network namespaces cannot be made (not root, or ``ip netns add`` fails).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
from collections import Counter
from pathlib import Path
from typing import Iterator, NamedTuple

import numpy as np
import pytest
from mcap.reader import make_reader

from remus_msgs_py import contract as c
from remus_mission.results import json_ready, summarize
from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import load_scenario

from .conftest import DATA, assert_no_orphans, sim_command, sim_env, trajectory

SCENARIO = DATA / 'short_obstacle.yaml'
ON_B = ('sonar', 'autopilot', 'recorder')
"""The processes started in namespace B; the dynamics and the mission stay with the launcher in A."""


class Hosts(NamedTuple):
    a: str
    b: str
    veth_b: str


def _ip(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(['ip', *args], capture_output=True, text=True, timeout=10)


def _veth_bytes(ns: str, dev: str) -> tuple[int, int]:
    """(rx, tx) bytes of ``dev`` in namespace ``ns``."""
    out = _ip('-n', ns, '-s', '-j', 'link', 'show', dev)
    assert out.returncode == 0, out.stderr
    stats = json.loads(out.stdout)[0]['stats64']
    return stats['rx']['bytes'], stats['tx']['bytes']


@pytest.fixture
def hosts() -> Iterator[Hosts]:
    """Namespaces A (192.0.2.1) and B (192.0.2.2), a veth pair between them, ``lo`` up in each and
    a multicast route over the veth (SPDP discovery); removed at the end."""
    if os.geteuid() != 0:
        pytest.skip('network namespaces need root')
    if shutil.which('ip') is None:
        pytest.skip('no ip command (iproute2)')
    tag = os.getpid()
    a, b = f'remus_a_{tag}', f'remus_b_{tag}'
    va, vb = f'rma{tag}', f'rmb{tag}'
    made: list[str] = []
    try:
        for ns in (a, b):
            out = _ip('netns', 'add', ns)
            if out.returncode != 0:
                pytest.skip(f'ip netns add {ns} failed: {out.stderr.strip()}')
            made.append(ns)
        steps = [('link', 'add', va, 'type', 'veth', 'peer', 'name', vb),
                 ('link', 'set', va, 'netns', a), ('link', 'set', vb, 'netns', b)]
        for ns, dev, addr in ((a, va, '192.0.2.1/24'), (b, vb, '192.0.2.2/24')):
            steps += [('-n', ns, 'addr', 'add', addr, 'dev', dev), ('-n', ns, 'link', 'set', 'lo', 'up'),
                      ('-n', ns, 'link', 'set', dev, 'up'),
                      ('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev)]
        for step in steps:
            out = _ip(*step)
            if out.returncode != 0:
                pytest.skip(f'ip {" ".join(step)} failed: {out.stderr.strip()}')
        yield Hosts(a, b, vb)
    finally:
        for ns in made:  # deleting a namespace deletes the veth end in it, and so the pair
            _ip('netns', 'del', ns)


def bag_bytes(bag: Path) -> Counter[str]:
    """Message payload bytes in ``bag`` by the program that publishes the topic (the contract's
    ``publisher``; the recorder's own /tf and /tf_static under ``None``)."""
    publisher = {t.name: t.publisher for t in c.TOPICS}
    out: Counter[str] = Counter()
    with open(bag, 'rb') as f:
        for _, channel, message in make_reader(f).iter_messages():
            out[str(publisher.get(channel.topic))] += len(message.data)
    return out


def test_a_lockstep_run_across_two_network_namespaces_equals_the_in_process_runner(tmp_path, hosts):
    run_dir = tmp_path / 'run'
    under_b = ('--prefix', f'sonar:ip netns exec {hosts.b}', '--prefix', f'autopilot:ip netns exec {hosts.b}',
               '--prefix', f'recorder:ip netns exec {hosts.b}')
    env = {**sim_env(), 'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
    rx0, tx0 = _veth_bytes(hosts.b, hosts.veth_b)
    p = subprocess.run(['ip', 'netns', 'exec', hosts.a,
                        *sim_command('run', str(SCENARIO), '--json', '--run-dir', str(run_dir),
                                     '--discovery-range', 'subnet', '--timeout', '5', *under_b)],
                       capture_output=True, text=True, timeout=120, env=env)
    rx1, tx1 = _veth_bytes(hosts.b, hosts.veth_b)
    assert p.returncode == 0, p.stderr
    assert_no_orphans(run_dir)
    # the lockstep run is remus-sim local's, bit for bit
    s = load_scenario(SCENARIO)
    log = run(compile_scenario(s))
    np.testing.assert_array_equal(trajectory(run_dir), log.data)
    assert json.loads(p.stdout) == json.loads(json.dumps(json_ready(
        {'scenario': s.name, 'mode': s.mode, **summarize(s, log).as_json()})))
    # each process in B was exec'd under its prefix (the launcher.log command lines)
    started = [line for line in (run_dir / 'launcher.log').read_text().splitlines() if ']: started ' in line]
    for name in ON_B:
        assert any(f'started {name} (pid ' in line and f'): ip netns exec {hosts.b} ' in line
                   for line in started), started
    # ... and the data crossed the veth: B received at least the bag's size, and at least every
    # byte the recorder in B holds from A's nodes; it sent at least the autopilot's answers
    bag = run_dir / 'run.mcap'
    held = bag_bytes(bag)
    from_a = held['remus-dynamics'] + held['remus-mission']
    print(f'\nveth {hosts.veth_b}: rx {rx1 - rx0} B, tx {tx1 - tx0} B; bag {bag.stat().st_size} B '
          f'({sum(held.values())} B of messages, {from_a} B from A)')
    assert rx1 - rx0 >= bag.stat().st_size
    assert rx1 - rx0 >= from_a > 0
    assert tx1 - tx0 >= held['remus-autopilot'] > 0
