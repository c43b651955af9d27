"""Where a run's nodes run: in lockstep, on one CPU no other remus-sim run holds, the least busy.

In lockstep only one node of the ring computes at a time, and on the machines measured a
wake-up across cores costs more than a node's work: ``remus-sim run`` of the Appendix A mission
ran 1.3-1.6x faster with its nodes on one CPU and the recorder on the others
(docs/performance.md). Two runs must not share that CPU, so each run claims
``<tmp>/remus-sim-cpu-<n>.lock`` (:func:`remus_mission.launch.locks.claim`) for its lifetime;
when every CPU is held the run is not pinned at all.
"""
from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Mapping, NamedTuple, Sequence

from .locks import Claim, claim

__all__ = ['SAMPLE', 'Pinning', 'acquire_cpu', 'free_cpus', 'idle_ticks', 'least_busy_first', 'pin_nodes']

SAMPLE = 0.04
"""Seconds over which the CPUs' idle time is compared: four ticks of ``/proc/stat``, enough to
tell a busy CPU from an idle one; the command waits for it before it starts anything (it was
0.1 s, a sixth of a bare rclpy start; docs/performance.md)."""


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
    """``cpus`` ordered by idle ticks gained between two samples, most first, ties to the higher
    number (away from CPU 0's housekeeping). When a sample lacks one of ``cpus`` (a container
    whose /proc/stat numbers its CPUs differently), the samples say nothing: by number only."""
    if any(cpu not in before or cpu not in after for cpu in cpus):
        return sorted(cpus, reverse=True)
    return sorted(cpus, key=lambda cpu: (before[cpu] - after[cpu], -cpu))


def acquire_cpu(cpus: Sequence[int] | None = None, stat: Path = Path('/proc/stat'),
                sample: float = SAMPLE) -> tuple[int, Claim] | None:
    """Claim the least busy of ``cpus`` (default: the CPUs this process may run on) that no
    other run holds: ``(cpu, claim)``, or None when every one is held. Without a readable
    ``stat`` the order is by number."""
    allowed = sorted(os.sched_getaffinity(0) if cpus is None else cpus)
    try:
        before = idle_ticks(stat.read_text(encoding='ascii'))
        time.sleep(sample)
        after = idle_ticks(stat.read_text(encoding='ascii'))
    except OSError:
        before = after = {}
    for cpu in least_busy_first(allowed, before, after):
        held = claim(f'cpu-{cpu}')
        if held is not None:
            return cpu, held
    return None


class Pinning(NamedTuple):
    """The CPUs a run's nodes get (None: not pinned), the claims held for them (release them
    when the run ends) and those of the CPUs another run holds too (``--cpu`` only)."""

    cpus: tuple[int, ...] | None
    claims: list[Claim]
    shared: list[int]


def pin_nodes(requested: Sequence[int] | None, *, pin: bool, lockstep: bool) -> Pinning:
    """Where a run's nodes go: ``requested`` CPUs (``--cpu``) as given, claimed where free so a
    run choosing its own avoids them; else, for a lockstep run with ``pin``, a CPU of its own;
    else nowhere in particular. Raises ValueError naming a requested CPU this process may not use.
    """
    if requested:
        allowed = os.sched_getaffinity(0)
        wanted = tuple(dict.fromkeys(requested))
        bad = [n for n in wanted if n not in allowed]
        if bad:
            raise ValueError(f'--cpu {bad[0]}: this process may only use CPUs {sorted(allowed)}')
        claims = {n: claim(f'cpu-{n}') for n in wanted}
        return Pinning(wanted, [held for held in claims.values() if held is not None],
                       [n for n, held in claims.items() if held is None])
    own = acquire_cpu() if pin and lockstep else None
    return Pinning((own[0],), [own[1]], []) if own is not None else Pinning(None, [], [])


def free_cpus() -> int:
    """How many of our CPUs no remus-sim run holds right now (each claimed and given back)."""
    free = 0
    for n in os.sched_getaffinity(0):
        held = claim(f'cpu-{n}')
        if held is not None:
            free += 1
            held.release()
    return free
