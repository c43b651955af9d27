"""The metrics folded chunk by chunk (``remus_mission.analysis.metrics_fold``, what ``remus-sim
metrics`` of a bag streams) equal ``compute_metrics`` of the whole columns bit for bit, whatever
the chunk size: a run in one chunk, in a few and in many, with avoidance, a moving obstacle, a
collision and degenerate runs of one and two rows."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from remus_mission.analysis.metrics_fold import MetricsFold
from remus_mission.metrics import RunMetrics, compute_metrics
from remus_mission.results import metrics_track
from remus_mission.runner import COLUMNS, compile_scenario, run
from remus_mission.scenario import find_scenario, load_scenario

_ARGS = ('t', 'north', 'east', 'psi', 'rudder', 'psi_oa', 'waypoint')


def _run(name: str, **overrides: object) -> tuple[object, dict[str, np.ndarray], object]:
    s = load_scenario(find_scenario(name), overrides or None)
    log = run(compile_scenario(s))
    cols = {c: log.data[:, i] for i, c in enumerate(COLUMNS)}
    return s, cols, log


def _folded(track: object, cols: dict[str, np.ndarray], sizes: list[int], reached: tuple,
            completed: bool) -> RunMetrics:
    fold = MetricsFold(track)
    start, i = 0, 0
    n = len(cols['t'])
    while start < n:
        stop = min(n, start + sizes[i % len(sizes)])
        fold.add(*(cols[a][start:stop] for a in _ARGS))
        start, i = stop, i + 1
    return fold.result(reached, completed)


def _same(a: RunMetrics, b: RunMetrics) -> None:
    """Field by field, floats compared by their bits (NaN equal to NaN)."""
    for f in dataclasses.fields(RunMetrics):
        x, y = getattr(a, f.name), getattr(b, f.name)
        assert repr(x) == repr(y), (f.name, x, y)


@pytest.mark.parametrize('name', ['appendix_a', 'crossing_contact', 'single_point_on_path'])
@pytest.mark.parametrize('sizes', [[10 ** 7], [4096], [1000, 7, 2, 333], [2], [3, 1]])
def test_the_folded_metrics_equal_the_whole_run_s_to_the_bit(name, sizes):
    s, cols, log = _run(name)
    track = metrics_track(s)
    want = compute_metrics(track, *(cols[a] for a in _ARGS), log.reached, log.completed)
    got = _folded(track, cols, sizes, log.reached, log.completed)
    _same(got, want)
    if name == 'appendix_a':
        assert want.psi_oa_episodes > 0 and want.rudder_reversals > 0 and want.saturated_time > 0
    if name == 'crossing_contact':
        assert want.cpa  # the moving obstacle's closest approach is folded too


def test_a_collision_and_nan_rudder_fold_as_the_whole_run():
    s, cols, log = _run('single_point_on_path')
    cols = dict(cols)
    cols['rudder'] = cols['rudder'].copy()
    cols['rudder'][100:110] = np.nan  # rows with no command
    cols['psi_oa'] = cols['psi_oa'].copy()
    cols['psi_oa'][500] = np.nan
    track = metrics_track(s)
    hit = np.array([[cols['north'][300] + 0.1, cols['east'][300]]])  # a point the hull passes over
    track = dataclasses.replace(track, obstacle_points=track.obstacle_points + (hit,),
                                obstacle_names=track.obstacle_names + ('hit',))
    want = compute_metrics(track, *(cols[a] for a in _ARGS), log.reached, log.completed)
    assert want.collision and want.nearest_obstacle == 'hit' 
    for sizes in ([50], [499, 2, 1], [10 ** 6]):
        _same(_folded(track, cols, sizes, log.reached, log.completed), want)


@pytest.mark.parametrize('n', [1, 2, 3])
def test_runs_of_one_two_and_three_rows_fold_as_the_whole_run(n):
    s, cols, log = _run('appendix_a')
    short = {c: v[:n] for c, v in cols.items()}
    track = metrics_track(s)
    want = compute_metrics(track, *(short[a] for a in _ARGS), (), False)
    _same(_folded(track, short, [max(n - 1, 2) if n > 1 else 1], (), False), want)


def _bag(path, s, log, *, resend_every: int = 0, answer_first: bool = False, late: bool = False,
         unanswered: tuple[int, ...] = ()) -> None:
    """An in-process run written as a bag of the two contract topics the metrics read: each
    state, then its answer (or the answer first), re-sent states, states without an answer and,
    with ``late``, one repeat of an early state at the very end."""
    from remus_mission.recording.bag import BagWriter
    from remus_mission.scenario import resolved_mapping
    from remus_msgs_py import contract as c
    from remus_msgs_py.cdr import float64_array
    import yaml
    col = {name: i for i, name in enumerate(COLUMNS)}
    hits = {round(t / s.dt) for _, t in log.reached}
    with BagWriter(path, scenario_yaml=yaml.safe_dump(resolved_mapping(s))) as w:
        for topic in (c.STATE_NED, c.DEBUG):
            w.add_topic(topic.name, topic.type, definition='', type_hash='')
        for i, row in enumerate(log.data):
            state = float64_array([row[col[k]] for k in c.STATE_NED_FIELDS])
            debug = dict.fromkeys(c.DEBUG_FIELDS, 0.0)
            debug.update({k: row[col[k]] for k in ('t', 'rudder', 'psi_oa', 'waypoint')})
            debug['reached'] = float(i in hits)
            answer = float64_array([debug[k] for k in c.DEBUG_FIELDS])
            ns = c.stamp_ns(row[0])
            msgs = [(c.STATE_NED.name, state)] + ([] if i in unanswered else [(c.DEBUG.name, answer)])
            for topic, data in (msgs[::-1] if answer_first else msgs):
                w.write(topic, data, ns)
            if resend_every and i % resend_every == 0:
                w.write(c.STATE_NED.name, state, ns + 1)
        if late:
            w.write(c.STATE_NED.name, float64_array([log.data[5, col[k]] for k in c.STATE_NED_FIELDS]),
                    c.stamp_ns(log.data[-1, 0]) + 1)


@pytest.mark.parametrize('kind', ['plain', 'resent', 'answer_first', 'unanswered', 'late'])
def test_a_bag_streamed_in_blocks_gives_the_metrics_of_the_bag_read_whole(tmp_path, kind):
    from remus_mission.analysis.bagmetrics import stream_bag_metrics
    from remus_mission.analysis.bagrun import LateMessage, iter_joined
    from remus_mission.analysis.runs import load_run, run_metrics
    s, _, log = _run('appendix_a')
    bag = tmp_path / 'run.mcap'
    _bag(bag, s, log, resend_every=7 if kind == 'resent' else 0, answer_first=kind == 'answer_first',
         late=kind == 'late', unanswered=(0, 50, 51, 3000) if kind == 'unanswered' else ())
    whole = load_run(bag)
    want = run_metrics(whole)
    for block in (250, 10 ** 7):  # many blocks (tiny ones: the fold tests above), and one
        run, got = stream_bag_metrics(bag, s, block=block)
        assert repr(got) == repr(want), (kind, block)
        assert (run.reached, run.completed) == (whole.reached, whole.completed)
    if kind == 'late':  # the stream noticed, and the bag was read whole instead
        with pytest.raises(LateMessage, match='came after later stamps were final'):
            for _ in iter_joined(bag, s, block=100):
                pass
    else:
        rows = sum(len(st) for st, _ in iter_joined(bag, s, block=100))
        assert rows == len(whole['t']) == len(log.data) - (4 if kind == 'unanswered' else 0)


def test_a_long_random_run_folds_to_the_bit_where_chunked_sums_would_not():
    """100 000 rows of a random walk: summed a chunk at a time, the path length would differ
    in its last bits from numpy's pairwise sum; the fold keeps the terms and does not."""
    s, _, _ = _run('single_point_on_path')
    rng = np.random.default_rng(13)
    n = 100_000
    track = metrics_track(s)
    cols = {'t': np.arange(n) * s.dt, 'north': np.cumsum(rng.normal(0, 0.1, n)),
            'east': np.cumsum(rng.normal(0, 0.1, n)), 'psi': rng.uniform(-4, 4, n),
            'rudder': rng.uniform(-1.2, 1.2, n) * track.rudder_limit,
            'psi_oa': np.where(rng.random(n) < 0.3, rng.normal(0, 0.2, n), 0.0),
            'waypoint': np.minimum(np.arange(n) // 9000, len(track.waypoints) - 1).astype(float)}
    want = compute_metrics(track, *(cols[a] for a in _ARGS), (), False)
    pos = np.column_stack([cols['north'], cols['east']])
    h = np.hypot(*np.diff(pos, axis=0).T)
    assert sum(h[i:i + 4096].sum() for i in range(0, len(h), 4096)) != want.path_length
    _same(_folded(track, cols, [4096], (), False), want)
    _same(_folded(track, cols, [777, 5000], (), False), want)
