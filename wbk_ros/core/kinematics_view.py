# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Kinematics: the type that means "up to date for this state"; queries take it.

WholeBodyKinematics.update returns one; it checks on each query that no later update
overwrote its numbers (StaleKinematicsError) and that velocities were given where asked for.
"""

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from wbk_ros.core.contacts import stack_rows
from wbk_ros.core.errors import StaleKinematicsError, VelocityUnknownError
from wbk_ros.core.reference_frames import parse_reference_frame

if TYPE_CHECKING:
    from wbk_ros.core.kinematics import WholeBodyKinematics


class Kinematics:
    """
    Kinematics that are up to date for one state; valid until the next update.

    Arrays returned are copies or read-only views of numpy buffers the next update overwrites:
    copy to keep. They never point into Pinocchio's memory, so they stay valid after their owner
    is gone. Link poses, the CoM and the stacked J_c are computed when first asked for.
    """

    __slots__ = ('_owner', '_generation', 'has_velocity')

    def __init__(self, owner: 'WholeBodyKinematics', generation: int, has_velocity: bool):
        self._owner = owner
        self._generation = generation
        self.has_velocity = has_velocity
        """Velocity results (residuals, CoM velocity) exist only when v was given."""

    def _check(self) -> 'WholeBodyKinematics':
        if self._owner.generation != self._generation:
            raise StaleKinematicsError('kinematics were overwritten by a later update')
        return self._owner

    def _velocity_owner(self, what: str) -> 'WholeBodyKinematics':
        owner = self._check()
        if not self.has_velocity:
            raise VelocityUnknownError(f'{what} needs velocities; this state has none')
        return owner

    # The four below run on every update: their checks are written out, a call less each.

    @property
    def link_names(self) -> tuple:
        """Return the selected links, in the order of link_poses()."""
        return self._owner.link_names

    def link_poses(self) -> np.ndarray:
        """(N, 7) world poses [x y z qx qy qz qw] of the selected links, in link_names order."""
        return self._check().link_poses()

    def write_link_poses(self, out: np.ndarray) -> np.ndarray:
        """Write link_poses() into `out`, a C-contiguous (N, 7) float64 array (a message's)."""
        owner = self._owner
        if owner.generation != self._generation:
            self._check()
        return owner.link_pose_reader.read(out)

    def frame_placement(self, name: str) -> pin.SE3:
        """World placement `world_M_frame` of any frame (a copy)."""
        owner = self._check()
        return pin.SE3(owner.frame_placement(owner.model.frame_id(name)))

    def frame_jacobian(self, name: str,
                       reference_frame: 'str | pin.ReferenceFrame' = 'LOCAL_WORLD_ALIGNED'
                       ) -> np.ndarray:
        """6 x nv Jacobian `{}_R J` of a frame's twist [linear; angular] in the given frame R."""
        owner = self._check()
        return owner.frame_jacobian(owner.model.frame_id(name),
                                    parse_reference_frame(reference_frame))

    def contact_jacobian(self) -> np.ndarray:
        """Stacked contact Jacobian `{}_R J_c`: rows-per-contact x nv blocks, contact order."""
        owner = self._check()
        if not owner.contact_ids:
            return np.zeros((0, owner.model.nv))
        return stack_rows(owner.contact_jacobians(), owner.contact_rows)

    def aligned_contact_jacobians(self) -> list:
        """Each contact frame's 6 x nv `{}_W J_i` in LOCAL_WORLD_ALIGNED (read-only use)."""
        return self._check().aligned_contact_jacobians()

    def stacked_aligned_contact_jacobian(self) -> np.ndarray:
        """Return the contacts' constraint rows of `{}_W J_i` stacked (read-only use)."""
        return self._check().stacked_aligned_contact_jacobian()

    def frame_rotation(self, frame_id: int) -> np.ndarray:
        """World rotation `world_R_frame` of the frame with Pinocchio index `frame_id` (a copy)."""
        return self._check().frame_placement(frame_id).rotation.copy()

    def nonlinear_effects(self) -> np.ndarray:
        """h(q, v) = C(q, v) v + g(q), in v's layout; velocity terms zero without velocities."""
        return self._check().nonlinear_effects()

    def contact_residual(self) -> np.ndarray:
        """Stacked `J_c v` in reference_frame: each contact frame's velocity, zero in contact."""
        owner = self._owner
        if owner.generation != self._generation or not self.has_velocity:
            self._velocity_owner('contact residual')
        return owner.contact_residual()

    def contact_velocities(self) -> np.ndarray:
        """(n_contacts, 6) twists [linear; angular] of the contact frames in reference_frame."""
        owner = self._owner
        if owner.generation != self._generation or not self.has_velocity:
            self._velocity_owner('contact velocity')
        return owner.contact_velocities()

    def task_poses(self) -> np.ndarray:
        """(k, 7) world poses [x y z qx qy qz qw] of the task frames, in task_frames order."""
        return self._check().task_poses()

    def task_jacobian(self) -> np.ndarray:
        """Stacked task Jacobian `{}_R J_t`: 6 rows per task frame (6k x nv)."""
        owner = self._check()
        jacobians = owner.task_jacobians()
        return np.vstack(jacobians) if jacobians else np.zeros((0, owner.model.nv))

    def task_velocities(self) -> np.ndarray:
        """(k, 6) twists [linear; angular] of the task frames in reference_frame."""
        return self._velocity_owner('task velocity').task_velocities()

    def contact_drift(self) -> np.ndarray:
        """Jdot_c v in reference_frame, stacked as contact_residual: d/dt (J_c v) at constant v."""
        return self._velocity_owner('contact drift').drift()[0]

    def task_drift(self) -> np.ndarray:
        """(k, 6) Jdot v of the task frames: d/dt of task_velocities() at constant v."""
        return self._velocity_owner('task drift').drift()[1]

    def centroidal_momentum(self) -> np.ndarray:
        """Centroidal momentum [linear kg m/s; angular kg m^2/s] at the CoM, world-aligned."""
        return self._velocity_owner('centroidal momentum').centroidal_momentum()

    def centroidal_momentum_matrix(self) -> np.ndarray:
        """A_G (6 x nv), rows linear then angular, world-aligned at the CoM: A_G v = h_G."""
        return self._check().centroidal_momentum_matrix()

    def contact_positions(self) -> np.ndarray:
        """(n, 3) world positions of the contact frames' origins (a copy)."""
        return self._check().contact_positions()

    def contact_world_velocities(self) -> np.ndarray:
        """(n, 3) world linear velocities of the contact frames' origins."""
        return self._velocity_owner('contact velocity').contact_world_velocities()

    def task_placements(self) -> list:
        """(rotation, translation) of each task frame in the world (copies)."""
        owner = self._check()
        return [(owner.frame_placement(i).rotation.copy(),
                 owner.frame_placement(i).translation.copy()) for i in owner.task_ids]

    def com(self) -> np.ndarray:
        """Center of mass position [m] in the world frame."""
        owner = self._owner
        if owner.generation != self._generation:
            self._check()
        return owner.center_of_mass()[0]

    def com_velocity(self) -> np.ndarray:
        """Center of mass velocity [m/s] in the world frame."""
        return self._velocity_owner('CoM velocity').center_of_mass()[1]


def read_only(array: np.ndarray) -> np.ndarray:
    """Return a view of `array` that cannot be written through."""
    view = array.view()
    view.flags.writeable = False
    return view
