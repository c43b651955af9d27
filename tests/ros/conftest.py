"""Fixtures for the integration tests: real console commands as separate processes.

Every test gets ROS domain ids of its own (pid + a counter, within 1..100) and localhost-only
discovery, so tests never see each other or another run on the machine.
"""
from __future__ import annotations

import itertools
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import pytest

from remus_mission.launch.domain import acquire_domain

BIN = Path(sys.executable).parent
DATA = Path(__file__).parent / 'data'
_counter = itertools.count()


def next_domain() -> int:
    """A domain id unlikely to be used by a concurrent test session: pid-derived, then counted."""
    return 1 + (os.getpid() * 7 + next(_counter)) % 100


def ros_env(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


def sim_command(*args: str) -> list[str]:
    return [str(BIN / 'remus-sim'), *args]


def run_sim(args: list[str], domain: int, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    """``remus-sim ARGS --domain-id N``, to completion, with a deadline."""
    return subprocess.run(sim_command(*args, '--domain-id', str(domain)), capture_output=True, text=True,
                          timeout=timeout, env=ros_env(domain))


def processes_mentioning(text: str) -> list[tuple[int, str]]:
    """Live processes whose command line contains ``text`` (a run folder path: every node's
    ``--params-file`` is in it), excluding zombies already reaped by nobody."""
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmd = (entry / 'cmdline').read_bytes().replace(b'\0', b' ').decode(errors='replace')
            status = (entry / 'status').read_text()
        except OSError:
            continue
        if text in cmd and '\nState:\tZ' not in status:
            found.append((int(entry.name), cmd.strip()))
    return found


def assert_no_orphans(run_dir: Path, wait: float = 5.0) -> None:
    end = time.monotonic() + wait
    left = processes_mentioning(str(run_dir))
    while left and time.monotonic() < end:
        time.sleep(0.1)
        left = processes_mentioning(str(run_dir))
    assert not left, f'processes left behind: {left}'


def wait_for(path: Path, timeout: float) -> None:
    end = time.monotonic() + timeout
    while not path.exists():
        if time.monotonic() > end:
            raise AssertionError(f'{path} did not appear within {timeout} s')
        time.sleep(0.05)


@pytest.fixture
def domain() -> int:
    return next_domain()


@pytest.fixture
def held_domain() -> Iterator[int]:
    """A domain id held through the launcher's lock files for the whole test, for tests that
    start nodes themselves (``domain`` is for ``remus-sim run --domain-id``, which takes the
    lock itself)."""
    lock = acquire_domain()
    try:
        yield lock.domain_id
    finally:
        lock.release()
