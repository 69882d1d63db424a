# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The centre of mass and its velocity, summed over the joints of the last forward pass.

`c = sum m_i (R_i c_i + p_i) / M` and `dc = sum R_i m_i (v_i + w_i x c_i) / M`, with each
joint's world placement (R_i, p_i) and its twist (v_i, w_i) in its own frame, read as tables
mapped onto Pinocchio's storage: one compiled call (`_placements.c`) instead of
`pinocchio.centerOfMass`, whose subtree pass writes every joint's mass and moments. Where the
helper or the mapping is missing, Pinocchio computes it.
"""

import numpy as np
import pinocchio as pin

from wbk_ros.core.frame_poses import motion_table, placement_table

try:
    from wbk_ros.core._placements import center_of_mass
except ImportError:
    center_of_mass = None


class CenterOfMassReader:
    """Reads the world CoM and its velocity from a Data's joint placements and velocities."""

    def __init__(self, model: pin.Model, data: pin.Data):
        self._model, self._data = model, data
        self._masses = np.array([inertia.mass for inertia in model.inertias])
        self._levers = np.array([inertia.lever for inertia in model.inertias]).reshape(-1, 3)
        joints = velocities = None
        if center_of_mass is not None:
            joints, velocities = placement_table(data.oMi), motion_table(data.v)
        compiled = joints is not None and velocities is not None
        self._joints, self._velocities, self._inertias = (
            (memoryview(joints), memoryview(velocities),
             (memoryview(self._masses), memoryview(self._levers))) if compiled
            else (None, None, None))
        """The compiled call's tables and (masses, levers), as memoryviews (frame_poses)."""

    @property
    def compiled(self) -> bool:
        """Tell whether the CoM comes from Pinocchio's memory in one compiled call."""
        return self._joints is not None

    def read(self, with_velocity: bool, out: np.ndarray) -> None:
        """Write the CoM [m] and, `with_velocity`, its velocity [m/s] (else 0) into (2, 3) out."""
        if self._joints is not None:
            center_of_mass(self._joints, self._velocities if with_velocity else None,
                           *self._inertias, out)
            return
        data = self._data
        level = pin.KinematicLevel.VELOCITY if with_velocity else pin.KinematicLevel.POSITION
        pin.centerOfMass(self._model, data, level, False)
        out[0] = data.com[0]
        out[1] = data.vcom[0] if with_velocity else 0.0
