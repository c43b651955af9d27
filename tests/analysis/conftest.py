"""Shared helpers for the analysis tests: scenarios resolved and run once per session."""
import pytest

from remus_mission.runner import compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario


@pytest.fixture(scope='session')
def scenario_run():
    """``scenario_run(name, mode)`` -> (Scenario, RunLog), cached."""
    cache = {}

    def get(name, mode='corrected'):
        if (name, mode) not in cache:
            s = load_scenario(find_scenario(name), {'mode': mode})
            cache[name, mode] = (s, run(compile_scenario(s)))
        return cache[name, mode]
    return get
