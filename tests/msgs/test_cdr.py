"""remus_msgs_py.cdr against rclpy's own CDR (rmw_fastrtps), mcap_ros2 and rosbags.

Both directions, on seeded random messages: our bytes decode with rclpy's
deserialize_message to the message we meant, and rclpy's serialize_message decodes with our
readers to the same fields. Messages are compared decoded, never as bytes (Fast DDS leaves its
padding uninitialised and pads the end). Frame names of every length 0..9 exercise the string
alignment rules (length with NUL, then padding to the next 4- or 8-byte field).
"""
from __future__ import annotations

import numpy as np
import pytest
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, LaserScan, PointCloud2, PointField
from std_msgs.msg import Float64MultiArray, Header, MultiArrayDimension

from remus_mission.recording.bag import message_definition
from remus_msgs_py import cdr

FRAMES = ['', 'a', 'ab', 'map', 'odom', 'sonar', 'mission', 'recorder', 'base_link', 'x' * 9]
SEEDS = range(10)
STORE = get_typestore(Stores.ROS2_JAZZY)


def random_ns(g: np.random.Generator) -> int:
    return int(g.integers(0, 2**31 - 1)) * 1_000_000_000 + int(g.integers(0, 1_000_000_000))


def stamped(msg, ns: int, frame: str):
    head = msg if isinstance(msg, Header) else msg.header
    head.stamp.sec, head.stamp.nanosec = divmod(ns, 1_000_000_000)
    head.frame_id = frame
    return msg


def floats(g: np.random.Generator, n: int) -> list[float]:
    return [float(v) for v in g.normal(0.0, 1e3, n)]


def random_case(kind: str, seed: int):
    """``(rclpy message, our bytes)`` describing the same random message."""
    g = np.random.default_rng(seed)
    ns, frame = random_ns(g), FRAMES[seed % len(FRAMES)]
    if kind == 'clock':
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(ns, 1_000_000_000)
        return msg, cdr.clock(ns)
    if kind == 'header':
        return stamped(Header(), ns, frame), cdr.header(ns, frame)
    if kind == 'float64_array':
        data = floats(g, int(g.integers(0, 20)))
        return Float64MultiArray(data=data), cdr.float64_array(data)
    if kind == 'joint_state':
        k = int(g.integers(0, 4))
        names = [FRAMES[int(i)] or 'j' for i in g.integers(0, len(FRAMES), k)]
        pos = floats(g, k)
        return stamped(JointState(name=names, position=pos), ns, frame), cdr.joint_state(ns, frame, names, pos)
    if kind == 'pose_stamped':
        pose = floats(g, 7)
        msg = stamped(PoseStamped(), ns, frame)
        p, q = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z, q.x, q.y, q.z, q.w = pose
        return msg, cdr.pose_stamped(ns, frame, pose)
    if kind == 'twist_stamped':
        twist = floats(g, 6)
        msg = stamped(TwistStamped(), ns, frame)
        t = msg.twist
        t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = twist
        return msg, cdr.twist_stamped(ns, frame, twist)
    if kind == 'odometry':
        pose, twist = floats(g, 7), floats(g, 6)
        child = FRAMES[(seed + 3) % len(FRAMES)]
        msg = stamped(Odometry(child_frame_id=child), ns, frame)
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        p.x, p.y, p.z, q.x, q.y, q.z, q.w = pose
        t = msg.twist.twist
        t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = twist
        return msg, cdr.odometry(ns, frame, child, pose, twist)
    if kind == 'point_cloud':
        k = int(g.integers(0, 12))
        names = [FRAMES[int(i)] or 'f' for i in g.integers(0, len(FRAMES), int(g.integers(0, 6)))]
        fields = [cdr.Field(n, int(g.integers(0, 64)), int(g.integers(1, 9)), int(g.integers(1, 3)))
                  for n in names]
        step = int(g.integers(1, 40))
        data = g.integers(0, 256, k * step, dtype=np.uint8).tobytes()
        big, dense = bool(g.integers(0, 2)), bool(g.integers(0, 2))
        msg = stamped(PointCloud2(height=1, width=k, is_bigendian=big, point_step=step, row_step=step * k,
                                  is_dense=dense), ns, frame)
        msg.fields = [PointField(name=f.name, offset=f.offset, datatype=f.datatype, count=f.count) for f in fields]
        msg.data = data
        return msg, cdr.point_cloud(ns, frame, fields, step, k, data, is_bigendian=big, is_dense=dense)
    if kind == 'laser_scan':
        k = int(g.integers(0, 400))
        vals = [float(np.float32(v)) for v in g.normal(0.0, 10.0, 7)]
        ranges = g.uniform(0.0, 100.0, k).astype(np.float32)
        ranges[g.integers(0, 2, k).astype(bool)] = np.inf
        inten = g.uniform(0.0, 1.0, int(g.integers(0, 3)) * k).astype(np.float32)
        msg = stamped(LaserScan(angle_min=vals[0], angle_max=vals[1], angle_increment=vals[2],
                                time_increment=vals[3], scan_time=vals[4], range_min=vals[5],
                                range_max=vals[6]), ns, frame)
        msg.ranges, msg.intensities = ranges.tolist(), inten.tolist()
        return msg, cdr.laser_scan(ns, frame, vals[0:3], vals[3:5], vals[5:7], ranges, inten)
    raise AssertionError(kind)


KINDS = ['clock', 'header', 'float64_array', 'joint_state', 'pose_stamped', 'twist_stamped', 'odometry',
         'point_cloud', 'laser_scan']
