"""Pick the CPU a lockstep run's nodes share: one no other remus-sim run holds, the least busy.

In lockstep only one node of the ring computes at a time, and on the machines measured a
wake-up across cores costs more than a node's work: the suite ran 1.2-1.6x faster with its nodes
on one CPU and the recorder on the others (docs/performance.md). Two runs must not share
that CPU, so each run holds ``<tmp>/remus-sim-cpu-<n>.lock``
(:func:`remus_mission.launch.locks.hold`) for its lifetime; when every CPU is held the run is
not pinned at all.
"""
from __future__ import annotations

import os
import time
from pathlib import Path
from typing import IO, Mapping, Sequence

from .locks import hold

__all__ = ['CpuLock', 'acquire_cpu', 'idle_ticks', 'least_busy_first']

SAMPLE = 0.1
"""Seconds over which the CPUs' idle time is compared."""


class CpuLock:
    """A held CPU; :meth:`release` (or process exit) frees it."""

    def __init__(self, cpu: int, handle: IO[str]) -> None:
        self.cpu = cpu
        self._handle: IO[str] | None = handle

    def release(self) -> None:
        if self._handle is not None:
            self._handle.close()
            self._handle = None


def idle_ticks(stat: str) -> dict[int, int]:
    """Idle plus iowait ticks per CPU from the text of ``/proc/stat``."""
    ticks = {}
    for line in stat.splitlines():
        name, *fields = line.split()
        if name.startswith('cpu') and name[3:].isdigit() and len(fields) >= 5:
            ticks[int(name[3:])] = int(fields[3]) + int(fields[4])
    return ticks


def least_busy_first(cpus: Sequence[int], before: Mapping[int, int],
                     after: Mapping[int, int]) -> list[int]:
    """``cpus`` ordered by idle ticks gained between two samples, most first; ties (and CPUs
    missing from a sample) put the higher-numbered first, away from CPU 0's housekeeping."""
    def gained(cpu: int) -> int:
        return after.get(cpu, 0) - before.get(cpu, 0)
    return sorted(cpus, key=lambda cpu: (-gained(cpu), -cpu))


def acquire_cpu(cpus: Sequence[int] | None = None, stat: Path = Path('/proc/stat'),
                sample: float = SAMPLE) -> CpuLock | None:
    """Hold the least busy of ``cpus`` (default: the CPUs this process may run on) that no other
    run holds; None when every one is held. Without ``stat`` (not Linux) the order is by number."""
    allowed = sorted(os.sched_getaffinity(0) if cpus is None else cpus)
    try:
        before = idle_ticks(stat.read_text(encoding='ascii'))
        time.sleep(sample)
        after = idle_ticks(stat.read_text(encoding='ascii'))
    except OSError:
        before = after = {}
    for cpu in least_busy_first(allowed, before, after):
        handle = hold(f'cpu-{cpu}')
        if handle is not None:
            return CpuLock(cpu, handle)
    return None
