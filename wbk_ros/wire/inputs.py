# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
JointState, Odometry and WrenchStamped read from their CDR bytes (raw=True subscriptions).

Turning each message into Python objects costs rclpy more than the kinematics (a Talos
JointState: `python bench/libraries.py` times rclpy's and rosbags' reading against this). Only
the fields the node uses are read. A joint message's name list is the same message after
message, so its bytes are compared with the last list's and parsed only when they differ; a
message of the same shape as the last one is read at the offsets found then. An Odometry naming
the same frames as the last one has its pose and twist where that one had them.
"""

import struct
from typing import NamedTuple, Optional, Sequence

import numpy as np

from wbk_ros.wire.cdr import (
    aligned,
    CdrReader,
    doubles,
    doubles_offset,
    ENCAPSULATION,
    FRAME_ID,
    HeaderFrame,
    MalformedMessageError,
    not_little_endian,
    STAMP,
    STAMP_OFFSET,
    UINT32,
)

COVARIANCE_BYTES = 36 * 8
POSE_AND_TWIST = struct.Struct(f'<7d{COVARIANCE_BYTES}x6d')
"""An Odometry's pose, its covariance (skipped) and its twist: one block after the frames."""
TWIST_COVARIANCE = struct.Struct('<36d')
"""An Odometry's twist covariance, right after its twist."""
WRENCH = struct.Struct('<6d')
"""A Wrench: force, then torque."""


class JointMessage(NamedTuple):
    """The fields of a sensor_msgs/JointState the node uses; empty arrays mean absent."""

    sec: int
    nanosec: int
    names: tuple
    positions: Sequence[float]
    """A float64 memoryview of the message's bytes where its layout repeats, else a tuple."""
    velocities: Sequence[float]
    efforts: tuple
    """Read only by a reader made `with_efforts`; () otherwise."""


class OdometryMessage(NamedTuple):
    """The fields of a nav_msgs/Odometry the node uses; the twist is in child_frame_id."""

    sec: int
    nanosec: int
    frame_id: str
    child_frame_id: str
    values: tuple
    """Pose then twist: x y z, qx qy qz qw, linear, angular (13 values)."""
    twist_covariance: tuple = ()
    """Row-major 6 x 6, read only by a reader made `with_twist_covariance`; () otherwise."""

    @property
    def position(self) -> tuple:
        """Return the base position [m]."""
        return self.values[:3]

    @property
    def orientation(self) -> tuple:
        """Return the base orientation as a unit quaternion [qx, qy, qz, qw]."""
        return self.values[3:7]

    @property
    def linear(self) -> tuple:
        """Return the linear velocity [m/s] in child_frame_id."""
        return self.values[7:10]

    @property
    def angular(self) -> tuple:
        """Return the angular velocity [rad/s] in child_frame_id."""
        return self.values[10:]


class WrenchMessage(NamedTuple):
    """A geometry_msgs/WrenchStamped: force [N] and torque [N m] in `frame_id`."""

    sec: int
    nanosec: int
    frame_id: str
    force: tuple
    torque: tuple


class _Layout(NamedTuple):
    """
    Offsets of one JointState's parts, valid for a message of the same shape.

    Same length, same frame_id length, the same name list and the same array counts put every
    part at the same offset, since each offset follows from the ones before it.
    """

    size: int
    names_at: int
    positions_count_at: int
    n_positions: int
    velocities_count_at: int
    n_velocities: int
    positions_at: int
    velocities_at: int
    """Where the float64 values start."""
    efforts_at: int
    """Where the effort values start: the rest of the message (its size fixes their count)."""
    effort_values: struct.Struct

    @classmethod
    def of(cls, size: int, names_at: int, positions_count_at: int, n_positions: int,
           velocities_count_at: int, n_velocities: int, efforts_count_at: int,
           n_efforts: int) -> '_Layout':
        """Build the layout, working out where each array's values start."""
        return cls(size, names_at, positions_count_at, n_positions, velocities_count_at,
                   n_velocities, doubles_offset(positions_count_at, n_positions),
                   doubles_offset(velocities_count_at, n_velocities),
                   doubles_offset(efforts_count_at, n_efforts), doubles(n_efforts))

    def matches(self, data: bytes) -> bool:
        """Tell whether `data`, of a name list checked apart, has its parts where these are."""
        if len(data) != self.size:
            return False
        frame_end = FRAME_ID + 4 + UINT32.unpack_from(data, FRAME_ID)[0]
        return (aligned(frame_end, 4) == self.names_at
                and UINT32.unpack_from(data, self.positions_count_at)[0] == self.n_positions
                and UINT32.unpack_from(data, self.velocities_count_at)[0] == self.n_velocities)