TYPE_NAME = {'clock': 'rosgraph_msgs/msg/Clock', 'header': 'std_msgs/msg/Header',
             'float64_array': 'std_msgs/msg/Float64MultiArray', 'joint_state': 'sensor_msgs/msg/JointState',
             'pose_stamped': 'geometry_msgs/msg/PoseStamped',
             'twist_stamped': 'geometry_msgs/msg/TwistStamped', 'odometry': 'nav_msgs/msg/Odometry',
             'point_cloud': 'sensor_msgs/msg/PointCloud2', 'laser_scan': 'sensor_msgs/msg/LaserScan'}


@pytest.mark.parametrize('seed', SEEDS)
@pytest.mark.parametrize('kind', KINDS)
def test_our_bytes_deserialise_with_rclpy_to_the_message_meant(kind, seed):
    msg, data = random_case(kind, seed)
    assert data[:4] == b'\x00\x01\x00\x00'
    assert deserialize_message(data, type(msg)) == msg


@pytest.mark.parametrize('seed', SEEDS)
@pytest.mark.parametrize('kind', KINDS)
def test_our_bytes_decode_exactly_sized_with_rosbags_and_mcap_ros2(kind, seed):
    msg, data = random_case(kind, seed)
    name = TYPE_NAME[kind]
    got = STORE.deserialize_cdr(data, name)  # strict: rejects a wrong length
    schema = Schema(id=1, name=name, encoding='ros2msg', data=message_definition(name).encode())
    other = DecoderFactory().decoder_for('cdr', schema)(data)
    for decoded in (got, other):
        if kind == 'clock':
            assert (decoded.clock.sec, decoded.clock.nanosec) == (msg.clock.sec, msg.clock.nanosec)
        elif kind == 'float64_array':
            assert list(decoded.data) == list(msg.data)
        else:
            head, want = (decoded, msg) if kind == 'header' else (decoded.header, msg.header)
            assert (head.frame_id, head.stamp.sec, head.stamp.nanosec) == (
                want.frame_id, want.stamp.sec, want.stamp.nanosec)
    assert deserialize_message(bytes(STORE.serialize_cdr(got, name)), type(msg)) == msg


@pytest.mark.parametrize('seed', SEEDS)
def test_rclpy_header_reads_back(seed):
    msg, _ = random_case('header', seed)
    ns = msg.stamp.sec * 1_000_000_000 + msg.stamp.nanosec
    assert cdr.read_header(serialize_message(msg)) == (ns, msg.frame_id)


@pytest.mark.parametrize('seed', SEEDS)
def test_rclpy_float64_array_reads_back_bit_for_bit_with_or_without_dims(seed):
    msg, _ = random_case('float64_array', seed)
    if seed % 2:
        msg.layout.dim = [MultiArrayDimension(label=FRAMES[seed], size=seed, stride=2 * seed)]
        msg.layout.data_offset = seed
    got = cdr.read_float64_array(serialize_message(msg))
    assert np.array(got).tobytes() == np.array(msg.data, dtype=np.float64).tobytes()
    assert all(type(v) is float for v in got)


@pytest.mark.parametrize('seed', SEEDS)
def test_rclpy_joint_state_reads_back(seed):
    msg, _ = random_case('joint_state', seed)
    msg.velocity = floats(np.random.default_rng(seed + 100), seed % 3)
    v = cdr.read_joint_state(serialize_message(msg))
    assert (v.ns, v.frame_id, v.name) == (msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec,
                                         msg.header.frame_id, list(msg.name))
    assert v.position == tuple(msg.position)
    assert v.velocity == tuple(msg.velocity)
    assert v.effort == ()


@pytest.mark.parametrize('seed', SEEDS)
def test_rclpy_twist_stamped_reads_back(seed):
    msg, _ = random_case('twist_stamped', seed)
    t = msg.twist
    assert cdr.read_twist_stamped(serialize_message(msg)) == (
        msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec, msg.header.frame_id,
        (t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z))


@pytest.mark.parametrize('seed', SEEDS)
def test_rclpy_point_cloud_reads_back(seed):
    msg, _ = random_case('point_cloud', seed)
    v = cdr.read_point_cloud(serialize_message(msg))
    assert (v.frame_id, v.height, v.width, v.is_bigendian, v.point_step, v.row_step, v.is_dense) == (
        msg.header.frame_id, msg.height, msg.width, msg.is_bigendian, msg.point_step, msg.row_step,
        msg.is_dense)
    assert v.fields == [cdr.Field(f.name, f.offset, f.datatype, f.count) for f in msg.fields]
    assert v.data.tobytes() == bytes(msg.data)


def test_big_endian_cdr_is_read_too():
    data = b'\x00\x00\x00\x00' + (7).to_bytes(4, 'big') + (9).to_bytes(4, 'big') + (4).to_bytes(4, 'big') + b'map\0'
    assert cdr.read_header(data) == (7_000_000_009, 'map')


@pytest.mark.parametrize('data, match', [
    (b'', 'not plain CDR'),
    (b'\x00\x03\x00\x00' + bytes(12), 'not plain CDR'),
    (b'\x00\x01\x00\x00' + bytes(4), 'truncated'),
    (b'\x00\x01\x00\x00' + bytes(8) + (9).to_bytes(4, 'little') + b'ab', 'bad string'),
])
def test_bad_bytes_raise_naming_the_type(data, match):
    with pytest.raises(cdr.CdrError, match=match):
        cdr.read_header(data)


def test_a_float64_array_overrunning_its_bytes_raises():
    data = cdr.float64_array([1.0, 2.0])[:-4]
    with pytest.raises(cdr.CdrError, match='overrun'):
        cdr.read_float64_array(data)
