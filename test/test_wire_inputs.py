# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Inputs read from CDR bytes against rclpy's own deserialization of the same bytes."""
from geometry_msgs.msg import WrenchStamped
from hypothesis import given, settings, strategies as st
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from support.messages import odometry
from wbk_ros.wire.cdr import MalformedMessageError
from wbk_ros.wire.inputs import JointStateReader, OdometryReader, WrenchReader

FLOATS = st.floats(allow_nan=False, width=64)
TEXT = st.text(max_size=30)


def joint_state(frame, stamp, names, positions, velocities, efforts) -> JointState:
    msg = JointState(name=names, position=positions, velocity=velocities, effort=efforts)
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


def joint_states():
    return st.builds(
        joint_state,
        TEXT, st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 999_999_999)),
        st.lists(TEXT, max_size=40), st.lists(FLOATS, max_size=40),
        st.lists(FLOATS, max_size=40), st.lists(FLOATS, max_size=5))


def assert_reads_as_rclpy(reader: JointStateReader, msg: JointState) -> None:
    data = serialize_message(msg)
    expected = deserialize_message(data, JointState)
    got = reader.read(data)
    assert (got.sec, got.nanosec) == (expected.header.stamp.sec, expected.header.stamp.nanosec)
    assert got.names == tuple(expected.name)
    np.testing.assert_array_equal(got.positions, np.array(expected.position))
    np.testing.assert_array_equal(got.velocities, np.array(expected.velocity))
    if reader.with_efforts:
        np.testing.assert_array_equal(got.efforts, np.array(expected.effort))
    else:
        assert got.efforts == ()


@settings(max_examples=300, deadline=None)
@given(st.lists(joint_states(), min_size=1, max_size=4), st.booleans())
def test_joint_states_read_as_rclpy_reads_them(messages, with_efforts):
    reader = JointStateReader(with_efforts)
    for msg in messages + messages[:1]:
        assert_reads_as_rclpy(reader, msg)


def wrench(frame, stamp, force, torque) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z) = force
    (msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z) = torque
    return msg


@settings(max_examples=200, deadline=None)
@given(st.lists(st.builds(wrench, st.sampled_from(['', 'l_sole', 'l_sol', 'ft_sensor_frame']),
                          st.tuples(st.integers(-2**31, 2**31 - 1),
                                    st.integers(0, 999_999_999)),
                          st.tuples(FLOATS, FLOATS, FLOATS), st.tuples(FLOATS, FLOATS, FLOATS)),
                min_size=1, max_size=5))
def test_wrenches_read_as_rclpy_reads_them(messages):
    reader = WrenchReader()
    for msg in messages:
        data = serialize_message(msg)
        expected = deserialize_message(data, WrenchStamped)
        got = reader.read(data)
        assert (got.sec, got.nanosec, got.frame_id) == (
            expected.header.stamp.sec, expected.header.stamp.nanosec, expected.header.frame_id)
        force, torque = expected.wrench.force, expected.wrench.torque
        assert got.force == (force.x, force.y, force.z)
        assert got.torque == (torque.x, torque.y, torque.z)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(['a', 'bb', 'ccc', 'dddd']), max_size=6),
       st.lists(st.tuples(st.sampled_from(['', 'odom', 'xy']), st.booleans(), st.booleans(),
                          FLOATS), min_size=2, max_size=6))
def test_messages_of_the_same_shape_read_as_rclpy_reads_them(names, variants):
    """Same names, frame and array counts put every part at the same offset: the fast path."""
    reader = JointStateReader()
    for frame, with_positions, with_velocities, value in variants:
        n = len(names)
        assert_reads_as_rclpy(reader, joint_state(
            frame, (1, 2), names, [value] * n if with_positions else [],
            [-value] * n if with_velocities else [], []))


