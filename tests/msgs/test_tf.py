"""remus_msgs_py.tf: TFMessage bytes the two independent readers decode, the vendored tf2_msgs
description and its REP-2011 hash, and the transforms of a state."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_typestore

from remus_mission.recording.bag import message_definition
from remus_mission.recording.bag.schema import compute_type_hash, type_hash
from remus_msgs_py import frames
from remus_msgs_py.cdr import CdrError
from remus_msgs_py.tf import (TF_TYPE, Transform, base_to_sonar, map_to_base, odometry_transform, read_tf_message,
                              tf_message)

ROOT = Path(__file__).resolve().parents[2]
STORE = get_typestore(Stores.ROS2_JAZZY)
UPSTREAM_HASH = 'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087'
"""tf2_msgs/msg/TFMessage's hash in Jazzy, as ``ros2 topic info -v /tf`` prints it."""


def _cases():
    rng = np.random.default_rng(4)
    yield []
    yield [base_to_sonar(123)]
    yield [map_to_base(int(rng.integers(0, 10**12)), *rng.normal(0, 50, 2), rng.uniform(-4, 4),
                       depth=float(rng.uniform(0, 20)), theta=float(rng.uniform(-0.3, 0.3))),
           Transform(7, 'a_long_parent_frame', 'c', (1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0))]


@pytest.mark.parametrize('transforms', list(_cases()))
def test_our_bytes_decode_with_rosbags_and_mcap_ros2_and_read_back(transforms):
    data = tf_message(transforms)
    got = STORE.deserialize_cdr(data, TF_TYPE)  # strict: rejects a wrong length
    schema = Schema(id=1, name=TF_TYPE, encoding='ros2msg', data=message_definition(TF_TYPE).encode())
    other = DecoderFactory().decoder_for('cdr', schema)(data)
    for decoded in (got, other):
        assert len(decoded.transforms) == len(transforms)
        for d, t in zip(decoded.transforms, transforms):
            assert d.header.stamp.sec * 10**9 + d.header.stamp.nanosec == t.ns
            assert (d.header.frame_id, d.child_frame_id) == (t.parent, t.child)
            tr, q = d.transform.translation, d.transform.rotation
            assert (tr.x, tr.y, tr.z) == t.translation and (q.x, q.y, q.z, q.w) == t.rotation
    assert read_tf_message(data) == list(transforms)
    assert bytes(STORE.serialize_cdr(got, TF_TYPE)) == data  # byte for byte rosbags' own


def test_big_endian_bytes_from_rosbags_read_back():
    t = [map_to_base(5, 10.0, 20.0, 0.3)]
    msg = STORE.deserialize_cdr(tf_message(t), TF_TYPE)
    big = bytes(STORE.serialize_cdr(msg, TF_TYPE, little_endian=False))
    assert read_tf_message(big) == t


@pytest.mark.parametrize('data, match', [
    (b'\x00\x01\x00\x00\x01\x00', 'not plain CDR'),
    (b'\x00\x01\x00\x00\xff\xff\x00\x00' + bytes(8), 'cannot fit'),
    (tf_message([base_to_sonar(1)])[:-9], 'truncated'),
])
def test_bad_bytes_raise_naming_the_type(data, match):
    with pytest.raises(CdrError, match=match):
        read_tf_message(data)


def test_the_state_transform_is_the_odometry_pose():
    t = map_to_base(0, north=10.0, east=-5.0, psi=math.radians(30.0), depth=4.0,
                    theta=math.radians(5.0))
    x, y = frames.ned_to_enu(10.0, -5.0)
    assert t.translation == (x, y, -4.0) and (t.parent, t.child) == ('map', 'base_link')
    yaw = frames.enu_yaw_from_quaternion(*t.rotation)
    assert yaw == pytest.approx(frames.psi_to_enu_yaw(math.radians(30.0)))
    assert frames.flu_pitch_from_quaternion(*t.rotation) == pytest.approx(-math.radians(5.0))
    level = map_to_base(0, 0.0, 0.0, 0.0)
    assert level.rotation == tuple(frames.quaternion_from_enu_yaw(frames.psi_to_enu_yaw(0.0)))


def test_the_vendored_description_hashes_as_upstream_and_is_up_to_date():
    assert type_hash(TF_TYPE) == UPSTREAM_HASH
    for name in ('geometry_msgs/msg/TransformStamped', 'nav_msgs/msg/Odometry',
                 'sensor_msgs/msg/PointCloud2'):  # the algorithm against rosidl's own output
        path = Path(sys.prefix) / 'share' / name.split('/')[0] / 'msg' / f"{name.split('/')[-1]}.json"
        doc = json.loads(path.read_text())
        assert compute_type_hash(doc['type_description_msg']) == type_hash(name)
    proc = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'vendor-tf2-msgs'), '--check'],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert message_definition(TF_TYPE).startswith('geometry_msgs/TransformStamped[] transforms\n')


def test_an_odometrys_bytes_give_its_transform():
    from remus_msgs_py import cdr
    pose = (1.5, -2.0, -3.0, 0.0, 0.0, 0.38268343236508984, 0.9238795325112867)
    data = cdr.odometry(12_345_678_901, 'map', 'base_link', pose, (1.0, 0, 0, 0, 0, 0.1))
    t = odometry_transform(data)
    assert t == Transform(12_345_678_901, 'map', 'base_link', pose[:3], pose[3:])
    with pytest.raises(CdrError, match='Odometry: truncated'):
        odometry_transform(data[:40])
