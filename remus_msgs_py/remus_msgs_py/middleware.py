"""The Fast DDS profile every remus-sim process loads, set before ``rclpy.init``.

Fast DDS reads its default XML profiles from the file named by ``FASTRTPS_DEFAULT_PROFILES_FILE``
when the first participant is created. :func:`use_suite_profiles` points it at
``data/fastdds_profiles.xml`` (why each setting is there is written in that file) unless the
user already set their own file, which then wins. Other RMW implementations ignore it.

No rclpy here: this must run before rclpy is initialised.
"""
from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path

__all__ = ['PROFILES_ENV', 'PROFILES_FILE', 'use_suite_profiles']

PROFILES_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'
PROFILES_FILE = Path(__file__).resolve().parent / 'data' / 'fastdds_profiles.xml'


def use_suite_profiles(environ: MutableMapping[str, str] = os.environ) -> str:
    """Make ``environ`` name the suite's profile file unless it names one already; return the
    file Fast DDS will load."""
    return environ.setdefault(PROFILES_ENV, str(PROFILES_FILE))
