"""Machine-wide claims of concurrent remus-sim runs: an exclusive ``flock`` per claimed thing.

A run holds ``<tmp>/remus-sim-<name>.lock`` locked for as long as it uses ``name`` (a ROS
domain id, a CPU); the lock vanishes with the process, so a crashed run never blocks anything.
The files stay behind and may belong to another user: they are opened read-only (enough for
``flock``), created only when missing, and one that cannot be opened counts as held.
"""
from __future__ import annotations

import fcntl
import os
import tempfile
from pathlib import Path

__all__ = ['Claim', 'claim']


class Claim:
    """A held claim; :meth:`release` (or process exit) gives it up."""

    def __init__(self, name: str, fd: int) -> None:
        self.name = name
        self._fd: int | None = fd

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def claim(name: str) -> Claim | None:
    """Claim ``name`` for this process, or None when another run holds it (or its lock file
    cannot be opened)."""
    path = Path(tempfile.gettempdir()) / f'remus-sim-{name}.lock'
    try:
        fd = _open(path)
    except PermissionError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return Claim(name, fd)


def _open(path: Path) -> int:
    """A read-only descriptor of the lock file, creating it (world-readable) if it is missing.

    No O_CREAT on an existing file: in a sticky /tmp with ``fs.protected_regular`` that fails
    for a file another user made.
    """
    try:
        return os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        pass
    try:
        return os.open(path, os.O_RDONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:  # another run made it in between
        return os.open(path, os.O_RDONLY)
