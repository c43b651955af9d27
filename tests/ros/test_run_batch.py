"""remus-sim run-batch: many runs through the real node suite, K at a time, as batch rows.

Each run is a ``remus-sim run`` of its own (own ROS domain and CPU, own folder); the rows are
``batch``'s, computed from each run's trajectory with the batch's metric functions, so they
equal ``batch``'s rows for the same fields (floats to the batch core's round-off against the
scalar runner, docs/run-batch.md) and agree with ``local``'s summaries. A foreign
autopilot written here with plain rclpy flies runs in place of remus-autopilot; one that exits
at once fails its row and the batch goes on.
"""
from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import sys
from pathlib import Path

import pytest

from remus_mission.analysis.batch import make_plan
from remus_mission.analysis.fields import FieldSpec
from remus_mission.analysis.run_batch import clamp_jobs, fields_jobs, row_from_run
from remus_mission.cli import main
from remus_mission.runner import COLUMNS, compile_scenario, run
from remus_mission.scenario import builtin_scenarios, load_scenario

from .conftest import DATA, assert_no_orphans, run_sim

EXACT = ('completed', 'collision', 'mission_time', 'duration', 'rudder_reversals',
         'rudder_reversals_deadband', 'saturated_fraction', 'psi_oa_max_deg',
         'psi_oa_active_fraction')
"""Row columns whose definition is local's summary key of the same name, to the bit."""
FLOATS = ('mission_time', 'duration', 'clearance', 'saturated_fraction', 'psi_oa_max_deg',
          'psi_oa_active_fraction', 'path_length')

FOREIGN = '''
"""A foreign autopilot in plain rclpy: steer for the last waypoint, 5 deg more to port when the
sonar sees anything; answers every state with a rudder stamped like it (lockstep)."""
import math, os, sys
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState, PointCloud2
from remus_msgs_py import contract as c


def qos(spec):
    return QoSProfile(depth=spec.depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL
                      if spec.durability == 'transient_local' else DurabilityPolicy.VOLATILE)


class Foreign(Node):
    def __init__(self):
        super().__init__('foreign_autopilot')
        self.goal, self.seen, self.contacts, self.answered = None, False, 0, 0
        self.pub = self.create_publisher(JointState, c.RUDDER.name, qos(c.RUDDER.qos))
        self.create_subscription(Path, c.PATH.name, self.on_path, qos(c.PATH.qos))
        self.create_subscription(PointCloud2, c.POINTS.name, self.on_points, qos(c.POINTS.qos))
        self.create_subscription(Odometry, c.STATE.name, self.on_state, qos(c.STATE.qos))

    def on_path(self, msg):
        p = msg.poses[-1].pose.position
        self.goal = (p.x, p.y)

    def on_points(self, msg):
        self.contacts += 1
        self.seen = msg.width > 0

    def on_state(self, msg):
        if self.goal is None:
            return
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        want = math.atan2(self.goal[1] - p.y, self.goal[0] - p.x) + (0.09 if self.seen else 0.0)
        err = math.atan2(math.sin(want - yaw), math.cos(want - yaw))
        out = JointState()
        out.header.stamp = msg.header.stamp
        out.name = [c.RUDDER_JOINT]
        out.position = [max(-0.15, min(0.15, err - msg.twist.twist.angular.z))]
        self.pub.publish(out)
        self.answered += 1


rclpy.init(args=sys.argv)
node = None
try:
    node = Foreign()
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
finally:
    if node is not None:
        with open(os.path.join(os.environ['REMUS_SIM_RUN_DIR'], 'foreign.json'), 'w') as f:
            f.write('{"answered": %d, "contacts": %d, "domain": "%s"}'
                    % (node.answered, node.contacts, os.environ['ROS_DOMAIN_ID']))
        node.destroy_node()
    rclpy.try_shutdown()
'''


