"""Fixtures shared by the bag-layer tests."""

from __future__ import annotations

import pytest

from .samples import Written, sample_messages


@pytest.fixture(scope='module')
def three_seconds() -> list[Written]:
    """564 messages over 3 s of data on the seven sample topics."""
    return sample_messages(3_000_000_000)
