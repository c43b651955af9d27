"""Runs read back from disk give the metrics of the run that wrote them."""
import math

import numpy as np
import pytest

from remus_mission.analysis.runs import RunLoadError, load_run, run_from_log, run_metrics, sidecar_path
from remus_mission.cli import main as cli
from remus_mission.results import summarize
from remus_mission.runner import COLUMNS
from remus_msgs_py.contract import DEBUG, DEBUG_FIELDS, STATE_NED, stamp_ns


def test_local_out_csv_round_trips_through_load_run(tmp_path, scenario_run):
    s, log = scenario_run('appendix_a', 'thesis')
    out = tmp_path / 'run.csv'
    assert cli(['local', 'appendix_a', '--mode', 'thesis', '--out', str(out)]) == 0
    assert sidecar_path(out).exists()
    run = load_run(out)
    np.testing.assert_array_equal(np.column_stack([run[c] for c in ('t', 'north', 'psi_oa')]),
                                  log.data[:, [0, 1, 7]])
    assert run.reached == log.reached and run.completed
    assert run_metrics(run) == summarize(s, log)


def test_a_csv_cut_short_is_not_completed(tmp_path):
    out = tmp_path / 'run.csv'
    cli(['local', 'single_point_on_path', '--out', str(out)])
    lines = out.read_text().splitlines()
    short = tmp_path / 'short.csv'
    short.write_text('\n'.join(lines[:2000]) + '\n')
    sidecar_path(short).write_text(sidecar_path(out).read_text())
    run = load_run(short)
    assert not run.completed and [w for w, _ in run.reached] == [0]


def test_a_csv_without_its_sidecar_needs_a_scenario(tmp_path, capsys):
    out = tmp_path / 'run.csv'
    cli(['local', 'single_point_on_path', '--out', str(out)])
    sidecar_path(out).unlink()
    with pytest.raises(RunLoadError, match='run.scenario.yaml'):
        load_run(out)
    assert cli(['metrics', str(out)]) == 2
    assert 'no scenario for this CSV' in capsys.readouterr().err
    assert cli(['metrics', str(out), '--scenario', 'single_point_on_path', '--json']) == 0


def test_unknown_run_files_are_a_clear_error(tmp_path):
    bad = tmp_path / 'run.txt'
    bad.write_text('x')
    with pytest.raises(RunLoadError, match='unknown run file type'):
        load_run(bad)
    with pytest.raises(RunLoadError, match='no such file'):
        load_run(tmp_path / 'missing.csv')


def test_local_out_refuses_to_overwrite_the_sidecar(tmp_path):
    out = tmp_path / 'run.csv'
    sidecar_path(out).write_text('keep me')
    assert cli(['local', 'single_point_on_path', '--out', str(out)]) == 2
    assert sidecar_path(out).read_text() == 'keep me'


def test_a_bag_with_the_contract_topics_reads_back_as_the_run(tmp_path, scenario_run):
    pytest.importorskip('mcap')
    serialization = pytest.importorskip('rclpy.serialization')
    std_msgs = pytest.importorskip('std_msgs.msg')
    import yaml

    from remus_mission.recording.bag import BagWriter
    from remus_mission.scenario import resolved_mapping
    s, log = scenario_run('single_point_on_path')
    path = tmp_path / 'run.mcap'
    reached = {t for _, t in log.reached}
    with BagWriter(path, scenario_yaml=yaml.safe_dump(resolved_mapping(s))) as bag:
        bag.add_topic(STATE_NED.name, STATE_NED.type)
        bag.add_topic(DEBUG.name, DEBUG.type)
        for k, row in enumerate(log.data):
            t = float(row[0])
            state = std_msgs.Float64MultiArray(data=[float(v) for v in row[:6]])
            last = k == len(log.data) - 1
            debug = dict(t=t, rudder=row[6], psi_oa=row[7], psi_track=0.0, cte=row[9],
                         heading_error=row[10], sigma=0.0, waypoint=row[8], in_window=row[11],
                         reached=float(t in reached), complete=float(last and log.completed),
                         nearest_contact=math.inf)
            answer = std_msgs.Float64MultiArray(data=[float(debug[f]) for f in DEBUG_FIELDS])
            bag.write(STATE_NED.name, serialization.serialize_message(state), stamp_ns(t))
            bag.write(DEBUG.name, serialization.serialize_message(answer), stamp_ns(t))
    run = load_run(path)
    assert run.reached == log.reached and run.completed
    assert run_metrics(run) == summarize(s, log)
    assert cli(['metrics', str(path), '--json']) == 0


