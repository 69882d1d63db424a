# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The node's CDR bytes are byte for byte rclpy's own serialization of the same message.

rclpy leaves CDR alignment padding as whatever its buffer held (seen: b'clp'); the node writes
zeros there. So the bytes must be equal everywhere but at the padding positions this test
computes from the CDR alignment rules, where the node's bytes must be zero.
"""
import logging

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped, Vector3Stamped
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64MultiArray
from support.kinematics_reference import random_state
from support.messages import joint_state_of, odometry
from support.recording_sink import RecordingSink
from wbk_ros.core import WholeBodyKinematics
from wbk_ros.pipeline.config.parameters import config_from_values
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor
from wbk_ros.wire import conversions
from wbk_ros.wire.cdr import LayoutError, STAMP, STAMP_BYTES
from wbk_ros.wire.diagnostic_cdr import diagnostic_array_cdr
from wbk_ros.wire.templates import (
    FramedMessage,
    SerializedMessage,
)

FLOATS = st.floats(allow_nan=False, width=64)
FRAMES = st.text(max_size=40)
STAMPS = st.tuples(st.integers(-2**31, 2**31 - 1), st.integers(0, 999_999_999))


def values(shape):
    return st.lists(FLOATS, min_size=int(np.prod(shape)), max_size=int(np.prod(shape))).map(
        lambda xs: np.array(xs, dtype=float).reshape(shape))


def aligned(position: int, size: int) -> int:
    """Next position aligned to `size`, counting after the 4-byte encapsulation header."""
    return position + (-(position - 4)) % size


def string_end(position: int, text: str) -> int:
    """End of a CDR string; rclpy cuts strings at a NUL."""
    return aligned(position, 4) + 4 + len(text.split('\x00', 1)[0].encode()) + 1


def cdr_padding(msg, values: int) -> set:
    """Byte positions that CDR alignment leaves as padding in the serialized `msg`."""
    gaps, position = [], 4
    if hasattr(msg, 'header'):
        position = string_end(4 + 8, msg.header.frame_id)
    if isinstance(msg, PoseArray):
        gaps.append((position, aligned(position, 4)))
        position = aligned(position, 4) + 4
    if isinstance(msg, Float64MultiArray):
        position += 4
        for dim in msg.layout.dim:
            gaps.append((position, aligned(position, 4)))
            position = string_end(position, dim.label)
            gaps.append((position, aligned(position, 4)))
            position = aligned(position, 4) + 8
        position += 8
    if values:
        gaps.append((position, aligned(position, 8)))
    return {i for start, end in gaps for i in range(start, end)}


def assert_same_bytes(ours: bytes, msg, values: int) -> None:
    theirs = serialize_message(msg)
    assert len(ours) == len(theirs)
    padding = cdr_padding(msg, values)
    assert all(ours[i] == 0 for i in padding)
    assert [i for i in range(len(ours)) if ours[i] != theirs[i]] == sorted(
        i for i in padding if ours[i] != theirs[i])
    assert deserialize_message(ours, type(msg)) == deserialize_message(theirs, type(msg))


def patched(framed: FramedMessage, frame: str, stamp: tuple, numbers: np.ndarray) -> bytes:
    message = framed.frame(frame)
    message.buffer[STAMP_BYTES] = STAMP.pack(*stamp)
    message.values[:] = numbers
    return message.serialized()


def stamped(msg, frame: str, stamp: tuple):
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 70).flatmap(lambda n: values((n, 7))), FRAMES, STAMPS, FRAMES)
def test_pose_array_bytes(poses, frame, stamp, first_frame):
    framed = FramedMessage(lambda: conversions.pose_array(len(poses)),
                           conversions.fill_pose_array, poses.shape)
    framed.frame(first_frame)
    msg = conversions.pose_array(len(poses))
    conversions.fill_pose_array(msg, poses)
    assert_same_bytes(patched(framed, frame, stamp, poses), stamped(msg, frame, stamp),
                      poses.size)


@settings(max_examples=100, deadline=None)
@given(values((3,)), values((6,)), FRAMES, STAMPS)
def test_point_vector_twist_bytes(vector, twist, frame, stamp):
    for msg_type, fill, numbers in ((PointStamped, conversions.fill_point, vector),
                                    (Vector3Stamped, conversions.fill_vector, vector),
                                    (TwistStamped, conversions.fill_twist, twist)):
        msg = msg_type()
        fill(msg, numbers)
        framed = FramedMessage(msg_type, fill, numbers.shape)
        assert_same_bytes(patched(framed, frame, stamp, numbers), stamped(msg, frame, stamp),
                          numbers.size)


@settings(max_examples=100, deadline=None)
@given(st.tuples(st.integers(0, 5), st.integers(0, 45)).flatmap(
    lambda shape: st.tuples(st.just(shape), values(shape))))
def test_labelled_array_bytes(shape_and_values):
    shape, numbers = shape_and_values
    serialized = SerializedMessage(conversions.labelled_array(('row', 'column'), shape),
                                   conversions.fill_array, shape)
    serialized.values[:] = numbers
    msg = conversions.labelled_array(('row', 'column'), shape)
    conversions.fill_array(msg, numbers)
    assert_same_bytes(serialized.serialized(), msg, numbers.size)


def test_a_message_whose_values_are_not_last_is_refused():
    def fill_header_only(msg, numbers):
        msg.header.frame_id = 'x' * len(numbers)

    with pytest.raises(LayoutError, match='PointStamped'):
        SerializedMessage(PointStamped(), fill_header_only, (3,))


@pytest.mark.parametrize('reference_frame', ['LOCAL_WORLD_ALIGNED', 'LOCAL'])
def test_every_output_is_rclpy_serialization_of_the_same_message(talos, reference_frame):
    contacts = ['left_sole_link', 'right_sole_link']
    sink = RecordingSink()
    processor = InputProcessor(config_from_values({
        'contact_frames': contacts, 'reference_frame': reference_frame,
        'publish_jacobians': True}), sink, lambda: 0, ThrottledLog(logging.getLogger('test')))
    processor.use_model(talos)
    q, v = random_state(talos, np.random.default_rng(5))
    processor.on_odometry(serialize_message(
        odometry(q[:7], v[:6], 'base_link', 3.25, frame='map')), 0)
    msg = joint_state_of(talos, q, v, 3.25)
    processor.on_joint_state(serialize_message(msg), 0)
    k = WholeBodyKinematics(talos, contact_frames=contacts,
                            reference_frame=reference_frame).update(q, v)
    stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
    poses = conversions.pose_array(len(talos.link_names))
    conversions.fill_pose_array(poses, k.link_poses())
    com, com_velocity = PointStamped(), Vector3Stamped()
    conversions.fill_point(com, k.com())
    conversions.fill_vector(com_velocity, k.com_velocity())
    residual = conversions.labelled_array(('contact', 'component'), (2, 3))
    conversions.fill_array(residual, k.contact_residual())
    jacobian = conversions.labelled_array(('row', 'column'), (6, talos.nv))
    conversions.fill_array(jacobian, k.contact_jacobian())
    expected = {'~/link_poses': stamped(poses, 'map', stamp),
                '~/com': stamped(com, 'map', stamp),
                '~/com_velocity': stamped(com_velocity, 'map', stamp),
                '~/contact_residual': residual, '~/contact_jacobian': jacobian}
    counts = {'~/link_poses': 7 * len(talos.link_names), '~/com': 3, '~/com_velocity': 3,
              '~/contact_residual': 6, '~/contact_jacobian': 6 * talos.nv}
    for topic, msg in expected.items():
        assert len(sink.payloads(topic)) == 1, topic
        assert_same_bytes(sink.payloads(topic)[0], msg, counts[topic])
    for contact, twist in zip(contacts, k.contact_velocities()):
        msg = TwistStamped()
        conversions.fill_twist(msg, twist)
        frame = contact if reference_frame == 'LOCAL' else 'map'
        payloads = sink.payloads(f'~/contacts/{contact}/twist')
        assert len(payloads) == 1
        assert_same_bytes(payloads[0], stamped(msg, frame, stamp), 6)


def test_a_diagnostic_array_serializes_to_the_same_bytes_each_time():
    msg = DiagnosticArray()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    msg.header.frame_id = 'odd'
    for level, name in ((0, 'a'), (1, '/wbk: inputs'), (2, 'xyz\u00e9'), (3, '')):
        msg.status.append(DiagnosticStatus(
            level=bytes((level,)), name=name, message='m' * level, hardware_id='hw' * level,
            values=[KeyValue(key='k' * i, value='v' * (3 - i)) for i in range(level + 1)]))
    data = diagnostic_array_cdr(msg)
    assert deserialize_message(data, DiagnosticArray) == msg
    assert len(data) == len(serialize_message(msg))
    assert diagnostic_array_cdr(deserialize_message(data, DiagnosticArray)) == data
