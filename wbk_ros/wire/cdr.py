# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Plain little-endian CDR, as rmw serializes ROS 2 messages: the one home of its rules.

A payload starts with a 4-byte encapsulation header; alignment counts from the byte after it.
Every stamped message starts with a std_msgs/Header, so its stamp sits at a fixed offset.
"""

import struct

from wbk_ros.core.errors import StateError, WbkError

CDR_LITTLE_ENDIAN = b'\x00\x01\x00\x00'
"""Encapsulation header of a plain little-endian CDR payload; alignment counts after it."""
HEADER_SIZE = len(CDR_LITTLE_ENDIAN)
STAMP_OFFSET = HEADER_SIZE
"""A std_msgs/Header, and so its stamp, starts the payload of every stamped message."""
STAMP = struct.Struct('<iI')
"""builtin_interfaces/Time: int32 sec, uint32 nanosec."""
STAMP_BYTES = slice(STAMP_OFFSET, STAMP_OFFSET + STAMP.size)
"""Where a stamped message's stamp lies in its bytes: write STAMP.pack(sec, nanosec) there."""
FRAME_ID = STAMP_OFFSET + STAMP.size
"""Where a stamped message's header frame_id (its length first) starts."""
UINT32 = struct.Struct('<I')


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


ENCAPSULATION = CDR_LITTLE_ENDIAN[:2]
"""The two bytes that name the representation: plain CDR, little-endian."""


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