def segment_distance(points, vertices):
    """Least distance [m] from each of ``points`` (k, 2) to the polyline ``vertices`` (n, 2),
    worked out here segment by segment (not by remus_mission.metrics)."""
    a, b = vertices[:-1], vertices[1:]
    best = np.full(len(points), np.inf)
    for k, p in enumerate(points):
        ab, ap = b - a, p - a
        f = np.clip(np.einsum('ij,ij->i', ap, ab) / np.maximum(np.einsum('ij,ij->i', ab, ab), 1e-300), 0, 1)
        best[k] = np.min(np.hypot(*(a + f[:, None] * ab - p).T))
    return best


def test_in_process_runs_wrap_the_log_without_copying_and_give_the_metrics_of_its_numbers(scenario_run):
    s, log = scenario_run('single_point_off_path')
    run = run_from_log(s, log)
    for i, name in enumerate(COLUMNS):
        assert np.shares_memory(run[name], log.data), name
        np.testing.assert_array_equal(run[name], log.data[:, i])
    assert (run.reached, run.completed, run.label) == (log.reached, log.completed, s.name)
    m = run_metrics(run)
    # every number below is worked out from the log here, not by remus_mission.metrics
    t, north, east = log.data[:, 0], log.data[:, 1], log.data[:, 2]
    rudder, psi_oa = log.data[:, 6], log.data[:, 7]
    assert m.completed and m.mission_time == log.reached[-1][1] and m.duration == t[-1] - t[0]
    assert m.waypoints == log.reached and m.waypoint_count == len(s.waypoints) == 4
    np.testing.assert_allclose(m.path_length, np.sum(np.hypot(np.diff(north), np.diff(east))), rtol=1e-12)
    track = np.column_stack([north, east])
    np.testing.assert_allclose(m.clearance, segment_distance(s.points, track), rtol=0, atol=1e-9)
    assert m.obstacles == ('point off path',) and m.min_clearance == m.clearance[0]
    k = int(np.argmax(np.abs(psi_oa)))
    np.testing.assert_allclose(m.psi_oa_max, abs(psi_oa[k]), rtol=0, atol=0)
    assert m.psi_oa_max_time == t[k] > 0.0
    signs = [1 if r > 0 else -1 for r in rudder if r != 0.0]
    assert m.rudder_reversals == sum(a != b for a, b in zip(signs, signs[1:]))
    limit = math.radians(s.autopilot.heading.rudder_limit_deg)
    np.testing.assert_allclose(m.saturated_fraction, np.mean(np.abs(rudder) >= limit * (1 - 1e-9)), rtol=1e-12)
    np.testing.assert_allclose(m.psi_oa_active_time, np.count_nonzero(psi_oa) * (t[1] - t[0]), rtol=1e-12)


def test_a_run_read_back_from_remus_sim_local_out_has_the_in_process_metrics(tmp_path, scenario_run):
    s, log = scenario_run('single_point_off_path')
    out = tmp_path / 'run.csv'
    assert cli(['local', 'single_point_off_path', '--out', str(out)]) == 0
    from_csv = run_metrics(load_run(out))  # events re-derived from the waypoint column, not the log
    assert from_csv == run_metrics(run_from_log(s, log))
    assert from_csv.waypoints == log.reached


def test_bags_are_decoded_without_ros_like_rclpy_decodes_them():
    serialization = pytest.importorskip('rclpy.serialization')
    std_msgs = pytest.importorskip('std_msgs.msg')
    from remus_msgs_py.cdr import read_float64_array  # what remus_mission.analysis.bagrun reads with
    cdr = serialization.serialize_message(std_msgs.Float64MultiArray(data=[1.5, -2.0, math.pi]))
    assert list(read_float64_array(cdr)) == [1.5, -2.0, math.pi]


def test_a_bags_messages_are_kept_packed_the_last_per_stamp_winning():
    """``metrics`` of a bag keeps each topic as packed doubles (bounded memory on a 10-hour bag,
    bench/bench_soak.py); a state sent twice (a re-send) counts once, its last copy."""
    from remus_mission.analysis.bagrun import _Taken
    taken = _Taken(3)
    for row in ([0.0625, 1.0, 1.0], [0.0, 2.0, 2.0], [0.0625, 3.0, 3.0], [0.125, 4.0], [0.125, 5.0, 5.0]):
        taken.add(row)  # the 2-value row is of another layout: not taken
    ns, rows = taken.last_per_stamp()
    assert ns.tolist() == [0, 62_500_000, 125_000_000]
    assert rows[:, 1].tolist() == [2.0, 3.0, 5.0]
