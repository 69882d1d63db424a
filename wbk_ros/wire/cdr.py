# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Plain little-endian CDR, as rmw serializes ROS 2 messages: the one home of its rules.

A payload starts with a 4-byte encapsulation header; alignment counts from the byte after it.
Every stamped message starts with a std_msgs/Header, so its stamp sits at a fixed offset.
`CdrReader` walks bytes, `CdrWriter` appends them; nothing outside `wire/` needs an offset.
"""

import struct

from wbk_ros.core.errors import StateError, WbkError

CDR_LITTLE_ENDIAN = b'\x00\x01\x00\x00'
"""Encapsulation header of a plain little-endian CDR payload; alignment counts after it."""
ENCAPSULATION = CDR_LITTLE_ENDIAN[:2]
"""The two bytes that name the representation: plain CDR, little-endian."""
HEADER_SIZE = len(CDR_LITTLE_ENDIAN)
STAMP_OFFSET = HEADER_SIZE
"""A std_msgs/Header, and so its stamp, starts the payload of every stamped message."""
STAMP = struct.Struct('<iI')
"""builtin_interfaces/Time: int32 sec, uint32 nanosec."""
STAMP_BYTES = slice(STAMP_OFFSET, STAMP_OFFSET + STAMP.size)
"""Where a stamped message's stamp lies in its bytes."""
STAMP_END = STAMP_OFFSET + STAMP.size
"""The smallest stamped message holds this many bytes."""
FRAME_ID = STAMP_END
"""Where a stamped message's header frame_id (its length first) starts."""
UINT32 = struct.Struct('<I')
INT32 = struct.Struct('<i')
FLOAT64 = struct.Struct('<d')


class MalformedMessageError(StateError):
    """The bytes are no whole little-endian CDR message: they end early or a length overruns."""

    reason = 'malformed'


class LayoutError(WbkError):
    """The bytes laid out for a message do not deserialize to that message."""


def padding(position: int, size: int) -> int:
    """Bytes of padding before a `size`-aligned primitive at byte `position` of a payload."""
    return -(position - HEADER_SIZE) % size


def aligned(position: int, size: int) -> int:
    """Return `position` advanced to the next `size`-aligned byte of a payload."""
    return position + padding(position, size)


def not_little_endian(data: bytes, what: str) -> MalformedMessageError:
    """Return the error for bytes whose encapsulation is not little-endian CDR."""
    return MalformedMessageError(
        f'{what} is not little-endian CDR (encapsulation {bytes(data[:2]).hex() or "none"})')


def doubles(count: int) -> struct.Struct:
    """Return the layout of `count` little-endian float64 values."""
    return struct.Struct(f'<{count}d')


def doubles_offset(count_at: int, count: int) -> int:
    """Return where a float64 sequence's values start: after its count, 8-aligned when any."""
    start = count_at + 4
    return aligned(start, 8) if count else start


def read_stamp(data: bytes) -> tuple:
    """Return the (sec, nanosec) header stamp of a stamped message's bytes."""
    return STAMP.unpack_from(data, STAMP_OFFSET)


def write_stamp(buffer: bytearray, sec: int, nanosec: int) -> None:
    """Write the header stamp of a stamped message's bytes in place."""
    STAMP.pack_into(buffer, STAMP_OFFSET, sec, nanosec)


