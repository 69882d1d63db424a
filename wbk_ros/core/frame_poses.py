# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
World poses [x y z qx qy qz qw] of many frames at once, read out of Pinocchio's `data.oMf`.

Per-frame Python calls cost more than the kinematics themselves, so the placements are read as
one (n_frames, 12) array mapped onto Pinocchio's own storage, and one compiled call
(`_placements.c`) turns the selected rows into translations and quaternions. Where either is
missing (a source tree the helper was not built in, as `colcon test` without --symlink-install
imports; a Pinocchio whose memory is laid out otherwise) each frame is converted by Pinocchio.
"""

from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

try:
    from wbk_ros.core._placements import to_poses
except ImportError:
    to_poses = None

SE3_DOUBLES = 12
"""An SE3 in memory: the rotation (3 x 3, column-major) then the translation."""


def placement_table(data: pin.Data) -> Optional[np.ndarray]:
    """
    Return a read-only (n_frames, 12) view of `data.oMf`, or None if its memory is not laid out so.

    The view aliases Pinocchio's storage (valid while `data` lives; `data.oMf` never
    reallocates). Every frame's address is checked, so a build with another layout, or one
    whose bindings return copies, gets None rather than wrong numbers.
    """
    placements = data.oMf
    first = placements[0].rotation
    if first.flags.owndata or first.strides != (8, 24):
        return None
    base = first.__array_interface__['data'][0]
    stride = SE3_DOUBLES * 8
    for i, placement in enumerate(placements):
        rotation, translation = placement.rotation, placement.translation
        if (rotation.__array_interface__['data'][0] != base + i * stride
                or translation.__array_interface__['data'][0] != base + i * stride + 72):
            return None
    return np.lib.stride_tricks.as_strided(
        first, shape=(len(placements), SE3_DOUBLES), strides=(stride, 8), writeable=False)


class FramePoseReader:
    """Reads the world poses of selected frames, quaternions with w >= 0."""

    def __init__(self, data: pin.Data, frame_ids: Sequence[int]):
        self._data = data
        """Kept alive: the placement table views its memory."""
        self._table = placement_table(data) if to_poses is not None else None
        self._ids = np.asarray(frame_ids, dtype=np.intp)
        self.poses = np.zeros((len(frame_ids), 7))
        """The last poses read into this reader's own buffer, one row per frame id."""

    @property
    def compiled(self) -> bool:
        """Tell whether poses come from Pinocchio's memory in one compiled call."""
        return self._table is not None

    def read(self, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Write the current poses [x y z qx qy qz qw] into `out` (default `poses`); return it."""
        out = self.poses if out is None else out
        if self._table is not None:
            to_poses(self._table, self._ids, out)
            return out
        placements = self._data.oMf
        for row, frame_id in zip(out, self._ids.tolist()):
            row[:] = pin.SE3ToXYZQUATtuple(placements[frame_id])
            if row[6] < 0:
                row[3:] *= -1
        return out
