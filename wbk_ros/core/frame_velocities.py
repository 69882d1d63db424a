# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Twists of selected frames from the joint velocities of the last forward pass, in one call.

What `pinocchio.getFrameVelocity` gives a frame at a time (each call builds a Motion and an
array) is read for all contact frames by one compiled call (`_placements.c`) from the joint
placements and twists mapped as tables; where the helper or the mapping is missing, Pinocchio
gives each twist.
"""

from typing import Sequence

import numpy as np
import pinocchio as pin

from wbk_ros.core.frame_poses import motion_table, placement_row, placement_table

try:
    from wbk_ros.core._placements import frame_twists
except ImportError:
    frame_twists = None


class FrameVelocityReader:
    """Reads the twists [linear; angular] of selected frames in one reference frame."""

    def __init__(self, model: pin.Model, data: pin.Data, frame_ids: Sequence[int],
                 reference_frame: pin.ReferenceFrame):
        self._model, self._data = model, data
        self._ids = tuple(frame_ids)
        frames = [model.frames[i] for i in frame_ids]
        self._parents = np.array([frame.parentJoint for frame in frames], dtype=np.intp)
        self._local = np.array([placement_row(frame.placement) for frame in frames]
                               ).reshape(-1, 12)
        self._frame = reference_frame
        self._code = int(reference_frame)
        self._tables = None
        if frame_twists is not None:
            joints, velocities = placement_table(data.oMi), motion_table(data.v)
            if joints is not None and velocities is not None:
                self._tables = tuple(memoryview(array) for array in (
                    joints, velocities, self._parents, self._local))
                """The compiled call's arguments but the output, as memoryviews (frame_poses)."""

    @property
    def compiled(self) -> bool:
        """Tell whether twists come from Pinocchio's memory in one compiled call."""
        return self._tables is not None

    def read(self, out: np.ndarray) -> None:
        """Write each frame's twist at the last pass with v into the (n, 6) `out`."""
        if self._tables is not None:
            frame_twists(*self._tables, out, self._code)
            return
        model, data, frame = self._model, self._data, self._frame
        for frame_id, twist in zip(self._ids, out):
            twist[:] = pin.getFrameVelocity(model, data, frame_id, frame).vector
