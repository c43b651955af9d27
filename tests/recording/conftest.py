"""Helpers for the recording tests: a locked ROS domain per test, processes started and stopped.

Every DDS test holds its own domain id for its whole duration through the launcher's lock files
(:func:`remus_mission.launch.domain.acquire_domain`), so it never shares a domain with another
test or a concurrent ``remus-sim run``; discovery is localhost-only.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import pytest

from remus_mission.launch.domain import acquire_domain

HERE = Path(__file__).parent
DATA = HERE / 'data'
BIN = Path(sys.executable).parent
FAKE_SUITE = HERE / 'fake_suite.py'
SLOW_SUBSCRIBER = HERE / 'slow_subscriber.py'


def ros_env(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_LOCALHOST_ONLY', None)
    env['PYTHONUNBUFFERED'] = '1'
    return env


@pytest.fixture
def domain() -> Iterator[int]:
    lock = acquire_domain()
    try:
        yield lock.domain_id
    finally:
        lock.release()


def start(argv: list[str], domain: int, **kw) -> subprocess.Popen[str]:
    """A child in its own session (so a signal reaches only it), output captured as text."""
    return subprocess.Popen(argv, env=ros_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True, **kw)


def stop(proc: subprocess.Popen[str], sig: int = signal.SIGINT,
         timeout: float = 15.0) -> tuple[int, str, str]:
    """Send ``sig``, wait; SIGKILL (and fail the caller's expectations) after ``timeout``."""
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        return -9, out, err
    return proc.returncode, out, err


def recorder(output: Path, domain: int, *params: str) -> subprocess.Popen[str]:
    argv = [str(BIN / 'remus-recorder'), '--ros-args', '-p', f'output:={output}',
            '-p', 'use_sim_time:=true']
    for p in params:
        argv += ['-p', p]
    return start(argv, domain)


def fake_suite(domain: int, *args: str, timeout: float = 120.0) -> dict:
    """Run the stand-in suite to its end; its JSON report (counts per topic)."""
    proc = subprocess.run([sys.executable, str(FAKE_SUITE), *args], env=ros_env(domain),
                          capture_output=True, text=True, timeout=timeout)
    assert proc.returncode in (0, 3), proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def wait_until(predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f'{what} did not happen within {timeout} s')
        time.sleep(0.05)


def sim(*args: str, domain: int | None = None, timeout: float = 120.0
        ) -> subprocess.CompletedProcess[str]:
    env = ros_env(domain) if domain is not None else ros_env(0)
    if domain is None:
        env.pop('ROS_DOMAIN_ID')
    return subprocess.run([str(BIN / 'remus-sim'), *args], env=env, capture_output=True,
                          text=True, timeout=timeout)
