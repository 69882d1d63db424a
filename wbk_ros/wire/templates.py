# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Output messages kept serialized: written once as CDR, then only their numbers are patched.

rclpy's serialization of a 60-pose PoseArray costs hundreds of times a patch of its numbers
(`python bench/libraries.py` times rclpy, rosbags and this side by side); the bytes of every
output of the node differ between updates only in the header stamp and in one trailing block of
float64 values (poses, point, vector, twist, array data). `SerializedMessage` lays the bytes out
once, checks them by deserializing with rclpy, and then writes new values straight into them, so
`publish()` hands rclpy finished bytes. Alignment padding is zero (rclpy leaves it as whatever
its buffer held).
"""

from typing import Callable, Optional, Sequence

from geometry_msgs.msg import (
    PointStamped,
    PoseArray,
    PoseStamped,
    TwistStamped,
    TwistWithCovarianceStamped,
    Vector3Stamped,
)
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64MultiArray, UInt8MultiArray

from wbk_ros.wire.cdr import CdrWriter, LayoutError, STAMP, STAMP_OFFSET, write_stamp

PROBE_STAMP = (0x1A2B3C4D, 0x05060708)
"""The stamp a layout is checked with: every byte of it differs from a zero stamp's."""


def _labelled_array_fields(writer: CdrWriter, msg: Float64MultiArray) -> None:
    writer.uint32(len(msg.layout.dim))
    for dim in msg.layout.dim:
        writer.string(dim.label)
        writer.uint32(dim.size)
        writer.uint32(dim.stride)
    writer.uint32(msg.layout.data_offset)
    writer.uint32(len(msg.data))


LEADING_FIELDS = {
    PoseArray: lambda writer, msg: (writer.header(msg), writer.uint32(len(msg.poses))),
    PointStamped: CdrWriter.header,
    PoseStamped: CdrWriter.header,
    Vector3Stamped: CdrWriter.header,
    TwistStamped: CdrWriter.header,
    TwistWithCovarianceStamped: CdrWriter.header,
    Odometry: lambda writer, msg: (writer.header(msg), writer.string(msg.child_frame_id)),
    Float64MultiArray: _labelled_array_fields,
    UInt8MultiArray: _labelled_array_fields,
}
"""What precedes the trailing block of numbers, per message type (the sequence length included)."""
DTYPES = {UInt8MultiArray: np.dtype('u1')}
"""The trailing numbers' type where they are not float64."""


class SerializedMessage:
    """The CDR bytes of one message whose stamp and trailing numbers can be rewritten."""

    def __init__(self, prototype, fill: Callable[[object, np.ndarray], None], shape: tuple):
        """
        Lay out `prototype` as CDR, its last fields being numbers of `shape` set by `fill`.

        The bytes are checked once: filled with marker values, rclpy must read them back as it
        reads its own serialization of `prototype` filled with the same values, or LayoutError
        is raised.
        """
        msg_type = type(prototype)
        dtype = DTYPES.get(msg_type, np.dtype('<f8'))
        count = int(np.prod(shape))
        markers = (np.arange(1, count + 1) % 251 if dtype.kind == 'u'
                   else np.pi * np.arange(1, count + 1)).astype(dtype).reshape(shape)
        fill(prototype, markers)
        if hasattr(prototype, 'header'):
            prototype.header.stamp.sec, prototype.header.stamp.nanosec = PROBE_STAMP
        writer = CdrWriter()
        LEADING_FIELDS[msg_type](writer, prototype)
        offset = writer.values(markers.size, dtype.itemsize)
        self.buffer = writer.data
        """The message's CDR bytes (a bytearray), patched in place; publish it as it is."""
        self.values = np.frombuffer(
            self.buffer, dtype=dtype, count=markers.size, offset=offset).reshape(shape)
        """Writable view, of `shape`, of the trailing numbers inside `buffer`."""
        self.values[:] = markers
        if (deserialize_message(self.serialized(), msg_type)
                != deserialize_message(serialize_message(prototype), msg_type)):
            raise LayoutError(f'{msg_type.__name__} laid out as CDR does not read back')

    def stamp(self, sec: int, nanosec: int) -> None:
        """Set the header stamp of a stamped message."""
        write_stamp(self.buffer, sec, nanosec)

    def serialized(self) -> bytes:
        """Return the message's CDR bytes."""
        return bytes(self.buffer)


def stamp_messages(messages: Sequence[SerializedMessage], sec: int, nanosec: int) -> None:
    """Set the header stamp of several stamped messages."""
    pack_into = STAMP.pack_into
    for message in messages:
        pack_into(message.buffer, STAMP_OFFSET, sec, nanosec)


class FramedMessage:
    """A SerializedMessage with a header frame_id, laid out again when the frame_id changes."""

    def __init__(self, build: Callable[[], object], fill: Callable[[object, np.ndarray], None],
                 shape: tuple):
        self._build, self._fill, self._shape = build, fill, shape
        self._frame_id: Optional[str] = None
        self._message: Optional[SerializedMessage] = None

    def frame(self, frame_id: str) -> SerializedMessage:
        """Return the serialized message with `frame_id` in its header."""
        if frame_id != self._frame_id:
            prototype = self._build()
            prototype.header.frame_id = frame_id
            self._message = SerializedMessage(prototype, self._fill, self._shape)
            self._frame_id = frame_id
        return self._message
