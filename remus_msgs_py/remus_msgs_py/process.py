"""What every remus-sim process does before ``rclpy.init``.

Two things, both about processes that a launcher, not a person, starts and stops:

- load the suite's Fast DDS profile (:mod:`remus_msgs_py.middleware`);
- dump every thread's Python stack to stderr (the node's log in a run folder) on
  :data:`STACK_DUMP_SIGNAL`. A launcher sends that signal to a child that outlived SIGINT and
  SIGTERM, just before SIGKILL, so a hang at shutdown leaves where it hung in the log instead
  of only an exit code of -9.

No rclpy here: this must run before rclpy is initialised.
"""
from __future__ import annotations

import faulthandler
import signal

from .middleware import use_suite_profiles

__all__ = ['STACK_DUMP_SIGNAL', 'enable_stack_dumps', 'prepare']

STACK_DUMP_SIGNAL = signal.SIGUSR1
"""The signal on which a remus-sim process writes its threads' stacks to stderr and goes on."""


def enable_stack_dumps() -> None:
    """Write every thread's Python stack to stderr on :data:`STACK_DUMP_SIGNAL`."""
    faulthandler.register(STACK_DUMP_SIGNAL, all_threads=True)


def prepare() -> str:
    """Stack dumps on, the suite's Fast DDS profile chosen; the profile file Fast DDS will load."""
    enable_stack_dumps()
    return use_suite_profiles()
