"""Pick a ROS domain id no other remus-sim run on this machine is using.

Each run holds ``<tmp>/remus-sim-domain-<id>.lock`` (:func:`remus_mission.launch.locks.claim`) for
its lifetime; the lock vanishes with the process, so a crashed run never blocks an id. Ids 1..100 are used
(all safe with localhost-only discovery).
"""
from __future__ import annotations

import os

from .locks import Claim, claim

__all__ = ['DomainLock', 'acquire_domain']

FIRST, LAST = 1, 100


class DomainLock:
    """A held domain id; :meth:`release` (or process exit) frees it."""

    def __init__(self, domain_id: int, held: Claim) -> None:
        self.domain_id = domain_id
        self._held = held

    def release(self) -> None:
        self._held.release()


def acquire_domain(requested: int | None = None) -> DomainLock:
    """Lock ``requested`` (raises RuntimeError if another run holds it) or the first free id.

    The search starts at an id derived from our pid, so concurrent launches rarely collide.
    """
    if requested is not None:
        held = claim(f'domain-{requested}')
        if held is None:
            raise RuntimeError(f'domain id {requested} is in use by another remus-sim run')
        return DomainLock(requested, held)
    span = LAST - FIRST + 1
    offset = os.getpid() % span
    for k in range(span):
        domain_id = FIRST + (offset + k) % span
        held = claim(f'domain-{domain_id}')
        if held is not None:
            return DomainLock(domain_id, held)
    raise RuntimeError(f'every domain id {FIRST}..{LAST} is held by another remus-sim run')
