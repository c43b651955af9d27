"""The 3-D run's messages (remus_msgs_py.ros.convert3d): lossless where the lockstep needs it,
frames through remus_msgs_py.frames, malformed input refused naming the topic and field."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState, PointCloud2

from remus_msgs_py import cdr
from remus_msgs_py import contract as c
from remus_msgs_py import frames
from remus_msgs_py.lockstep import ANSWERS3D, SPEED_ANSWER, STERN_ANSWER, Await
from remus_msgs_py.ros import convert as cv
from remus_msgs_py.ros import convert3d as c3

STATE = (12.5, -3.25, 7.1, 0.01, -0.002, 14.2, 0.12, -0.03, 0.004, 1.47, -0.05, 0.11)


def test_the_3d_state_travels_bit_for_bit():
    t, x = c3.state3d_from_ned_cdr(c3.state_ned3d_cdr(4.0625, STATE))
    assert t == 4.0625 and x == STATE
    assert len(c.STATE_NED3D_FIELDS) == 1 + len(STATE)
    assert c.STATE_NED3D_FIELDS[:len(c.STATE_NED_FIELDS)] == c.STATE_NED_FIELDS


@pytest.mark.parametrize('values, match', [
    ([1.0] * 6, r'expected 13 values .* \(a 3-D state\), got 6'),
    ([1.0] * 12 + [math.nan], 'stern_applied'),
    ([-1.0] + [0.0] * 12, 't'),
])
def test_a_malformed_3d_state_is_refused_naming_the_topic(values, match):
    with pytest.raises(cv.ConvertError, match=f'{c.STATE_NED.name}.*{match}'):
        c3.state3d_from_ned_cdr(cdr.float64_array(values))


def test_a_planar_reader_refuses_a_3d_state():
    with pytest.raises(cv.ConvertError, match='expected 6 values'):
        cv.state_from_ned_cdr(c3.state_ned3d_cdr(0.0, STATE))


def test_3d_odometry_carries_depth_and_pitch_through_the_frames_module():
    msg = deserialize_message(c3.odometry3d_cdr(5_000_000_000, STATE), Odometry)
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    assert (p.x, p.y, p.z) == (STATE[1], STATE[0], -STATE[5])
    pitch = frames.flu_pitch_from_quaternion(o.x, o.y, o.z, o.w)
    np.testing.assert_allclose(frames.flu_pitch_to_theta(pitch), STATE[6], atol=1e-12)
    yaw = frames.enu_yaw_from_quaternion(o.x, o.y, o.z, o.w)  # yaw of a pitched body: atan2 form
    np.testing.assert_allclose(frames.enu_yaw_to_psi(yaw), frames.wrap_to_pi(STATE[2]), atol=1e-12)
    tw = msg.twist.twist
    assert (tw.linear.x, tw.linear.y, tw.linear.z) == (STATE[9], -STATE[3], -STATE[7])
    assert (tw.angular.y, tw.angular.z) == (-STATE[8], -STATE[4])


def test_a_level_quaternion_is_the_planar_one_to_the_bit():
    assert frames.quaternion_from_enu_yaw_pitch(0.7, 0.0) == frames.quaternion_from_enu_yaw(0.7)


def test_nose_up_is_a_negative_rep103_pitch():
    q = frames.quaternion_from_enu_yaw_pitch(0.0, frames.theta_to_flu_pitch(0.3))
    # the body x axis rotated by q: nose up means a positive ENU z component
    x, y, z, w = q
    nose_z = 2.0 * (x * z - w * y)
    assert nose_z > 0.0
    np.testing.assert_allclose(nose_z, math.sin(0.3), atol=1e-12)


def test_the_3d_cloud_travels_exactly_and_decodes_with_rclpy():
    rng = np.array([10.0, 20.5, 33.25])
    brg = np.array([0.1, -0.2, 0.3])
    elev = np.array([0.05, -0.4, -0.1])
    seabed = np.array([False, True, True])
    data = c3.pointcloud3d_cdr(7, rng, brg, elev, seabed)
    ns, r, b, e, s = c3.contacts3d_from_cdr(data)
    assert ns == 7 and r.tobytes() == rng.tobytes() and b.tobytes() == brg.tobytes()
    assert e.tobytes() == elev.tobytes() and list(s) == list(seabed)
    msg = deserialize_message(data, PointCloud2)
    assert [f.name for f in msg.fields] == [n for n, _ in c.POINT_FIELDS_3D]
    # a planar reader still gets range and bearing from the named fields, exactly
    r2, b2 = cv.contacts_from_pointcloud(msg)
    assert r2.tobytes() == rng.tobytes() and b2.tobytes() == brg.tobytes()
    pts = np.frombuffer(bytes(msg.data), dtype=np.dtype({
        'names': ['z'], 'formats': ['<f4'], 'offsets': [32], 'itemsize': 40}))
    np.testing.assert_allclose(pts['z'], rng * np.sin(elev), rtol=1e-6)


def test_an_empty_3d_ping_round_trips():
    none = np.empty(0)
    _, r, _, _, s = c3.contacts3d_from_cdr(c3.pointcloud3d_cdr(0, none, none, none, none.astype(bool)))
    assert r.size == 0 and s.size == 0


def test_a_planar_cloud_is_not_a_3d_cloud():
    with pytest.raises(cv.ConvertError, match=r'/remus/sonar/points: expected a 3-D cloud'):
        c3.contacts3d_from_cdr(cv.pointcloud_cdr(0, np.array([1.0]), np.array([0.0])))


def test_stern_plane_and_speed_commands_round_trip_and_read_as_their_types():
    ns, d = c3.stern_plane_from_cdr(c3.stern_plane_cdr(9, -0.125))
    assert (ns, d) == (9, -0.125)
    js = deserialize_message(c3.stern_plane_cdr(9, -0.125), JointState)
    assert list(js.name) == [c.STERN_PLANE_JOINT] and list(js.position) == [-0.125]
    assert c3.speed_command_from_cdr(c3.speed_command_cdr(9, 1.25)) == (9, 1.25)
    tw = deserialize_message(c3.speed_command_cdr(9, 1.25), TwistStamped)
    assert tw.twist.linear.x == 1.25 and tw.header.frame_id == c.FRAME_BASE
    rclpy_bytes = serialize_message(tw)
    assert c3.speed_command_from_cdr(rclpy_bytes) == (9, 1.25)


@pytest.mark.parametrize('data, match', [
    (cv.rudder_cdr(0, 0.1), "/remus/stern_plane: expected a joint named 'stern_plane'"),
    (c3.stern_plane_cdr(0, math.inf), '/remus/stern_plane: expected a finite'),
    (b'\x00\x01\x00\x00', '/remus/stern_plane: .*truncated'),
])
def test_a_bad_stern_plane_is_refused(data, match):
    with pytest.raises(cv.ConvertError, match=match):
        c3.stern_plane_from_cdr(data)


@pytest.mark.parametrize('speed', [0.0, -1.0, math.nan])
def test_a_speed_command_that_is_no_speed_is_refused(speed):
    with pytest.raises(cv.ConvertError, match='/remus/speed_command: expected a finite'):
        c3.speed_command_from_cdr(c3.speed_command_cdr(0, speed))


def test_the_3d_debug_vector_starts_with_the_planar_one_and_reads_by_name():
    assert c.DEBUG3D_FIELDS[:len(c.DEBUG_FIELDS)] == c.DEBUG_FIELDS
    values = c.DebugValues3D(*[float(i) for i in range(len(c.DEBUG3D_FIELDS))])
    d = cv.debug_from_cdr(cv.debug_cdr(values))
    assert d == {n: float(i) for i, n in enumerate(c.DEBUG3D_FIELDS)}


def test_a_3d_step_waits_for_all_three_commands():
    aw = Await.start(5, frozenset({'mission'}), ANSWERS3D)
    aw = aw.with_rudder(5, 0.1).with_answer(5, STERN_ANSWER, -0.2).with_ack(5, 'mission')
    assert not aw.done and aw.pending == {SPEED_ANSWER}
    aw = aw.with_answer(4, SPEED_ANSWER, 1.0)  # another stamp: ignored
    assert not aw.done
    aw = aw.with_answer(5, SPEED_ANSWER, 1.5).with_answer(5, SPEED_ANSWER, 9.0)  # a repeat: ignored
    assert aw.done and aw.delta == 0.1
    assert (aw.value(STERN_ANSWER), aw.value(SPEED_ANSWER)) == (-0.2, 1.5)


def test_the_3d_topics_are_contract_topics_a_planar_run_does_not_have():
    assert {t.name for t in c.TOPICS3D} == {'/remus/stern_plane', '/remus/speed_command'}
    assert not {t.name for t in c.TOPICS3D} & {t.name for t in c.TOPICS}
    assert c.topic_by_name('/remus/speed_command').type == 'geometry_msgs/msg/TwistStamped'


def test_a_3d_cloud_is_the_same_bytes_every_time():
    """Each 40-byte point has 3 bytes of padding after ``seabed``: they are zeros, not whatever
    the allocator left there, so bags of the same run are byte-identical (issue 11 report)."""
    import numpy as np
    from remus_msgs_py.ros.convert3d import pointcloud3d_cdr
    rng, bearing = np.array([10.0, 20.5, 33.0]), np.array([0.1, -0.2, 0.3])
    elevation, seabed = np.array([0.0, -0.3, 0.05]), np.array([False, True, False])
    first = pointcloud3d_cdr(5, rng, bearing, elevation, seabed)
    junk = np.full(4096, 0xAB, dtype=np.uint8)  # dirty the heap the next array may reuse
    del junk
    assert all(pointcloud3d_cdr(5, rng, bearing, elevation, seabed) == first for _ in range(20))
    header = len(first) - 3 * 40 - 4 - 1  # the points end the message (data, is_dense)
    pads = [first[k:k + 3] for k in range(len(first) - 1 - 3 * 40 + 37, len(first) - 1, 40)]
    assert header > 0 and pads == [b'\0\0\0'] * 3
