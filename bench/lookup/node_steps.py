"""The steps of a scenario's in-process run as the nodes see them (full-range pings), for the
benchmarks that replay or time the laws per node (``sitecustomize.py`` here, ``bench_cold.py``)."""
from __future__ import annotations

from typing import Any, Iterator, NamedTuple


class NodeStep(NamedTuple):
    """One state and what each node computes at it; ``x_next``/``memory_next`` are None at the end."""

    sim: Any          # remus_mission.runner.Simulation
    sonar: Any        # remus_sonar.sonar.Sonar, as remus-sonar builds it (full range, default cell)
    x: Any            # VehicleState
    memory: Any       # the integrator's memory at x
    state: Any        # AutopilotState at x
    contacts: Any     # Contacts of the full-range ping at x
    cmd: Any          # Command answering x
    next_state: Any   # AutopilotState after the answer
    x_next: Any
    memory_next: Any


def node_steps(scenario_name: str) -> Iterator[NodeStep]:
    """Every step of ``scenario_name``'s run, the sonar pinging at full range as remus-sonar does."""
    from remus_autopilot.autopilot import initial_state, step
    from remus_mission.runner import compile_scenario, initial_vehicle_state
    from remus_mission.scenario import find_scenario, load_scenario
    from remus_sonar.sonar import Sonar, ping

    s = load_scenario(find_scenario(scenario_name))
    sim = compile_scenario(s)
    sonar = Sonar.from_params(s.sonar, s.points)
    x, memory, state = initial_vehicle_state(s), None, initial_state()
    for i in range(sim.steps + 1):
        contacts = ping(sonar, x.north, x.east, x.psi)
        cmd, next_state = step(sim.autopilot, x, state, contacts.range, contacts.bearing)
        last = next_state.complete or i == sim.steps
        x_next, memory_next = (None, None) if last else sim.step_dynamics(x, memory, cmd.rudder)
        yield NodeStep(sim, sonar, x, memory, state, contacts, cmd, next_state, x_next, memory_next)
        if last:
            return
        x, memory, state = x_next, memory_next, next_state
