"""Read a recorded run back from an MCAP bag, through the topic contract.

The state comes from :data:`~remus_msgs_py.contract.STATE_NED` (the model's doubles, lossless,
layout ``STATE_NED_FIELDS``) and the autopilot's answer from
:data:`~remus_msgs_py.contract.DEBUG` (``DEBUG_FIELDS``); rows are joined on the integer stamp
:func:`~remus_msgs_py.contract.stamp_ns` of the state they belong to, so a row is a state and
the command that answered it, as in the in-process log. The scenario is the resolved YAML the
recorder stored in the bag's ``remus_sim`` metadata record (key ``scenario``).

Messages are decoded by the contract's own CDR reader (:func:`remus_msgs_py.cdr.read_float64_array`,
bit-exact, any layout), so reading a bag needs no ROS installation.

:func:`iter_joined` is the same join streamed: blocks of rows in stamp order, each row final
once the bag has gone ``window`` steps past it, so a 10-hour bag is read in bounded memory
(``remus-sim metrics``, :mod:`.bagmetrics`). A message for a stamp already given out (which a
well-formed bag does not hold) raises :class:`LateMessage`; the caller then reads the bag whole.

A 3-D (``vertical``) scenario's bag holds the 3-D state (``STATE_NED3D_FIELDS``) and the 3-D
debug vector (``DEBUG3D_FIELDS``); its run has :data:`~remus_mission.runner3d.COLUMNS3D`, joined
as the mission node joins them (:func:`~remus_mission.runner3d.table3d_from_messages`).
"""
from __future__ import annotations

from array import array
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import numpy.typing as npt

from remus_dynamics.health import unflat
from remus_msgs_py.cdr import CdrError, read_diagnostic_array, read_float64_array
from remus_msgs_py.contract import (DEBUG, DEBUG3D_FIELDS, DIAGNOSTICS, HEALTH_STATUS, DEBUG_FIELDS, STATE_NED, STATE_NED3D_FIELDS,
                                    STATE_NED_FIELDS, stamp_ns)

from ..runner import COLUMNS
from ..runner3d import COLUMNS3D, table3d_from_messages
from ..scenario import Scenario
from .runbase import Run, RunLoadError, scenario_from_yaml_text

__all__ = ['LateMessage', 'bag_scenario', 'iter_joined', 'load_bag_run', 'realtime_health']


def bag_scenario(path: Path, scenario: Scenario | None = None) -> Scenario:
    """``scenario``, or the one the bag stores, once the bag is known to hold the state and
    debug topics; RunLoadError naming the file otherwise."""
    from ..recording.bag import BagError, bag_info
    try:
        info = bag_info(path)
    except BagError as exc:
        raise RunLoadError(str(exc)) from None
    if scenario is None:
        if not info.scenario:
            raise RunLoadError(f'{path}: the bag has no scenario in its remus_sim metadata '
                               'record (pass --scenario)')
        scenario = scenario_from_yaml_text(info.scenario, f'{path} (remus_sim scenario)')
    names = {t.name for t in info.topics}
    for topic in (STATE_NED, DEBUG):
        if topic.name not in names:
            raise RunLoadError(f'{path}: no {topic.name} topic ({topic.type}); recorded: '
                               f'{sorted(names)}')
    return scenario


def _widths(scenario: Scenario) -> tuple[int, int]:
    return ((len(STATE_NED3D_FIELDS), len(DEBUG3D_FIELDS)) if scenario.vertical
            else (len(STATE_NED_FIELDS), len(DEBUG_FIELDS)))


def _arrays(path: Path) -> Iterator[tuple[str, tuple[float, ...]]]:
    """(topic, values) of every state and debug message, in the bag's order."""
    from ..recording.bag import BagError, iter_raw
    try:
        for msg in iter_raw(path, [STATE_NED.name, DEBUG.name]):
            try:
                yield msg.topic, read_float64_array(msg.data)
            except CdrError as exc:
                raise RunLoadError(f'{path}: {msg.topic}: {exc}') from None
    except BagError as exc:
        raise RunLoadError(str(exc)) from None


def load_bag_run(path: Path, *, scenario: Scenario | None = None) -> Run:
    """The :class:`~.runbase.Run` recorded in the MCAP file ``path``; RunLoadError naming it."""
    scenario = bag_scenario(path, scenario)
    n_state, n_debug = _widths(scenario)
    taken = {STATE_NED.name: _Taken(n_state), DEBUG.name: _Taken(n_debug)}
    for topic, data in _arrays(path):
        taken[topic].add(data)
    s_ns, s_rows = taken[STATE_NED.name].last_per_stamp()
    d_ns, d_rows = taken[DEBUG.name].last_per_stamp()
    _, i_s, i_d = np.intersect1d(s_ns, d_ns, assume_unique=True, return_indices=True)
    if not i_s.size:
        raise RunLoadError(f'{path}: no state on {STATE_NED.name} has an answer on {DEBUG.name}')
    return _assemble(path, scenario, s_rows[i_s], d_rows[i_d])


class _Taken:
    """One topic's float arrays of the expected ``width`` as packed doubles (8 bytes a value, so
    a 10-hour bag's half million states stay about 30 MB: bench/bench_soak.py), with their stamps."""

    def __init__(self, width: int) -> None:
        self.width = width
        self.stamps = array('q')
        self.values = array('d')

    def add(self, data: Sequence[float]) -> None:
        if len(data) == self.width:
            self.stamps.append(stamp_ns(data[0]))
            self.values.extend(data)

    def last_per_stamp(self) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]:
        """The sorted stamps, each with the last message that carried it (a re-sent state)."""
        ns = np.frombuffer(self.stamps, dtype=np.int64)
        rows = np.frombuffer(self.values, dtype=np.float64).reshape(-1, self.width)
        unique, first_of_reversed = np.unique(ns[::-1], return_index=True)
        return unique, rows[len(ns) - 1 - first_of_reversed]