def _local(name: str) -> dict:
    """``remus-sim local NAME --json``'s summary, in this process (as the CLI prints it)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(['local', name, '--json']) in (0, 1)
    return json.loads(out.getvalue())


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline='', encoding='utf-8') as fh:
        return list(csv.DictReader(fh))


def _run_dirs(root: Path) -> list[Path]:
    return sorted(p for p in root.iterdir() if p.is_dir())


def _foreign(tmp_path: Path) -> str:
    script = tmp_path / 'foreign_autopilot.py'
    script.write_text(FOREIGN, encoding='utf-8')
    return f'{sys.executable} {script}'


def test_jobs_are_clamped_to_the_free_cpus_and_at_least_one():
    assert clamp_jobs(2, 2) == (2, None)
    jobs, note = clamp_jobs(5, 2)
    assert jobs == 2 and '--jobs 5 is more than the 2 CPU(s)' in note
    assert clamp_jobs(3, 0)[0] == 1


def test_the_planar_builtins_through_the_suite_two_at_a_time_give_the_local_summaries(tmp_path):
    names = [n for n, p in builtin_scenarios().items() if not load_scenario(p).vertical]
    assert len(names) >= 9 and 'crossing_contact' in names, names  # moving obstacles too
    out, root = tmp_path / 'rows.csv', tmp_path / 'runs'
    proc = run_sim(['run-batch', *names, '--jobs', '2', '--out', str(out), '--run-dir', str(root),
                    '--json'], timeout=400)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc['runs'] == len(names) and [c['params'] for c in doc['combinations']] == [{'scenario': n} for n in names]
    rows = _rows(out)
    assert [r['scenario'] for r in rows] == names and all(r['error'] == '' for r in rows)
    for name, row, run_dir in zip(names, rows, _run_dirs(root)):
        local = _local(name)
        summary = json.loads((run_dir / 'summary.json').read_text())
        assert {k: v for k, v in summary.items() if k != 'run'} == local, name  # the run itself
        for key in EXACT:  # the row against local's summary, as the CSV writes it
            want = local[key]
            text = (str(want).lower() if isinstance(want, bool) else str(want) if isinstance(want, int)
                    else 'nan' if want is None else repr(float(want)))
            assert row[key] == text, (name, key)
        assert row['outcome'] == ('collision' if local['collision'] else
                                  'success' if local['completed'] else 'timeout')
        assert int(row['waypoints_reached']) == len(local['waypoints'])
        assert math.isclose(float(row['path_length']), local['path_length'], rel_tol=1e-12)
        # batch's clearance is at the states, local's along the track between them (metrics.py)
        assert 0.0 <= float(row['clearance']) - local['min_clearance'] <= 2e-3, name
        assert_no_orphans(run_dir)
    results = [json.loads((d / 'batch_result.json').read_text()) for d in _run_dirs(root)]
    assert all(r['ok'] and 1 <= r['domain_id'] <= 100 for r in results)


def test_random_fields_through_the_suite_equal_the_batch_rows(tmp_path):
    base = str(DATA / 'short_obstacle.yaml')
    ours, theirs, root = tmp_path / 'suite.csv', tmp_path / 'batch.csv', tmp_path / 'runs'
    proc = run_sim(['run-batch', base, '--fields', '4', '--seed', '5', '--jobs', '2',
                    '--out', str(ours), '--run-dir', str(root)])
    assert proc.returncode == 0, proc.stderr
    assert 'runs' in proc.stdout and 'success' in proc.stdout  # batch's summary table
    proc = run_sim(['batch', base, '--runs', '4', '--seed', '5', '--out', str(theirs), '--no-progress'])
    assert proc.returncode == 0, proc.stderr
    a, b = _rows(ours), _rows(theirs)
    assert list(a[0])[:-1] == list(b[0]) and list(a[0])[-1] == 'error'  # batch's columns, then error
    assert {r['clusters'] for r in b} != {'1'}  # the random fields, not the file's one cluster
    for mine, core in zip(a, b):
        for key in core:
            if key in FLOATS:  # the batch core's trajectory is the runner's to round-off only
                assert math.isclose(float(mine[key]), float(core[key]), rel_tol=1e-12), key
            else:
                assert mine[key] == core[key], key
    # ... while the suite is the scalar runner to the bit, and so is its row: our row arithmetic
    # is exact; a last-digit difference from batch's row is the batch core's trajectory
    plan = make_plan(load_scenario(base), [], FieldSpec(), runs=4, seed=5)
    for job, mine in zip(fields_jobs(plan), a):
        log = run(compile_scenario(job.scenario))
        cols = {c: log.data[:, i] for i, c in enumerate(COLUMNS)}
        row = row_from_run(job, cols, {'completed': log.completed, 'reached': log.reached})
        assert {k: mine[k] for k in FLOATS} == {k: repr(row[k]) for k in FLOATS}
    for d in _run_dirs(root):
        assert_no_orphans(d)


def test_a_foreign_autopilot_command_flies_each_run_on_that_runs_domain(tmp_path):
    out, root = tmp_path / 'rows.csv', tmp_path / 'runs'
    proc = run_sim(['run-batch', str(DATA / 'short_obstacle.yaml'), str(DATA / 'short_straight.yaml'),
                    '--jobs', '2', '--autopilot-cmd', _foreign(tmp_path), '--out', str(out),
                    '--run-dir', str(root)])
    assert proc.returncode == 0, proc.stderr
    rows = _rows(out)
    assert [r['outcome'] for r in rows] == ['success', 'success'], rows
    for row, run_dir in zip(rows, _run_dirs(root)):
        result = json.loads((run_dir / 'batch_result.json').read_text())
        seen = json.loads((run_dir / 'foreign.json').read_text())
        assert seen['domain'] == str(result['domain_id'])  # started with that run's domain
        assert seen['answered'] >= int(row['steps']) - 1  # it answered every state
        assert seen['contacts'] > 0  # and heard the sonar
        assert 'autopilot' not in result['exit_codes'] and result['exit_codes']['autopilot_cmd'] == 0
        assert_no_orphans(run_dir)
    # not remus-autopilot: the avoidance term psi_oa it would log is absent (all zero)
    assert [r['psi_oa_max_deg'] for r in rows] == ['0.0', '0.0']


def test_an_autopilot_command_that_exits_at_once_fails_its_row_and_the_batch_goes_on(tmp_path):
    out, root = tmp_path / 'rows.csv', tmp_path / 'runs'
    cmd = f'case "$REMUS_SIM_RUN_DIR" in *0000-*) exit 3;; esac; exec {_foreign(tmp_path)}'
    proc = run_sim(['run-batch', str(DATA / 'short_straight.yaml'), str(DATA / 'short_straight.yaml'),
                    '--jobs', '99', '--autopilot-cmd', cmd, '--out', str(out), '--run-dir', str(root)])
    assert proc.returncode == 3, proc.stderr
    assert '--jobs 99 is more than the' in proc.stderr and 'suite(s) at a time' in proc.stderr
    failed, ok = _rows(out)
    assert failed['outcome'] == 'failed' and failed['completed'] == 'false'
    assert failed['error'] == 'autopilot_cmd exited with code 3 before the mission ended', failed
    assert failed['clearance'] == 'nan' and failed['steps'] == 'nan'
    assert ok['outcome'] == 'success' and ok['error'] == ''
    assert 'run 0 failed: autopilot_cmd exited with code 3' in proc.stdout
    for d in _run_dirs(root):
        assert_no_orphans(d)


@pytest.mark.parametrize('args, message', [
    (['--sweep', 'autopilot.guidance.look_ahead=[4,8]'], '--sweep needs --fields N'),
    (['--jobs', '0'], '--jobs must be >= 1, got 0'),
    (['--fields', '2', 'appendix_a', 'figure_eight'], '--fields takes one base scenario, got 2'),
    (['seamount_crossing'], '3-D scenarios are not supported by remus-sim run-batch'),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message):
    proc = run_sim(['run-batch', *args, '--out', str(tmp_path / 'rows.csv'),
                    '--run-dir', str(tmp_path / 'runs')], timeout=60)
    assert proc.returncode == 2 and proc.stderr.count('\n') == 1, proc.stderr
    assert message in proc.stderr, proc.stderr
    assert not (tmp_path / 'rows.csv').exists()