class CdrReader:
    """Walks CDR bytes, aligned as CDR requires; MalformedMessageError where they end early."""

    def __init__(self, data: bytes, position: int):
        self.data, self.position = data, position

    def align(self, size: int) -> None:
        """Skip the padding before a `size`-aligned primitive."""
        self.position += padding(self.position, size)

    def aligned(self, size: int) -> int:
        """Align, and return the position."""
        self.align(size)
        return self.position

    def _take(self, size: int) -> int:
        start = self.position
        if start + size > len(self.data):
            raise MalformedMessageError(f'message ends at byte {len(self.data)}, '
                                        f'{start + size} needed')
        self.position += size
        return start

    def uint32(self) -> int:
        """Read an unsigned 32-bit integer."""
        self.align(4)
        return UINT32.unpack_from(self.data, self._take(4))[0]

    def string(self) -> str:
        """Return the next string; its length counts the NUL."""
        size = self.uint32()
        start = self._take(size)
        return self.data[start:start + size - 1].decode(errors='replace') if size else ''

    def skip_string(self) -> None:
        """Step over a string."""
        self._take(self.uint32())

    def float64s(self) -> tuple:
        """Read a float64 sequence."""
        count_at = self.aligned(4)
        count = self.uint32()
        self.position = doubles_offset(count_at, count)
        start = self._take(8 * count)
        return doubles(count).unpack_from(self.data, start)


class CdrWriter:
    """Appends little-endian CDR primitives, aligned as CDR requires, padding with zeros."""

    def __init__(self):
        self.data = bytearray(CDR_LITTLE_ENDIAN)

    def _align(self, size: int) -> None:
        self.data += bytes(padding(len(self.data), size))

    def uint32(self, value: int) -> None:
        """Append an unsigned 32-bit integer."""
        self._align(4)
        self.data += UINT32.pack(value)

    def int32(self, value: int) -> int:
        """Append a signed 32-bit integer; return where it is."""
        self._align(4)
        offset = len(self.data)
        self.data += INT32.pack(value)
        return offset

    def boolean(self, value: bool) -> None:
        """Append a bool: one byte."""
        self.data += b'\x01' if value else b'\x00'

    def string(self, text: str) -> None:
        """Append a string: UTF-8 length with the NUL, bytes, NUL; cut at a NUL, as rclpy does."""
        encoded = text.split('\x00', 1)[0].encode()
        self.uint32(len(encoded) + 1)
        self.data += encoded + b'\x00'

    def stamp(self, sec: int, nanosec: int) -> int:
        """Append a builtin_interfaces/Time; return where it is."""
        self._align(4)
        offset = len(self.data)
        self.data += STAMP.pack(sec, nanosec)
        return offset

    def header(self, msg) -> None:
        """Append the std_msgs/Header of `msg`."""
        self.stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)
        self.string(msg.header.frame_id)

    def values(self, count: int, itemsize: int = 8) -> int:
        """Append `count` zeroed numbers, aligned when there are any; return where they start."""
        if count:
            self._align(itemsize)
        offset = len(self.data)
        self.data += bytes(itemsize * count)
        return offset

    def float64s_at(self, offset: int, values) -> None:
        """Overwrite float64 values appended before, from byte `offset`."""
        self.data[offset:offset + 8 * len(values)] = doubles(len(values)).pack(*values)


class HeaderFrame:
    """A stamped message's header frame_id, found again where the last message had it."""

    def __init__(self, what: str):
        self.what = what
        """The message type, for refusals."""
        self.frame_id = ''
        self.values_at = 0
        """Where the float64 fields after the frame begin."""
        self._bytes = b''

    def locate(self, data: bytes, values_size: int) -> None:
        """Find the frame and its values (refusing bytes that end before them) in `data`."""
        if data[:2] != ENCAPSULATION:
            raise not_little_endian(data, self.what)
        known = self._bytes
        if not known or data[FRAME_ID:FRAME_ID + len(known)] != known:
            if len(data) < FRAME_ID + 4:
                raise MalformedMessageError(f'{len(data)} bytes cannot hold a {self.what}')
            reader = CdrReader(data, FRAME_ID)
            frame_id = reader.string()
            self._bytes, self.frame_id = data[FRAME_ID:reader.position], frame_id
            self.values_at = reader.aligned(8)
        end = self.values_at + values_size
        if end > len(data):
            raise MalformedMessageError(f'message ends at byte {len(data)}, {end} needed')