class LateMessage(Exception):
    """:func:`iter_joined` met a message for a stamp it had already given out or dropped."""


def iter_joined(path: Path, scenario: Scenario, *, block: int = 8192, window: int = 1024
                ) -> Iterator[tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]:
    """:func:`load_bag_run`'s join, streamed: ``(states, answers)`` blocks, shapes (k, state
    width) and (k, debug width), of the states that have an answer, in stamp order, each stamp
    with the last message that carried it. A stamp is final once a message ``window`` steps
    newer came; a block has ``block`` rows (the last one fewer; a bag with fewer rows, one block).
    RunLoadError as load_bag_run; :class:`LateMessage` if the bag has a message for a final stamp."""
    n_state, n_debug = _widths(scenario)
    pending: dict[str, dict[int, tuple[float, ...]]] = {STATE_NED.name: {}, DEBUG.name: {}}
    width = {STATE_NED.name: n_state, DEBUG.name: n_debug}
    window_ns = stamp_ns(window * scenario.dt)
    final, newest, since = -1, -1, 0
    out: tuple[list[tuple[float, ...]], list[tuple[float, ...]]] = ([], [])
    given = 0
    for topic, data in _arrays(path):
        if len(data) != width[topic]:
            continue
        ns = stamp_ns(data[0])
        if ns <= final:
            raise LateMessage(f'{path}: {topic} t={data[0]} s came after later stamps were final')
        pending[topic][ns] = data
        newest, since = max(newest, ns), since + 1
        if since >= block and newest - window_ns > final:
            since, final = 0, newest - window_ns
            _take(pending, final, out)
            while len(out[0]) >= block:
                given += block
                yield _block(out, block)
    _take(pending, newest, out)
    while out[0]:
        given += min(block, len(out[0]))
        yield _block(out, block)
    if not given:
        raise RunLoadError(f'{path}: no state on {STATE_NED.name} has an answer on {DEBUG.name}')


def _take(pending: dict[str, dict[int, tuple[float, ...]]], upto: int,
          out: tuple[list[tuple[float, ...]], list[tuple[float, ...]]]) -> None:
    """Move the rows of the stamps <= ``upto`` that have both messages to ``out`` (stamp
    order) and forget the rest of them."""
    states, answers = pending[STATE_NED.name], pending[DEBUG.name]
    for ns in sorted(k for k in states if k <= upto):
        state = states.pop(ns)
        answer = answers.pop(ns, None)
        if answer is not None:
            out[0].append(state)
            out[1].append(answer)
    for ns in [k for k in answers if k <= upto]:
        del answers[ns]


def _block(out: tuple[list[tuple[float, ...]], list[tuple[float, ...]]], block: int
           ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The first ``block`` rows of ``out`` as arrays, removed from it."""
    s = np.array(out[0][:block], dtype=np.float64)
    d = np.array(out[1][:block], dtype=np.float64)
    del out[0][:block], out[1][:block]
    return s, d


def realtime_health(path: Path) -> dict[str, Any] | None:
    """The realtime health of a recorded realtime run: the last ``/diagnostics`` status the
    dynamics published (``contract.HEALTH_STATUS``), as its summary; None if the bag has none
    (a lockstep run, or a recording without ``/diagnostics``)."""
    from ..recording.bag import BagError, bag_info, iter_raw
    last = None
    try:
        if DIAGNOSTICS.name not in {t.name for t in bag_info(path).topics}:
            return None
        for msg in iter_raw(path, [DIAGNOSTICS.name]):
            try:
                _, statuses = read_diagnostic_array(msg.data)
            except CdrError as exc:
                raise RunLoadError(f'{path}: {msg.topic}: {exc}') from None
            last = next((s for s in statuses if s.name == HEALTH_STATUS), last)
    except BagError as exc:
        raise RunLoadError(str(exc)) from None
    return None if last is None else unflat(last.values)


def _assemble(path: Path, scenario: Scenario, states: npt.ArrayLike, answers: npt.ArrayLike) -> Run:
    s = np.array(states, dtype=np.float64)
    d = np.array(answers, dtype=np.float64)
    if scenario.vertical:
        table = table3d_from_messages(s, d, scenario.vehicle.fins, scenario.dt)
        cols = {name: table[:, i] for i, name in enumerate(COLUMNS3D)}
        dc = {name: d[:, i] for i, name in enumerate(DEBUG3D_FIELDS)}
    else:
        sc = {name: s[:, i] for i, name in enumerate(STATE_NED_FIELDS)}
        dc = {name: d[:, i] for i, name in enumerate(DEBUG_FIELDS)}
        cols = {name: (sc[name] if name in sc else dc[name]) for name in COLUMNS}
    for extra in ('sigma', 'psi_track', 'nearest_contact'):
        cols[extra] = dc[extra]
    reached = tuple((int(w), float(t)) for w, t, r in zip(dc['waypoint'], dc['t'], dc['reached'])
                    if r != 0.0)
    completed = bool(np.any(dc['complete'] != 0.0)) or (
        bool(reached) and reached[-1][0] == len(scenario.waypoints) - 1)
    return Run(scenario, cols, reached, completed, str(path))