def test_a_repeated_name_list_is_recognised_and_a_changed_one_is_parsed():
    reader = JointStateReader()
    first = JointState(name=['a', 'bb'], position=[1.0, 2.0])
    assert_reads_as_rclpy(reader, first)
    cached = reader.read(serialize_message(first)).names
    assert cached is reader.read(serialize_message(JointState(name=['a', 'bb']))).names
    assert_reads_as_rclpy(reader, JointState(name=['a', 'bc'], position=[3.0, 4.0]))
    assert_reads_as_rclpy(reader, JointState(name=['a'], position=[5.0]))


def test_a_name_list_with_other_padding_bytes_is_the_same_list():
    reader = JointStateReader()
    data = bytearray(serialize_message(JointState(name=['a', 'bb'], position=[1.0, 2.0])))
    names = reader.read(bytes(data)).names
    assert data[24:30] == b'\x02\x00\x00\x00a\x00', 'the string "a", then two bytes of padding'
    data[30:32] = b'\xaa\xbb'
    assert reader.read(bytes(data)).names is names
    data[28:29] = b'b'
    assert reader.read(bytes(data)).names == ('b', 'bb')
    np.testing.assert_array_equal(reader.read(bytes(data)).positions, [1.0, 2.0])


def odometry_message(frame: str, child: str, numbers: list, sec: int) -> Odometry:
    msg = odometry(numbers[:7], numbers[7:], child, at=sec, frame=frame)
    msg.pose.covariance = np.full(36, 7.0)
    return msg


ODOMETRY_READER = OdometryReader()
"""One reader for every example: frames repeat and change from one to the next."""


@settings(max_examples=200, deadline=None)
@given(TEXT, TEXT, st.lists(FLOATS, min_size=13, max_size=13), st.integers(0, 2**31 - 1))
def test_odometry_reads_as_rclpy_reads_it(frame, child, numbers, sec):
    for values, stamp in ((numbers, sec), (numbers[::-1], sec // 2)):
        data = serialize_message(odometry_message(frame, child, values, stamp))
        expected = deserialize_message(data, Odometry)
        got = ODOMETRY_READER.read(data)
        assert (got.frame_id, got.child_frame_id) == (expected.header.frame_id,
                                                      expected.child_frame_id)
        assert (got.sec, got.nanosec) == (stamp, 0)
        assert got.position + got.orientation + got.linear + got.angular == tuple(values)


def test_odometry_naming_other_frames_of_the_same_length_is_read_afresh():
    reader = OdometryReader()
    numbers = [float(i) for i in range(13)]
    reader.read(serialize_message(odometry_message('odom', 'base', numbers, 1)))
    got = reader.read(serialize_message(odometry_message('map_', 'body', numbers[::-1], 2)))
    assert (got.frame_id, got.child_frame_id, got.sec) == ('map_', 'body', 2)
    assert got.position + got.orientation + got.linear + got.angular == tuple(numbers[::-1])


@pytest.mark.parametrize('msg, read', [
    (JointState(name=['left', 'right'], position=[1.0, 2.0], velocity=[3.0, 4.0]),
     JointStateReader().read),
    (Odometry(child_frame_id='base_link'), OdometryReader().read),
    (wrench('l_sole', (1, 2), (1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), WrenchReader().read)])
def test_every_truncation_is_refused_as_malformed(msg, read):
    data = serialize_message(msg)
    refused = 0
    for end in range(len(data)):
        try:
            read(data[:end])
        except MalformedMessageError:
            refused += 1
    unread = 4 if isinstance(msg, JointState) else 0  # the final padding rmw adds
    assert refused == len(data) - unread


@pytest.mark.parametrize('msg, reader', [
    (JointState(name=['left'], position=[1.0], velocity=[3.0]), JointStateReader),
    (Odometry(child_frame_id='base_link'), OdometryReader),
    (WrenchStamped(), WrenchReader)])
def test_a_big_endian_payload_is_refused_not_misread(msg, reader):
    data = serialize_message(msg)
    read = reader().read
    read(data)
    with pytest.raises(MalformedMessageError, match='not little-endian CDR .encapsulation 0000'):
        read(b'\x00\x00' + data[2:])
