"""Live /tf where tf2_msgs is importable (issue 14, item 2). The PyPI wheels have no tf2_msgs,
so a stand-in package on PYTHONPATH supplies a TFMessage class that borrows another type's type
support: the bytes on the wire are remus_msgs_py.tf's TFMessage CDR (what a bag holds, which
two independent readers decode in tests/msgs/test_tf.py), and the listener decodes them. What
this cannot show is a real tf2_msgs type support matching them on the wire; the vendored type
description's hash equals upstream's (tests/msgs/test_tf.py)."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import remus_msgs_py.tf as tf

from .conftest import DATA, LiveRun, ros_env, trajectory

HERE = Path(__file__).parent
STAND_IN = "from std_msgs.msg import Header as TFMessage  # a stand-in type support (test only)\n"


def _stand_in(root: Path) -> Path:
    pkg = root / 'tf2_msgs'
    (pkg / 'msg').mkdir(parents=True)
    (pkg / '__init__.py').write_text('')
    (pkg / 'msg' / '__init__.py').write_text(STAND_IN)
    return root


def test_the_dynamics_publishes_tf_live_where_tf2_msgs_imports(tmp_path, monkeypatch):
    fake = _stand_in(tmp_path / 'fake')
    monkeypatch.setenv('PYTHONPATH', str(fake))
    run = LiveRun(['run', str(DATA / 'short_straight.yaml'), '--mode', 'realtime', '--rate', '8',
                   '--no-record', '--run-dir', str(tmp_path / 'run')])
    env = ros_env(run.domain())
    listener = subprocess.Popen([sys.executable, str(HERE / 'tf_listener.py')], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc = run.finish()
    assert proc.returncode == 0, proc.stderr
    time.sleep(0.2)
    listener.send_signal(signal.SIGINT)
    out, err = listener.communicate(timeout=30)
    assert listener.returncode == 0, err
    got = json.loads(out.strip().splitlines()[-1])

    assert [t[1:] for m in got[tf.TF_STATIC] for t in m] == [
        ['base_link', 'sonar', [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]]
    states = trajectory(tmp_path / 'run')  # t, north, east, psi, ... as the nodes ran
    by_ns = {round(row[0] * 1e9): row for row in states}
    live = [t for m in got[tf.TF] for t in m if t[0] in by_ns]  # realtime: the mission node may
    # have missed a state or two at the start (volatile), the listener the first ones
    assert len(live) > len(states) // 2, f'{len(live)} of {len(states)} states reached the listener'
    for ns, parent, child, translation, rotation in live:
        row = by_ns[ns]
        want = tf.map_to_base(ns, row[1], row[2], row[3])
        assert (parent, child) == ('map', 'base_link')
        assert translation == pytest.approx(list(want.translation), abs=1e-12)
        assert rotation == pytest.approx(list(want.rotation), abs=1e-12)


def test_without_tf2_msgs_nothing_is_published(tmp_path):
    from remus_msgs_py.ros.live_tf import live_tf, tf_message_type
    assert tf_message_type() is None  # the PyPI wheels: no tf2_msgs

    class NoPublishers:
        def create_publisher(self, *args):
            raise AssertionError('a tf publisher was created without tf2_msgs')

    assert live_tf(NoPublishers()) is None
