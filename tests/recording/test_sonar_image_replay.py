"""The sonar image through the nodes (issue 12, item 6): ``remus-sim run --sonar-image`` records
the image stream, and that stream replayed into a fresh detector and autopilot reproduces the
recorded rudder, as a real FLS driver's image topic would feed them.

The runs are ``remus-sim run`` (a domain it locks); the replays start their own processes on a
domain this test holds, as tests/recording/test_run_recording.py's replay tests do.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Image

import remus_msgs_py.contract as c
from remus_mission.recording.bag import bag_info, iter_raw
from remus_mission.results import read_csv
from remus_msgs_py.ros.convert import contacts_from_cdr
from remus_sonar.detector import DetectorParams, detect
from remus_sonar.image import ImageGeometry, read_image
from remus_sonar.sonar import load_sonar

from .checks import stamp_ns
from .conftest import BIN, DATA, HERE, recorder, ros_env, sim, start, stop
from .test_run_recording import rudders

SCENARIO = DATA / 'short_avoid.yaml'
IMAGE_INPUTS = (c.CLOCK.name, c.STATE_NED.name, c.SONAR_IMAGE.name, c.PATH.name)
"""What the detector and the autopilot take in a replay: the image, never the recorded contacts."""


def image_run(tmp: Path, name: str, *extra: str) -> Path:
    run_dir = tmp / name
    proc = sim('run', str(SCENARIO), '--json', '--run-dir', str(run_dir), *extra, timeout=180)
    assert proc.returncode == 0, proc.stderr
    return run_dir


@pytest.fixture(scope='module')
def runs(tmp_path_factory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp('image_runs')
    return {'blobs': image_run(tmp, 'blobs', '--sonar-image'),
            'again': image_run(tmp, 'again', '--sonar-image', 'blobs', '--no-record'),
            'returns': image_run(tmp, 'returns', '--sonar-image', 'returns', '--no-record'),
            'contacts': image_run(tmp, 'contacts', '--no-record')}


def columns(run_dir: Path) -> dict[str, np.ndarray]:
    return read_csv(run_dir / 'trajectory.csv')


def test_an_image_run_records_one_image_per_ping_and_the_detectors_contacts(runs):
    bag = runs['blobs'] / 'run.mcap'
    counts = {t.name: t.message_count for t in bag_info(bag).topics}
    states = json.loads((runs['blobs'] / 'mission.json').read_text())['states']
    stamps = set()
    for m in iter_raw(bag, [c.SONAR_IMAGE.name]):
        msg = deserialize_message(m.data, Image)
        assert (msg.height, msg.width, msg.encoding, msg.header.frame_id) == (121, 111, 'mono8', 'sonar')
        stamps.add(stamp_ns(msg))
    assert {c.stamp_ns(i * 0.0625) for i in range(states)} <= stamps  # a ping every step
    assert counts[c.POINTS.name] >= states and counts[c.SCAN.name] >= states
    assert 'image.publish:=true' in (runs['blobs'] / 'launcher.log').read_text()
    geometry = ImageGeometry.from_params(load_sonar())
    images = {read_image(m.data).ns: read_image(m.data).pixels for m in iter_raw(bag, [c.SONAR_IMAGE.name])}
    for m in iter_raw(bag, [c.POINTS.name]):  # the contacts are the detector's, of that image
        ns, rng, brg = contacts_from_cdr(m.data)
        want = detect(geometry, images[ns], DetectorParams())
        np.testing.assert_array_equal(rng, want[0])
        np.testing.assert_array_equal(brg, want[1])


def test_lockstep_through_the_image_path_is_deterministic(runs):
    a, b = columns(runs['blobs']), columns(runs['again'])
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_the_returns_path_steers_as_the_contacts_path_and_blobs_otherwise(runs):
    """The detector's returns are the ping's contacts in another order: equal to round-off
    (docs/sonar-image.md); one contact per blob changes the avoidance."""
    plain, returns, blobs = columns(runs['contacts']), columns(runs['returns']), columns(runs['blobs'])
    assert plain['t'].shape == returns['t'].shape
    for k in ('north', 'east', 'psi', 'rudder', 'psi_oa'):
        np.testing.assert_allclose(returns[k], plain[k], rtol=0, atol=1e-9, err_msg=k)
    n = min(plain['t'].size, blobs['t'].size)
    assert np.abs(blobs['psi_oa'][:n] - plain['psi_oa'][:n]).max() > 1e-3


def replay_into_detector(run_dir: Path, out: Path, domain: int, *detector_args: str) -> dict[int, float]:
    """A fresh detector (the run's parameters, ``detector_args`` after) and autopilot take the
    recorded image stream; the rudder they answer with, per stamp."""
    det = start([str(BIN / 'remus-sonar-detector'), '--ros-args', '--params-file',
                 str(run_dir / 'detector.params.yaml'), *detector_args], domain)
    ap = start([str(BIN / 'remus-autopilot'), '--ros-args', '--params-file',
                str(run_dir / 'autopilot.params.yaml')], domain)
    rec = recorder(out, domain, f'topics:={json.dumps([c.RUDDER.name])}')
    try:
        proc = sim('replay', str(run_dir / 'run.mcap'), '--topics', *IMAGE_INPUTS, '--wait-for',
                   c.RUDDER.name, '--rate', '0', domain=domain, timeout=180)
        assert proc.returncode == 0, proc.stderr
    finally:
        rec_rc, _, rec_err = stop(rec)
        stop(ap)
        det_rc, _, det_err = stop(det)
    assert rec_rc == 0, rec_err
    assert det_rc == 0 and 'dropped' not in det_err, det_err
    return rudders(out)


def test_replaying_the_recorded_images_into_a_fresh_detector_and_autopilot_reproduces_the_rudder(
        tmp_path, runs, domain):
    recorded = rudders(runs['blobs'] / 'run.mcap')
    same = replay_into_detector(runs['blobs'], tmp_path / 'same.mcap', domain)
    assert same == recorded  # every stamp, every double, bit for bit
    changed = replay_into_detector(runs['blobs'], tmp_path / 'changed.mcap', domain,
                                   '-p', 'detector.clustering:=returns')
    assert changed.keys() == recorded.keys() and changed != recorded  # the detector matters


def test_a_malformed_image_is_dropped_with_one_warning_naming_topic_and_field_and_the_node_goes_on(domain):
    topic = '/driver/fls/image'  # remapped, as a real driver's topic
    det = start([str(BIN / 'remus-sonar-detector'), '--ros-args', '-r',
                 f'{c.SONAR_IMAGE.name}:={topic}'], domain)
    try:
        feed = subprocess.run([sys.executable, str(HERE / 'image_feeder.py'), topic], env=ros_env(domain),
                              capture_output=True, text=True, timeout=90)
        assert feed.returncode == 0, feed.stderr
        report = json.loads(feed.stdout.strip().splitlines()[-1])
    finally:
        rc, _, err = stop(det)
    assert report['answered'] and report['contacts'] == [30.0], report  # one blob, its near face
    assert rc == 0, err
    warnings = [line for line in err.splitlines() if 'dropped a bad message' in line]
    for field in ("encoding: expected one of mono8", 'height: expected 121', 'step: expected at least',
                  'data: expected step x height', 'truncated'):
        assert sum(field in w for w in warnings) == 1, (field, warnings)
    assert all(f'{topic}: ' in w for w in warnings) and len(warnings) == report['bad']


def test_a_lost_ping_goes_through_the_image_path_as_the_lost_ping_cloud(tmp_path):
    """issue 13's sonar dropout: the sonar's lost image (contract.LOST_IMAGE_HEIGHT) becomes the
    detector's lost-ping cloud, so the autopilot holds as it does without the image path."""
    fault = ('--fault', 'sonar:dropout=0.3', '--no-record')
    images = columns(image_run(tmp_path, 'images', '--sonar-image', 'returns', *fault))
    plain = columns(image_run(tmp_path, 'plain', *fault))
    assert plain['t'].shape == images['t'].shape
    for k in ('north', 'east', 'psi', 'rudder', 'psi_oa'):
        np.testing.assert_allclose(images[k], plain[k], rtol=0, atol=1e-9, err_msg=k)
    log = (tmp_path / 'images' / 'detector.log').read_text()
    assert 'dropped' not in log
    held = [json.loads((tmp_path / n / 'summary.json').read_text()).get('degraded') for n in ('images', 'plain')]
    assert held[0] and held[0] == held[1]  # the same lost pings, held as lost


@pytest.mark.parametrize('args, says', [
    (('appendix_a', '--scenario-mode', 'thesis'), 'bearing_resolution_deg > 0'),  # and unwrapped
    (('depth_change',), 'planar'),
    (('appendix_a', '--set', 'sonar.range_resolution=0'), 'range_resolution > 0'),
])
def test_a_scenario_that_cannot_have_an_image_is_refused_in_one_line(tmp_path, args, says):
    proc = sim('run', *args, '--sonar-image', '--run-dir', str(tmp_path / 'run'), timeout=60)
    assert proc.returncode == 2, proc.stderr
    line, = [ln for ln in proc.stderr.splitlines() if 'error' in ln]
    assert '--sonar-image' in line and says in line, proc.stderr
    assert not (tmp_path / 'run' / 'sonar.log').exists() and 'recording' not in proc.stderr  # first
