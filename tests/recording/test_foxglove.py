"""remus-foxglove: a WebSocket client subscribes to the live run's channels and decodes what it
receives with the advertised ros2msg schemas; the bridge subscribes to a ROS topic only while a
client subscribes to a channel it feeds (issue 14 item 3)."""
from __future__ import annotations

import contextlib
import json
import struct
import subprocess
import threading
import time

import pytest

from remus_mission.recording import foxglove_demand as demand
from remus_msgs_py import contract as c
from remus_msgs_py import tf

from .conftest import BIN, ros_env, start, stop

websockets = pytest.importorskip('websockets.sync.client')
pytest.importorskip('foxglove')
from mcap.records import Schema  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

SHORT = str(__import__('pathlib').Path(__file__).parents[1] / 'ros' / 'data' / 'short_straight.yaml')


class Client:
    """A Foxglove WebSocket client: subscribes to the advertised channels (``wanted`` topics;
    None: every one), keeps what comes."""

    def __init__(self, port: int, wanted: set[str] | None = None) -> None:
        self.wanted = wanted
        self._stack = contextlib.ExitStack()
        self.ws = self._stack.enter_context(websockets.connect(
            f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1']))
        self.channels: dict[int, dict] = {}
        self.messages: list[tuple[str, int, bytes]] = []
        self.times: list[int] = []
        self._stop = False
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        while not self._stop:
            try:
                frame = self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:
                return
            if isinstance(frame, str):
                doc = json.loads(frame)
                if doc['op'] == 'advertise':
                    subs = []
                    for ch in doc['channels']:
                        self.channels[ch['id']] = ch
                        if self.wanted is None or ch['topic'] in self.wanted:
                            subs.append({'id': ch['id'], 'channelId': ch['id']})
                    self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
            elif frame[0] == 1:  # message data: subscription id, log time, payload
                sub, log_time = struct.unpack_from('<IQ', frame, 1)
                self.messages.append((self.channels[sub]['topic'], log_time, bytes(frame[13:])))
            elif frame[0] == 2:  # time
                self.times.append(struct.unpack_from('<Q', frame, 1)[0])

    def unsubscribe(self, topic: str) -> None:
        """Unsubscribe from ``topic``'s channel (the subscription id is the channel id)."""
        (sub,) = [i for i, ch in self.channels.items() if ch['topic'] == topic]
        self.ws.send(json.dumps({'op': 'unsubscribe', 'subscriptionIds': [sub]}))

    def wait_for(self, pred, timeout: float = 30.0) -> None:
        end = time.monotonic() + timeout
        while not pred():
            assert time.monotonic() < end, f'gave up; topics seen: {sorted({t for t, _, _ in self.messages})}'
            time.sleep(0.05)

    def close(self) -> None:
        self._stop = True
        self._thread.join(2)
        self._stack.close()

    def decode(self, topic: str, data: bytes):
        ch = next(ch for ch in self.channels.values() if ch['topic'] == topic)
        schema = Schema(id=1, name=ch['schemaName'], encoding=ch['schemaEncoding'],
                        data=ch['schema'].encode())
        return DecoderFactory().decoder_for(ch['encoding'], schema)(data)


def _served_port(log, proc, timeout: float = 30.0) -> int:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        text = log.read_text() if log.exists() else ''
        if 'serving' in text:
            return int(text.split('serving', 1)[1].split('\n', 1)[0].rsplit(':', 1)[1])
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    raise AssertionError(f'no "serving" line in {log}')


def test_run_foxglove_serves_every_contract_topic_and_tf_live(tmp_path):
    run_dir = tmp_path / 'run'
    proc = subprocess.Popen([str(BIN / 'remus-sim'), 'run', SHORT, '--mode', 'realtime', '--rate', '4',
                             '--foxglove', '0', '--no-record', '--json', '--run-dir', str(run_dir)],
                            env=ros_env(0), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    port = _served_port(run_dir / 'foxglove.log', proc)
    client = Client(port)
    late = None
    try:
        client.wait_for(lambda: sum(t == c.STATE.name for t, _, _ in client.messages) >= 20)
        late = Client(port)  # mid-run: the latched path and obstacles are sent to it again
        late.wait_for(lambda: {c.PATH.name, c.OBSTACLES.name, tf.TF_STATIC}
                      <= {t for t, _, _ in late.messages}, timeout=10)
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        steps = len((run_dir / 'trajectory.csv').read_text().splitlines()) - 1
        advertised = {ch['topic']: ch for ch in client.channels.values()}
        for topic in c.TOPICS + c.TOPICS3D:
            assert advertised[topic.name]['schemaName'] == topic.type
            assert advertised[topic.name]['schemaEncoding'] == 'ros2msg'
        assert advertised[tf.TF]['schemaName'] == tf.TF_TYPE
        seen = {t for t, _, _ in client.messages}
        assert {c.STATE.name, c.STATE_NED.name, c.POINTS.name, c.RUDDER.name, tf.TF,
                tf.TF_STATIC} <= seen
        for topic, _, data in client.messages:
            client.decode(topic, data)  # every message decodes with its advertised schema
        states = {log: client.decode(t, d) for t, log, d in client.messages if t == c.STATE.name}
        assert len(states) > steps / 2  # the client connected once the run was under way
        tfs = [(log, client.decode(t, d)) for t, log, d in client.messages if t == tf.TF]
        assert len(tfs) == len(states)
        for log, msg in tfs:
            (tr,) = msg.transforms
            assert (tr.header.frame_id, tr.child_frame_id) == ('map', 'base_link')
            pos = states[log].pose.pose.position  # the same stamp: the tf is the Odometry's pose
            assert (tr.transform.translation.x, tr.transform.translation.y) == (pos.x, pos.y)
        assert client.times == sorted(client.times) and max(client.times) <= max(states)
        # the server follows sim time; its broadcast is throttled to 20 Hz wall, and the last
        # one, sent as the bridge stops, may race the connection's close: within 2 s of sim time
        assert max(states) - max(client.times) <= 2_000_000_000
        (static,) = late.decode(tf.TF_STATIC, next(d for t, _, d in late.messages
                                                   if t == tf.TF_STATIC)).transforms
        assert (static.header.frame_id, static.child_frame_id) == ('base_link', 'sonar')
        summary = json.loads((run_dir / 'summary.json').read_text())
        assert 'foxglove' in summary['run']['exit_codes']
    finally:
        client.close()
        if late is not None:
            late.close()
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


def test_run_foxglove_without_the_sdk_or_with_a_bad_port_is_one_line(tmp_path):
    env = ros_env(0)
    proc = subprocess.run([str(BIN / 'remus-sim'), 'run', SHORT, '--foxglove', '70000',
                           '--run-dir', str(tmp_path / 'r')], env=env, capture_output=True, text=True)
    assert proc.returncode == 2 and 'expected a TCP port' in proc.stderr
    blocked = tmp_path / 'no_foxglove'
    blocked.mkdir()
    (blocked / 'foxglove.py').write_text('raise ImportError("blocked for the test")\n')
    (blocked / 'sitecustomize.py').write_text(
        'import importlib.util, sys\n_find = importlib.util.find_spec\n'
        'importlib.util.find_spec = lambda n, *a: None if n == "foxglove" else _find(n, *a)\n')
    env['PYTHONPATH'] = str(blocked)
    proc = subprocess.run([str(BIN / 'remus-sim'), 'run', SHORT, '--foxglove',
                           '--run-dir', str(tmp_path / 'r2')], env=env, capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert 'needs the foxglove-sdk package' in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_the_layout_names_contract_topics_and_the_debug_fields_it_says():
    import re
    from pathlib import Path
    layout = json.loads((Path(__file__).parents[2] / 'docs' / 'foxglove-layout.json').read_text())
    names = {t.name for t in c.TOPICS + c.TOPICS3D}
    text = json.dumps(layout)
    for topic in set(re.findall(r'"(/remus/[a-z_/]+)', text)):
        assert topic.split('.')[0] in names, topic
    for panel in layout['configById'].values():
        for path in panel.get('paths', []):
            topic, _, field = path['value'].partition('.')
            index = re.fullmatch(r'data\[(\d+)\]', field)
            if topic == c.DEBUG.name:
                assert c.DEBUG_FIELDS[int(index.group(1))] in path['label'].replace(' ', '_'), path
            if topic == c.STATE_NED.name:
                assert c.STATE_NED_FIELDS[int(index.group(1))] in path['label'], path


PROBE = '''
import json, sys, time
import rclpy
from rclpy.node import Node
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState
from remus_msgs_py import contract as c
from remus_msgs_py.ros.qos import topic_profile
rclpy.init()
node = Node('foxglove_probe')
pubs = {t.name: node.create_publisher(m, t.name, topic_profile(t))
        for t, m in ((c.RUDDER, JointState), (c.STATE, Odometry), (c.PATH, Path))}
path = Path()
path.header.frame_id = 'map'
pubs[c.PATH.name].publish(path)  # once, long before any client: latched
i = 0
while rclpy.ok():
    i += 1
    rudder, state = JointState(), Odometry()
    rudder.header.stamp.sec = state.header.stamp.sec = i
    rudder.position = [0.01 * i]
    state.header.frame_id, state.child_frame_id = 'map', 'base_link'
    state.pose.pose.position.x = float(i)
    state.pose.pose.orientation.w = 1.0
    pubs[c.RUDDER.name].publish(rudder)
    pubs[c.STATE.name].publish(state)
    print(json.dumps({n: p.get_subscription_count() for n, p in pubs.items()}), flush=True)
    rclpy.spin_once(node, timeout_sec=0.05)
'''


class Probe:
    """A publisher of the rudder and the state (20 Hz) and of the path (once, latched), in its
    own process; ``readers`` is how many subscribers each publisher sees now."""

    def __init__(self, domain: int) -> None:
        import sys
        self.proc = start([sys.executable, '-c', PROBE], domain)
        self.readers: dict[str, int] = {}
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.readers = json.loads(line)

    def wait_readers(self, topic: str, n: int, timeout: float = 15.0) -> None:
        end = time.monotonic() + timeout
        while self.readers.get(topic) != n:
            assert time.monotonic() < end, f'{topic}: {self.readers.get(topic)} readers, expected {n}'
            time.sleep(0.05)


def test_the_bridge_subscribes_to_a_topic_only_while_a_client_subscribes_to_its_channel(tmp_path, domain):
    probe = Probe(domain)
    log = tmp_path / 'bridge.log'
    with log.open('w') as err:
        bridge = subprocess.Popen([str(BIN / 'remus-foxglove'), '--ros-args', '-p', 'port:=0'],
                                  env=ros_env(domain), stdout=subprocess.DEVNULL, stderr=err,
                                  text=True, start_new_session=True)
    clients = []
    try:
        port = _served_port(log, bridge)
        probe.wait_readers(c.PATH.name, 1)  # latched: subscribed before any client
        time.sleep(1.0)  # time enough to match, were they subscribed
        assert probe.readers[c.RUDDER.name] == 0 and probe.readers[c.STATE.name] == 0
        viewer = Client(port, {c.RUDDER.name})
        clients.append(viewer)
        probe.wait_readers(c.RUDDER.name, 1)
        viewer.wait_for(lambda: sum(t == c.RUDDER.name for t, _, _ in viewer.messages) >= 5)
        assert {t for t, _, _ in viewer.messages} == {c.RUDDER.name}
        rudder = viewer.decode(c.RUDDER.name, viewer.messages[-1][2])
        assert rudder.position[0] == pytest.approx(0.01 * rudder.header.stamp.sec)
        assert probe.readers[c.STATE.name] == 0  # nobody asked for the state or /tf
        viewer.unsubscribe(c.RUDDER.name)
        probe.wait_readers(c.RUDDER.name, 0)
        late = Client(port, {c.PATH.name, tf.TF})  # the path was published before it came
        clients.append(late)
        late.wait_for(lambda: {c.PATH.name, tf.TF} <= {t for t, _, _ in late.messages})
        assert late.decode(c.PATH.name, next(d for t, _, d in late.messages if t == c.PATH.name)
                           ).header.frame_id == 'map'
        probe.wait_readers(c.STATE.name, 1)  # /tf is made from the state
        assert c.STATE.name not in {t for t, _, _ in late.messages}
        (pose,) = late.decode(tf.TF, next(d for t, _, d in late.messages if t == tf.TF)).transforms
        assert (pose.header.frame_id, pose.child_frame_id) == ('map', 'base_link')
        assert pose.transform.translation.x == pose.header.stamp.sec  # the probe's x is its step
        late.close()
        clients.remove(late)
        probe.wait_readers(c.STATE.name, 0)  # a client that leaves unsubscribes
        assert probe.readers[c.PATH.name] == 1
    finally:
        for client in clients:
            client.close()
        code, _, _ = stop(bridge)
        stop(probe.proc)
    assert code == 0, log.read_text()


def test_a_topic_is_wanted_while_any_client_subscribes_to_a_channel_it_feeds():
    sources = {tf.TF: c.STATE.name}
    latched = {c.PATH.name}
    d = demand.Demand()
    assert demand.ros_topics(demand.watched(d), sources=sources, always=latched) == latched
    d = demand.subscribe(demand.subscribe(d, c.RUDDER.name, 1), c.RUDDER.name, 2)
    d = demand.subscribe(d, tf.TF, 2)
    assert demand.ros_topics(demand.watched(d), sources=sources, always=latched) == {
        c.RUDDER.name, c.STATE.name, c.PATH.name}
    d = demand.unsubscribe(d, c.RUDDER.name, 1)
    assert c.RUDDER.name in demand.watched(d)  # client 2 still watches it
    d = demand.unsubscribe(demand.unsubscribe(d, c.RUDDER.name, 2), tf.TF, 2)
    assert demand.watched(d) == frozenset() and d.clients == {}
    assert demand.unsubscribe(d, c.RUDDER.name, 7) == d  # never subscribed: no change


def test_changes_say_which_subscriptions_to_make_and_which_to_drop():
    assert demand.changes({'/a', '/b'}, {'/b', '/d', '/c'}) == (['/c', '/d'], ['/a'])
    assert demand.changes({'/a'}, {'/a'}) == ([], [])
