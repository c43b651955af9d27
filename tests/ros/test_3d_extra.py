"""3-D runs (issue 11) outside lockstep equality: replay of a 3-D bag into live nodes, realtime.

A recorded lockstep run of ``data/short_dive3d.yaml`` (a flat seabed in every ping, a box
climbed over, a speed leg, lagged fins) is replayed, as ``remus-sim replay --wait-for`` drives a
node under test, into a fresh ``remus-autopilot`` (and into a fresh ``remus-sonar`` feeding it):
the replayed autopilot must give the recorded rudder, stern-plane and speed commands bit for
bit, and a changed depth gain must show. A realtime run must complete with the 3-D metrics.
"""
from __future__ import annotations

import json
import signal
import subprocess
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import TwistStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState, PointCloud2

import remus_msgs_py.contract as c
from remus_mission.recording.bag import iter_raw
from remus_mission.results import read_csv
from remus_mission.runner3d import COLUMNS3D, compile_scenario3d, run3d
from remus_mission.scenario import load_scenario
from remus_msgs_py.ros.convert3d import state3d_from_ned_cdr

from .conftest import BIN, DATA, local_json, ros_env, run_sim

SCENARIO = DATA / 'short_dive3d.yaml'
COMMANDS: dict[str, tuple[type, Callable[[Any], float]]] = {
    c.RUDDER.name: (JointState, lambda m: m.position[0]),
    c.STERN_PLANE.name: (JointState, lambda m: m.position[0]),
    c.SPEED_COMMAND.name: (TwistStamped, lambda m: m.twist.linear.x),
}
"""The autopilot's three 3-D answers and the value each carries (rad, rad, m/s)."""
STATE_INPUTS = (c.CLOCK.name, c.STATE_NED.name, c.PATH.name)
AUTOPILOT_INPUTS = (*STATE_INPUTS, c.POINTS.name)


@pytest.fixture(scope='module')
def dive_run(tmp_path_factory) -> Path:
    """A recorded lockstep run of the short 3-D scenario (its run folder)."""
    run_dir = tmp_path_factory.mktemp('runs') / 'dive'
    proc = run_sim(['run', str(SCENARIO), '--json', '--run-dir', str(run_dir)])
    assert proc.returncode == 0, proc.stderr
    return run_dir


def _stamp(msg: Any) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def commands(bag: Path) -> dict[str, dict[int, float]]:
    """Per command topic: value per answered stamp (a repeated answer must repeat the value)."""
    out: dict[str, dict[int, float]] = {}
    for topic, (cls, value) in COMMANDS.items():
        got: dict[int, float] = {}
        for m in iter_raw(bag, [topic]):
            msg = deserialize_message(m.data, cls)
            assert got.setdefault(_stamp(msg), value(msg)) == value(msg), topic
        out[topic] = got
    return out


def clouds(bag: Path) -> dict[int, tuple[tuple, bytes]]:
    """Per stamp: the cloud's layout and the bytes of its fields, point by point. The bytes
    after the last field (the 3-D point's 3 padding bytes, 37-39 of 40) are left out: the
    sonar does not write them (see the report of issue 11's replay test)."""
    out: dict[int, tuple[tuple, bytes]] = {}
    for m in iter_raw(bag, [c.POINTS.name]):
        msg = deserialize_message(m.data, PointCloud2)
        fields = tuple((f.name, f.offset, f.datatype, f.count) for f in msg.fields)
        used = max(f.offset + {2: 1, 7: 4, 8: 8}[f.datatype] * f.count for f in msg.fields)
        points = np.frombuffer(bytes(msg.data), np.uint8).reshape(-1, msg.point_step)
        value = ((msg.height, msg.width, msg.point_step, fields), points[:, :used].tobytes())
        assert out.setdefault(_stamp(msg), value) == value
    return out


