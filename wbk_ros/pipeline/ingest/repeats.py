# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The fast paths: a message laid out like the last one of its stream is taken in one C call.

A taker holds the index maps, the offsets and the stream (RobotState.repeat_taker and
base_taker). It is replaced when its stream's layout changes and dropped with the state, the
reader or the streams; the joint takers all go when a message leaves a joint's velocity unknown
(a taker's message would then change what is known). The long way (read, then set) stays the
reference.
"""

from wbk_ros.core import RobotState
from wbk_ros.pipeline.ingest.streams import Stream
from wbk_ros.wire.inputs import JointStateReader, OdometryReader

MAX_REPEATS = 4
"""Streams whose next message is tried in one compiled call before it is read."""
NO_REPEAT = (None, None)
"""No odometry layout known, so no take."""


class Repeats:
    """The takers on offer: joint states per stream (newest first), and odometry."""

    def __init__(self):
        self.joints: tuple = ()
        """(take, stream, layout) of the last streams, newest first."""
        self.base: tuple = NO_REPEAT
        """(take, layout): the odometry take (None where not offered) for odometry laid out as
        the last one taken."""

    def forget(self) -> None:
        """Drop every taker (a new state, reader or set of streams)."""
        self.joints, self.base = (), NO_REPEAT

    def forget_base(self) -> None:
        """Drop the odometry taker (a new reader or base frame)."""
        self.base = NO_REPEAT

    def forget_joints(self) -> None:
        """Drop the joint takers (a new reader, or the streams forgotten)."""
        self.joints = ()

    def offer_joints(self, state: RobotState, reader: JointStateReader, names: tuple,
                     stream: Stream) -> None:
        """Let the next message of `stream`, laid out like the one just read, be taken."""
        if not state.joint_velocities_complete:
            self.joints = ()
            return
        layout = reader.repeat_layout()
        if any(known is stream and known_layout == layout
               for _, known, known_layout in self.joints):
            return
        others = tuple(repeat for repeat in self.joints if repeat[1] is not stream)
        take = None if layout is None else state.repeat_taker(names, layout)
        self.joints = (others if take is None
                       else ((take, stream, layout), *others[:MAX_REPEATS - 1]))

    def offer_base(self, state: RobotState, reader: OdometryReader) -> None:
        """Let the next odometry laid out like the one just read be taken (a new layout)."""
        layout = reader.repeat_layout()
        if layout != self.base[1]:
            self.base = (state.base_taker(layout), layout)
