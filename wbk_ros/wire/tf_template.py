# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A tf2_msgs/TFMessage of fixed frames laid out as CDR once: stamps and transforms patched.

No tf2_msgs Python package ships with the ROS wheels wbk_ros runs on; the bytes follow the
message definition (rosbags reads them, tested): a sequence of TransformStamped, each a
std_msgs/Header, a child_frame_id and a Transform (translation, then rotation x y z w).
"""

from typing import Sequence

import numpy as np

from wbk_ros.wire.cdr import CdrWriter


class TransformsTemplate:
    """The CDR bytes of one TFMessage: `values[i]` is transform i as [x y z qx qy qz qw]."""

    def __init__(self, frames: Sequence[tuple]):
        """Lay out one TransformStamped per (parent frame, child frame)."""
        writer, self._stamps, starts = CdrWriter(), [], []
        writer.uint32(len(frames))
        for parent, child in frames:
            self._stamps.append(writer.stamp(0, 0))
            writer.string(parent)
            writer.string(child)
            starts.append(writer.values(7))
        self.buffer = writer.data
        """The message's bytes; send them as they are."""
        self.values = [np.frombuffer(self.buffer, '<f8', 7, start) for start in starts]
        self.offsets = np.array(starts, dtype=np.intp)
        """Where each transform's 7 values start in `buffer`."""
        for values in self.values:
            values[6] = 1.0
        words = len(self.buffer) // 4
        at = np.array(self._stamps, dtype=np.intp) // 4
        self._sec = (np.frombuffer(self.buffer, '<i4', words), at)
        self._nanosec = (np.frombuffer(self.buffer, '<u4', words), at + 1)
        """The buffer as 4-byte words (every stamp is 4-aligned) and each stamp's word."""

    def stamp(self, sec: int, nanosec: int) -> None:
        """Stamp every transform's header."""
        words, at = self._sec
        words[at] = sec
        words, at = self._nanosec
        words[at] = nanosec
