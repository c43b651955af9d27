"""Machine-wide claims of concurrent remus-sim runs: an exclusive ``flock`` per claimed thing.

A run holds ``<tmp>/remus-sim-<name>.lock`` locked for as long as it uses ``name`` (a ROS
domain id, a CPU); the lock vanishes with the process, so a crashed run never blocks anything.
"""
from __future__ import annotations

import fcntl
import tempfile
from pathlib import Path
from typing import IO

__all__ = ['hold']


def hold(name: str) -> IO[str] | None:
    """The open, exclusively locked file claiming ``name``, or None when another run holds it.

    Close the file to give the claim up.
    """
    path = Path(tempfile.gettempdir()) / f'remus-sim-{name}.lock'
    handle = open(path, 'a', encoding='utf-8')
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        return None
    return handle