class JointStateReader:
    """Reads JointState bytes, remembering the bytes and names of the last name list."""

    def __init__(self, with_efforts: bool = False):
        self.with_efforts = with_efforts
        """Read the effort array too (contact detection from efforts); skipped otherwise."""
        self._names: tuple = ()
        self._known: Optional[bytes] = None
        """The last name list's bytes, alignment padding zeroed."""
        self._raw = b''
        """The last name list's bytes as they came, padding included: most publishers repeat it."""
        self._mask = np.zeros(0, dtype=np.uint8)
        """0 at the name list's padding bytes (publishers leave them unset), 0xFF elsewhere."""
        self._scratch = np.zeros(0, dtype=np.uint8)
        self._layout: Optional[_Layout] = None
        """Where the last message kept its parts."""

    def read(self, data: bytes) -> JointMessage:
        """Return the stamp, names, positions, velocities (and efforts) of a JointState."""
        if len(data) < FRAME_ID + 4:
            raise MalformedMessageError(f'{len(data)} bytes cannot hold a JointState')
        if data[:2] != ENCAPSULATION:
            raise not_little_endian(data, 'JointState')
        sec, nanosec = STAMP.unpack_from(data, STAMP_OFFSET)
        layout = self._layout
        if (layout is not None and layout.matches(data)
                and self._names_match(data, layout.names_at)):
            view = memoryview(data)
            return JointMessage(sec, nanosec, self._names,
                                _doubles_at(view, layout.positions_at, layout.n_positions),
                                _doubles_at(view, layout.velocities_at, layout.n_velocities),
                                layout.effort_values.unpack_from(data, layout.efforts_at)
                                if self.with_efforts else ())
        reader = CdrReader(data, FRAME_ID)
        reader.skip_string()
        reader.align(4)
        names_at = reader.position
        if self._names_match(data, names_at):
            reader.position += len(self._mask)
        else:
            self._parse_names(reader)
        positions_at = reader.aligned(4)
        positions = reader.float64s()
        velocities_at = reader.aligned(4)
        velocities = reader.float64s()
        efforts_at = reader.aligned(4)
        efforts = reader.float64s()
        self._layout = _Layout.of(len(data), names_at, positions_at, len(positions),
                                  velocities_at, len(velocities), efforts_at, len(efforts))
        return JointMessage(sec, nanosec, self._names, positions, velocities,
                            efforts if self.with_efforts else ())

    def repeat_layout(self) -> Optional[tuple]:
        """
        Return where the last message kept its parts, for a compiled reader of the next ones.

        (size, names_at, positions_count_at, velocities_count_at, count, positions_at,
        velocities_at), then the name list's (bytes as they came, mask, masked bytes): for a
        message with a position and a velocity for each name, efforts not read; None otherwise.
        """
        layout, count = self._layout, len(self._names)
        if (layout is None or self.with_efforts or not count
                or not layout.n_positions == layout.n_velocities == count):
            return None
        return ((layout.size, layout.names_at, layout.positions_count_at,
                 layout.velocities_count_at, count, layout.positions_at, layout.velocities_at),
                (self._raw, self._mask.tobytes(), self._known))

    def _names_match(self, data: bytes, start: int) -> bool:
        """
        Tell whether the last name list is at `start`, comparing every byte but padding.

        CDR of a string sequence delimits itself (a count, then each length), so equal bytes
        mean equal names.
        """
        size = len(self._mask)
        if self._known is None or start + size > len(data):
            return False
        if data.startswith(self._raw, start):
            return True
        raw = data[start:start + size]
        window = np.frombuffer(data, dtype=np.uint8, count=size, offset=start)
        np.bitwise_and(window, self._mask, out=self._scratch)
        if self._scratch.tobytes() != self._known:
            return False
        self._raw = raw
        return True

    def _parse_names(self, reader: CdrReader) -> tuple:
        start, padding, names = reader.position, [], []
        for _ in range(reader.uint32()):
            before = reader.position
            reader.align(4)
            padding.extend(range(before - start, reader.position - start))
            names.append(reader.string())
        block = np.frombuffer(reader.data, dtype=np.uint8, count=reader.position - start,
                              offset=start)
        self._mask = np.full(len(block), 0xFF, dtype=np.uint8)
        self._mask[padding] = 0
        self._known = (block & self._mask).tobytes()
        self._raw = block.tobytes()
        self._scratch = np.empty_like(self._mask)
        self._names = tuple(names)
        return self._names


