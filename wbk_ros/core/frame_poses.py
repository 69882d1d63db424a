# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
World poses [x y z qx qy qz qw] of many frames at once, from Pinocchio's joint placements.

A frame's world placement is its parent joint's `data.oMi` times its fixed placement in that
joint: the forward pass needs no frame placements of its own, and only the frames asked for
are composed. Per-frame Python calls cost more than the kinematics themselves, so the joint
placements are read as one (n_joints, 12) array mapped onto Pinocchio's own storage, and one
compiled call (`_placements.c`) composes the selected frames and turns them into translations
and quaternions (its constant arguments bound as memoryviews: a numpy array's buffer costs a
call twice what a memoryview's does). Where either is missing (a source tree the helper was
not built in, as `colcon test` without --symlink-install imports; a Pinocchio whose memory is
laid out otherwise) each frame is composed by Pinocchio.
"""

from typing import Callable, Optional, Sequence

import numpy as np
import pinocchio as pin

try:
    from wbk_ros.core._placements import compose_poses
except ImportError:
    compose_poses = None

SE3_DOUBLES = 12
"""An SE3 in memory: the rotation (3 x 3, column-major) then the translation."""
MOTION_DOUBLES = 6
"""A Motion in memory: linear, then angular."""


def aliased_rows(items, arrays_of: Callable, doubles: int) -> Optional[np.ndarray]:
    """
    Return a read-only (len(items), doubles) view of a Pinocchio vector, or None.

    `arrays_of(item)` gives the item's arrays in memory order, each `doubles` float64s long in
    all. The view aliases Pinocchio's storage (valid while its Data lives: the vectors are
    sized once, at createData). Every item's address is checked, so a build with another
    layout, or bindings that return copies, get None rather than wrong numbers.
    """
    first = arrays_of(items[0])[0]
    if first.flags.owndata:
        return None
    base, stride = first.__array_interface__['data'][0], doubles * 8
    for i, item in enumerate(items):
        at = base + i * stride
        for array in arrays_of(item):
            if (array.flags.owndata or array.__array_interface__['data'][0] != at
                    or array.strides != tuple(8 * step for step in _unit_strides(array))):
                return None
            at += array.size * 8
        if at != base + (i + 1) * stride:
            return None
    return np.lib.stride_tricks.as_strided(first, shape=(len(items), doubles),
                                           strides=(stride, 8), writeable=False)


def _unit_strides(array: np.ndarray) -> tuple:
    """Strides, in items, of a column-major (Eigen's) array of this shape."""
    return (1,) if array.ndim == 1 else (1, array.shape[0])


def placement_table(placements) -> Optional[np.ndarray]:
    """Return a read-only (n, 12) view of a Pinocchio vector of SE3 (`data.oMi`), or None."""
    return aliased_rows(placements, lambda m: (m.rotation, m.translation), SE3_DOUBLES)


def motion_table(motions) -> Optional[np.ndarray]:
    """Return a read-only (n, 6) view of a Pinocchio vector of Motion (`data.v`), or None."""
    return aliased_rows(motions, lambda m: (m.vector,), MOTION_DOUBLES)


def placement_row(placement: pin.SE3) -> np.ndarray:
    """Return an SE3 as the 12 numbers of its memory: rotation column-major, translation."""
    return np.concatenate((placement.rotation.ravel(order='F'), placement.translation))


class FramePoseReader:
    """Reads the world poses of selected frames, quaternions with w >= 0."""

    def __init__(self, model: pin.Model, data: pin.Data, frame_ids: Sequence[int]):
        self._data = data
        """Kept alive: the joint table views its memory."""
        frames = [model.frames[i] for i in frame_ids]
        self._parents = np.array([frame.parentJoint for frame in frames], dtype=np.intp)
        self._placements = [pin.SE3(frame.placement) for frame in frames]
        """Each frame's placement in its parent joint."""
        self._local = np.array([placement_row(m) for m in self._placements]).reshape(-1, 12)
        joints = placement_table(data.oMi) if compose_poses is not None else None
        self._tables = None if joints is None else (
            memoryview(joints), memoryview(self._parents), memoryview(self._local))
        """The compiled call's joint table, parents and local placements."""
        self.poses = np.zeros((len(frames), 7))
        """The last poses read into this reader's own buffer, one row per frame id."""

    @property
    def compiled(self) -> bool:
        """Tell whether poses come from Pinocchio's memory in one compiled call."""
        return self._tables is not None

    def read(self, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Write the current poses [x y z qx qy qz qw] into `out` (default `poses`); return it."""
        out = self.poses if out is None else out
        if self._tables is not None:
            compose_poses(*self._tables, out)
            return out
        joints = self._data.oMi
        for row, parent, placement in zip(out, self._parents.tolist(), self._placements):
            row[:] = pin.SE3ToXYZQUATtuple(joints[parent] * placement)
            if row[6] < 0:
                row[3:] *= -1
        return out