def _start(argv: list[str], domain: int) -> subprocess.Popen[str]:
    return subprocess.Popen(argv, env=ros_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _stop(proc: subprocess.Popen[str]) -> tuple[int, str]:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        return -9, err
    return proc.returncode, err


def replay_into(run_dir: Path, out: Path, domain: int, nodes: dict[str, list[str]],
                inputs: tuple[str, ...], recorded: tuple[str, ...]) -> None:
    """Start ``nodes`` (executable -> extra ROS arguments) with the run's parameter files and a
    recorder of ``recorded`` into ``out``, then replay ``inputs`` of the run's bag, waiting for
    the rudder (the autopilot publishes it last of its three answers) after each state."""
    procs = [_start([str(BIN / f'remus-{node}'), '--ros-args', '--params-file',
                     str(run_dir / f'{node}.params.yaml'), *args], domain)
             for node, args in nodes.items()]
    procs.append(_start([str(BIN / 'remus-recorder'), '--ros-args', '-p', f'output:={out}',
                         '-p', 'use_sim_time:=true', '-p', f'topics:={json.dumps(list(recorded))}'],
                        domain))
    try:
        proc = subprocess.run([str(BIN / 'remus-sim'), 'replay', str(run_dir / 'run.mcap'),
                               '--topics', *inputs, '--wait-for', c.RUDDER.name, '--rate', '0'],
                              env=ros_env(domain), capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr
    finally:
        stopped = [_stop(p) for p in reversed(procs)]
    for rc, err in stopped:
        assert rc == 0, err


def test_the_recorded_3d_run_carries_13_value_states_and_all_three_commands(dive_run):
    copies = [state3d_from_ned_cdr(m.data) for m in iter_raw(dive_run / 'run.mcap', [c.STATE_NED.name])]
    states = dict(copies)  # a state the dynamics re-sent (an answer was slow) is in the bag twice
    assert all(states[t] == x for t, x in copies)
    mission = json.loads((dive_run / 'mission.json').read_text())
    assert len(states) == mission['states'] and all(len(x) == 12 for x in states.values())  # t + 12
    recorded = commands(dive_run / 'run.mcap')
    assert {len(v) for v in recorded.values()} == {len(states)}
    speeds = set(recorded[c.SPEED_COMMAND.name].values())
    assert len(speeds) == 2 and 1.2 in speeds  # cruise, then the second leg's 1.2 m/s
    assert len(set(recorded[c.STERN_PLANE.name].values())) > len(states) // 2  # the depth law acts


def test_replaying_a_3d_bag_into_a_fresh_autopilot_reproduces_rudder_stern_plane_and_speed(
        tmp_path, dive_run, domain):
    recorded = commands(dive_run / 'run.mcap')
    replay_into(dive_run, tmp_path / 'same.mcap', domain, {'autopilot': []}, AUTOPILOT_INPUTS,
                tuple(COMMANDS))
    assert commands(tmp_path / 'same.mcap') == recorded  # every stamp, every double, bit for bit


def test_a_changed_depth_gain_shows_in_the_replayed_stern_plane(tmp_path, dive_run, domain):
    """The comparison above can fail: the same replay into an autopilot with another depth law
    switching gain answers every state, with other stern-plane commands."""
    recorded = commands(dive_run / 'run.mcap')
    replay_into(dive_run, tmp_path / 'changed.mcap', domain,
                {'autopilot': ['-p', 'autopilot.depth.eta:=0.8']}, AUTOPILOT_INPUTS,
                tuple(COMMANDS))
    changed = commands(tmp_path / 'changed.mcap')
    stern = c.STERN_PLANE.name
    assert changed[stern].keys() == recorded[stern].keys() and changed[stern] != recorded[stern]


def test_replaying_only_the_states_into_a_fresh_sonar_and_autopilot_reproduces_clouds_and_commands(
        tmp_path, dive_run, domain):
    """The sonar under test answers each replayed 3-D state with its ping (seabed and box
    returns with elevation), the autopilot answers that: both as recorded."""
    recorded = commands(dive_run / 'run.mcap')
    replay_into(dive_run, tmp_path / 'chain.mcap', domain, {'sonar': [], 'autopilot': []},
                STATE_INPUTS, (*COMMANDS, c.POINTS.name))
    got, want = clouds(tmp_path / 'chain.mcap'), clouds(dive_run / 'run.mcap')
    assert got == want and any(len(points) for _, points in want.values())
    assert commands(tmp_path / 'chain.mcap') == recorded


REALTIME_RATE = '5'
"""5x, not the 20x the issue's example uses: at 20x (3.1 ms a step) on the shared 2-core machine
two runs of three held the stern-plane command for up to 12 steps, the pitch loop then ran away
(theta past 180 deg in the linear diving model) and one of them died writing NaN into the CSV's
integer ``decision`` column. At 5x (12.5 ms a step) the 3-D step's 1-2 ms fits under load."""


def test_a_realtime_3d_run_completes_with_the_3d_metrics(tmp_path):
    """Realtime holds a late command for a step (zero-order hold), so the run is not local's
    to the bit; its 3-D metrics must be there, per leg where they are, and near local's (held
    commands at 20x moved them by 2e-4 m and 6e-5 rad here: the tolerances are far wider)."""
    proc = run_sim(['run', str(SCENARIO), '--mode', 'realtime', '--rate', REALTIME_RATE,
                    '--no-record', '--json', '--run-dir', str(tmp_path / 'rt')])
    assert proc.returncode == 0, proc.stderr
    got, local = json.loads(proc.stdout), local_json(str(SCENARIO))
    assert got['vertical'] is True and got['completed'] is True
    assert got['realtime']['steps'] > 0 and got['realtime']['dropped_commands'] == 0
    assert len(got['depth_error_max']) == len(local['depth_error_max']) == 2
    np.testing.assert_allclose(got['depth_error_max'], local['depth_error_max'], atol=0.1)
    assert got['min_altitude'] == pytest.approx(local['min_altitude'], abs=0.1)
    assert got['max_pitch'] == pytest.approx(local['max_pitch'], abs=0.02)  # rad
    assert got['mission_time'] == pytest.approx(local['mission_time'], abs=1.0)


def test_a_binding_stern_plane_limit_is_applied_by_the_nodes_as_by_local(tmp_path):
    """A fin limit whose default is null reaches the dynamics node (declare_mapping keeps None
    leaves): it once ran without it, and a limit the laws reach bound only in local."""
    data = yaml.safe_load(SCENARIO.read_text())
    data['vehicle']['fins']['stern']['limit'] = 0.17  # rad, below the depth law's 13.6 deg
    path = tmp_path / 'short_dive3d_limited.yaml'
    path.write_text(yaml.safe_dump(data))
    proc = run_sim(['run', str(path), '--json', '--no-record', '--run-dir', str(tmp_path / 'run')])
    assert proc.returncode == 0, proc.stderr
    log = run3d(compile_scenario3d(load_scenario(path)))
    assert np.abs(log.data[:, COLUMNS3D.index('stern_plane')]).max() > 0.17  # the limit binds
    cols = read_csv(tmp_path / 'run' / 'trajectory.csv')
    np.testing.assert_array_equal(np.column_stack([cols[k] for k in COLUMNS3D]), log.data)