def _doubles_at(view: memoryview, start: int, count: int) -> Sequence[float]:
    """Return `count` float64 values at byte `start` of a message, viewed, not copied."""
    return view[start:start + 8 * count].cast('d') if count else ()


class _OdometryLayout(NamedTuple):
    """Where one Odometry's frame names ended and its pose began; valid while they repeat."""

    size: int
    frame_id: bytes
    """The header frame_id as it came: its length, then its text."""
    child_at: int
    child_frame_id: bytes
    values_at: int
    names: tuple
    """(frame_id, child_frame_id) as text."""

    @classmethod
    def of(cls, data: bytes) -> '_OdometryLayout':
        """Find the layout of `data`, refusing bytes that end before its last field."""
        if len(data) < FRAME_ID:
            raise MalformedMessageError(f'{len(data)} bytes cannot hold an Odometry')
        reader = CdrReader(data, FRAME_ID)
        frame_id = reader.string()
        frame_end = reader.position
        child_at = reader.aligned(4)
        child_frame_id = reader.string()
        child_end = reader.position
        values_at = reader.aligned(8)
        end = values_at + POSE_AND_TWIST.size + COVARIANCE_BYTES
        if end > len(data):
            raise MalformedMessageError(f'message ends at byte {len(data)}, {end} needed')
        return cls(len(data), data[FRAME_ID:frame_end], child_at, data[child_at:child_end],
                   values_at, (frame_id, child_frame_id))

    def pose_of(self, data: bytes) -> tuple:
        """Return the pose of `data`, laid out as this: [x y z qx qy qz qw]."""
        return POSE_AND_TWIST.unpack_from(data, self.values_at)[:7]

    def matches(self, data: bytes) -> bool:
        """Tell whether `data` names the same frames, so its parts sit where these are."""
        child_at = self.child_at
        return (len(data) == self.size
                and data[FRAME_ID:FRAME_ID + len(self.frame_id)] == self.frame_id
                and data[child_at:child_at + len(self.child_frame_id)] == self.child_frame_id)


def odometry_pose(data: bytes) -> tuple:
    """Return the pose [x y z qx qy qz qw] of a serialized Odometry."""
    return _OdometryLayout.of(data).pose_of(data)


class OdometryReader:
    """Reads Odometry bytes, remembering where the last message's frame names put its pose."""

    def __init__(self, with_twist_covariance: bool = False):
        self.with_twist_covariance = with_twist_covariance
        """Read the twist covariance too (leg odometry propagates it); skipped otherwise."""
        self._layout: Optional[_OdometryLayout] = None

    def read(self, data: bytes) -> OdometryMessage:
        """Return the stamp, frames, pose and twist of a serialized Odometry."""
        if data[:2] != ENCAPSULATION:
            raise not_little_endian(data, 'Odometry')
        layout = self._layout
        if layout is None or not layout.matches(data):
            layout = self._layout = _OdometryLayout.of(data)
        values = POSE_AND_TWIST.unpack_from(data, layout.values_at)
        sec, nanosec = STAMP.unpack_from(data, STAMP_OFFSET)
        covariance = (TWIST_COVARIANCE.unpack_from(data, layout.values_at + POSE_AND_TWIST.size)
                      if self.with_twist_covariance else ())
        return OdometryMessage(sec, nanosec, *layout.names, values, covariance)

    def repeat_layout(self) -> Optional[tuple]:
        """
        Return where the last message kept its parts, for a compiled reader of the next ones.

        ((size, child_at, values_at), frame_id bytes, child_frame_id bytes: each its length,
        then its text), with the twist covariance not read; None otherwise.
        """
        layout = self._layout
        if layout is None or self.with_twist_covariance:
            return None
        return ((layout.size, layout.child_at, layout.values_at), layout.frame_id,
                layout.child_frame_id)


class WrenchReader:
    """Reads WrenchStamped bytes: its frame is found again where the last message had it."""

    def __init__(self):
        self._frame = HeaderFrame('WrenchStamped')

    def read(self, data: bytes) -> WrenchMessage:
        """Return the stamp, frame, force and torque of a serialized WrenchStamped."""
        frame = self._frame
        frame.locate(data, WRENCH.size)
        values = WRENCH.unpack_from(data, frame.values_at)
        sec, nanosec = STAMP.unpack_from(data, STAMP_OFFSET)
        return WrenchMessage(sec, nanosec, frame.frame_id, values[:3], values[3:])
