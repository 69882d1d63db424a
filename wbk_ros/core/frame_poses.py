# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
World poses [x y z qx qy qz qw] of many frames at once, read out of Pinocchio's `data.oMf`.

Per-frame Python calls cost more than the kinematics themselves, so the placements are read as
one (n_frames, 12) array mapped onto Pinocchio's own storage, and all rotation matrices become
quaternions in a few vectorized steps.
"""

from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

SE3_DOUBLES = 12
"""An SE3 in memory: the rotation (3 x 3, column-major) then the translation."""
TRANSLATION = slice(9, 12)
DIAGONAL = np.array([0, 5, 10, 15], dtype=np.intp)
"""Entries of a flattened 4 x 4 matrix on its diagonal."""


def _quaternion_products() -> tuple:
    """
    Return (M, c) with [R column-major, t] @ M + c = q q^T flattened row-major, q = [x y z w].

    Every entry of q q^T is linear in R plus a constant, so one matrix product gives the
    products for all frames at once.
    """
    def r(row: int, col: int) -> int:
        return 3 * col + row

    one = SE3_DOUBLES
    terms = {
        (0, 0): ((1, one), (1, r(0, 0)), (-1, r(1, 1)), (-1, r(2, 2))),
        (1, 1): ((1, one), (-1, r(0, 0)), (1, r(1, 1)), (-1, r(2, 2))),
        (2, 2): ((1, one), (-1, r(0, 0)), (-1, r(1, 1)), (1, r(2, 2))),
        (3, 3): ((1, one), (1, r(0, 0)), (1, r(1, 1)), (1, r(2, 2))),
        (0, 1): ((1, r(0, 1)), (1, r(1, 0))),
        (0, 2): ((1, r(0, 2)), (1, r(2, 0))),
        (1, 2): ((1, r(1, 2)), (1, r(2, 1))),
        (0, 3): ((1, r(2, 1)), (-1, r(1, 2))),
        (1, 3): ((1, r(0, 2)), (-1, r(2, 0))),
        (2, 3): ((1, r(1, 0)), (-1, r(0, 1))),
    }
    matrix = np.zeros((SE3_DOUBLES + 1, 16))
    for (i, j), entry in terms.items():
        for coefficient, source in entry:
            matrix[source, 4 * i + j] += coefficient / 4
            if i != j:
                matrix[source, 4 * j + i] += coefficient / 4
    return matrix[:SE3_DOUBLES].copy(), matrix[SE3_DOUBLES].copy()


PRODUCTS, PRODUCTS_CONSTANT = _quaternion_products()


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
    """Reads the world poses of selected frames into an (N, 7) buffer, quaternions with w >= 0."""

    def __init__(self, data: pin.Data, frame_ids: Sequence[int]):
        self._data = data
        """Kept alive: the placement table views its memory."""
        self._ids = np.asarray(frame_ids, dtype=np.intp)
        self._table = placement_table(data)
        self._placements = [] if self._table is not None else [data.oMf[i] for i in frame_ids]
        """Placements to copy from one by one, when the memory cannot be mapped."""
        count = len(self._ids)
        gathered = np.zeros((count, SE3_DOUBLES))
        self.poses = np.zeros((count, 7))
        """The last poses read, one row per frame id."""
        self._work = (gathered, self.poses[:, :3], gathered[:, TRANSLATION],
                      np.empty((count, 16)), np.arange(count, dtype=np.intp) * 4,
                      self.poses[:, 3:])
        """Buffers and views of the hot path, made once."""

    @property
    def mapped(self) -> bool:
        """Tell whether placements are read straight from Pinocchio's memory."""
        return self._table is not None

    def read(self) -> np.ndarray:
        """Read the current `data.oMf` of the selected frames; returns `poses`."""
        gathered, translation_out, translation_in, products, offsets, quaternions = self._work
        if self._table is not None:
            np.take(self._table, self._ids, 0, gathered)
        else:
            for row, placement in enumerate(self._placements):
                gathered[row, :9] = placement.rotation.ravel(order='F')
                gathered[row, TRANSLATION] = placement.translation
        translation_out[...] = translation_in
        rotations_to_quaternions(gathered, products, offsets, quaternions)
        return self.poses


def rotations_to_quaternions(gathered: np.ndarray, products: np.ndarray,
                             row_offsets: np.ndarray, out: np.ndarray) -> None:
    """
    Write unit quaternions [x y z w] (w >= 0) of the rotations in `gathered` into `out`.

    Shepperd's method, vectorized: of the rows of q q^T, the one with the largest diagonal entry
    (q_i^2, the largest component) is q_i q and is divided by |q_i| = sqrt(q_i^2), so no
    division is by a small number. `products` (N, 16) and `row_offsets` (4 * row) are scratch.
    """
    np.dot(gathered, PRODUCTS, products)
    np.add(products, PRODUCTS_CONSTANT, products)
    best = products.take(DIAGONAL, 1).argmax(1)
    best += row_offsets
    rows = products.reshape(-1, 4).take(best, 0)
    scale = rows.reshape(-1).take(best)
    np.sqrt(scale, scale)
    np.copysign(scale, rows[:, 3], scale)
    np.divide(rows, scale[:, None], out)
