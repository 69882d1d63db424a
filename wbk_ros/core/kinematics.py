# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Whole-body kinematics of a state: link poses, frame and contact Jacobians, residuals, CoM."""

from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

from wbk_ros.core.errors import StaleKinematicsError, VelocityUnknownError
from wbk_ros.core.frame_poses import FramePoseReader
from wbk_ros.core.model import RobotModel
from wbk_ros.core.reference_frames import (
    ContactModel,
    parse_contact_model,
    parse_reference_frame,
)


class WholeBodyKinematics:
    """
    Runs the Pinocchio work once per state and holds the buffers its results are read from.

    Per update: forward kinematics and all joint Jacobians (one pass), all frame placements, the
    contact Jacobians and each contact frame's twist `J_c v`. Link poses and the center of mass
    are computed on first request.
    """

    def __init__(self, model: RobotModel, links: Optional[Sequence[str]] = None,
                 contact_frames: Sequence[str] = (), contact_model: 'str | ContactModel' = 'point',
                 reference_frame: 'str | pin.ReferenceFrame' = 'LOCAL_WORLD_ALIGNED',
                 task_frames: Sequence[str] = (), second_order: bool = False):
        self.model = model
        self.data = model.pin_model.createData()
        self.link_names = tuple(links) if links else model.link_names
        self.contact_frames = tuple(contact_frames)
        self.task_frames = tuple(task_frames)
        self.second_order = second_order
        """Each update with v runs the second-order forward pass (v, zero joint acceleration):
        drift, momentum, the CoM and task twists read it, not passes of their own."""
        self.contact_model = parse_contact_model(contact_model)
        self.reference_frame = parse_reference_frame(reference_frame)
        link_ids = [model.frame_id(name, 'link') for name in self.link_names]
        self._contact_ids = [model.frame_id(name, 'contact frame')
                             for name in self.contact_frames]
        self._coupling = model.coupling
        """Set where mimic joints are driven here: Pinocchio runs the full q, v."""
        self._task_ids = [model.frame_id(name, 'task frame') for name in self.task_frames]
        self._pose_reader = FramePoseReader(self.data, link_ids)
        self._task_pose_reader = FramePoseReader(self.data, self._task_ids)
        self._jacobians: list = [None] * len(self._contact_ids)
        """The 6 x nv Jacobian of each contact frame at the last update."""
        rows, contacts = self.contact_model.rows, len(self._contact_ids)
        self._v = np.zeros(model.nv)
        """The velocity of the last update that had one."""
        self._com = np.zeros((2, 3))
        """Center of mass position and velocity, when last computed."""
        self._pinocchio_com = pinocchio_view(self.data.com)
        """`data.com[0]` aliased once (None where the bindings copy): indexing it costs more."""
        self._velocities = np.zeros((contacts, 6))
        self._velocities_flat = self._velocities.reshape(-1)
        self._constraint_rows = np.array(
            [6 * k + r for k in range(contacts) for r in range(rows)], dtype=np.intp)
        """Entries of the flattened contact velocities that are constraint rows."""
        self._residual_is_view = rows == 6
        self._residual = (self._velocities_flat if self._residual_is_view
                          else np.zeros(rows * contacts))
        self._task_jacobians: list = []
        self._task_velocities = np.zeros((len(self._task_ids), 6))
        self._contact_drift = np.zeros(rows * contacts)
        self._task_drift = np.zeros((len(self._task_ids), 6))
        self._momentum = np.zeros(6)
        self._views = {name: _read_only(array) for name, array in (
            ('poses', self._pose_reader.poses), ('velocities', self._velocities),
            ('residual', self._residual), ('com', self._com[0]), ('com_velocity', self._com[1]),
            ('task_poses', self._task_pose_reader.poses),
            ('task_velocities', self._task_velocities),
            ('contact_drift', self._contact_drift), ('task_drift', self._task_drift),
            ('momentum', self._momentum))}
        """Read-only views handed out by Kinematics, made once."""
        self._q: Optional[np.ndarray] = None
        self._zero_a = np.zeros(model.pin_model.nv)
        """The joint acceleration of the drift's forward pass."""
        """The configuration of the last update, as given (not copied): Pinocchio's full one
        where mimics are driven here."""
        self._generation = 0
        self._poses_generation = self._com_generation = self._aligned_generation = -1
        self._tasks_generation = self._drift_generation = self._momentum_generation = -1
        self._twists_generation = self._second_order_generation = -1
        self._velocity_pass_generation = -1
        """The update whose task twists, second-order pass (v, zero joint acceleration) and
        forward pass with v (that one, or RNEA's) are in the buffers."""
        self._aligned: list = []
        """The contact Jacobians in LOCAL_WORLD_ALIGNED, when the reference frame is another."""

    @property
    def contact_rows(self) -> int:
        """Constraint rows per contact frame (3 for point, 6 for surface contacts)."""
        return self.contact_model.rows

    def update(self, q: np.ndarray, v: Optional[np.ndarray] = None) -> 'Kinematics':
        """Compute the kinematics of configuration q and, if given, velocity v."""
        model, data, frame = self.model.pin_model, self.data, self.reference_frame
        coupling = self._coupling
        self._q = q = q if coupling is None else coupling.expand_q(q)
        if v is not None:
            self._v[:] = v
        second_order = self.second_order and v is not None
        if second_order:
            pin.forwardKinematics(model, data, q, self._full_velocity(), self._zero_a)
            pin.computeJointJacobians(model, data)
        else:
            pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jacobians = self._jacobians
        for k, frame_id in enumerate(self._contact_ids):
            jacobian = pin.getFrameJacobian(model, data, frame_id, frame)
            jacobians[k] = jacobian if coupling is None else jacobian.dot(coupling.fold)
        if v is not None:
            velocity = self._v
            for jacobian, twist in zip(jacobians, self._velocities):
                jacobian.dot(velocity, twist)
            if not self._residual_is_view:
                self._velocities_flat.take(self._constraint_rows, 0, self._residual, 'clip')
        self._generation += 1
        if second_order:
            self._second_order_generation = self._velocity_pass_generation = self._generation
        return Kinematics(self, self._generation, v is not None)

    def _independent(self, jacobian: np.ndarray) -> np.ndarray:
        """Return a Jacobian in the independent joints: followers' columns folded into leaders'."""
        return jacobian if self._coupling is None else jacobian.dot(self._coupling.fold)

    def _aligned_jacobians(self, generation: int) -> list:
        """Contact Jacobians in LOCAL_WORLD_ALIGNED: the update's own, or computed once."""
        if self.reference_frame == pin.ReferenceFrame.LOCAL_WORLD_ALIGNED:
            return self._jacobians
        if self._aligned_generation != generation:
            model, data = self.model.pin_model, self.data
            self._aligned = [self._independent(pin.getFrameJacobian(
                model, data, frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED))
                for frame_id in self._contact_ids]
            self._aligned_generation = generation
        return self._aligned

    def _full_velocity(self) -> np.ndarray:
        """Return the last velocity in Pinocchio's layout (followers too where driven here)."""
        return self._v if self._coupling is None else self._coupling.expand_v(self._v)

    def _tasks(self, generation: int) -> list:
        """Task frame Jacobians in reference_frame, once per update."""
        if self._tasks_generation != generation:
            model, data, frame = self.model.pin_model, self.data, self.reference_frame
            self._task_jacobians = [
                self._independent(pin.getFrameJacobian(model, data, i, frame))
                for i in self._task_ids]
            self._tasks_generation = generation
        return self._task_jacobians

    def _task_twists(self, generation: int) -> np.ndarray:
        """Return the task frame twists in reference_frame: J v, or the second-order pass's."""
        if self._twists_generation != generation:
            if self._velocity_pass_generation == generation:
                model, data, frame = self.model.pin_model, self.data, self.reference_frame
                for i, twist in zip(self._task_ids, self._task_velocities):
                    twist[:] = pin.getFrameVelocity(model, data, i, frame).vector
            else:
                for jacobian, twist in zip(self._tasks(generation), self._task_velocities):
                    jacobian.dot(self._v, twist)
            self._twists_generation = generation
        return self._views['task_velocities']

    def _drift(self, generation: int) -> None:
        """
        Compute Jdot v of the contacts (residual rows) and task frames, once per update.

        Jdot v is the time derivative of J v along the motion at constant v, in reference_frame.

        That is each frame's acceleration at zero joint acceleration, from one second-order
        forward pass: the spatial acceleration in LOCAL and WORLD, the classical one (of the
        frame's origin, world axes) in LOCAL_WORLD_ALIGNED. Pinocchio's Jacobian time variation
        is not used: with native mimic joints it is wrong for frames past them (Talos' right
        gripper, by 4 m/s^2 against finite differences).
        """
        if self._drift_generation == generation:
            return
        model, data, frame = self.model.pin_model, self.data, self.reference_frame
        if self._second_order_generation != generation:
            pin.forwardKinematics(model, data, self._q, self._full_velocity(), self._zero_a)
            self._second_order_generation = self._velocity_pass_generation = generation
        acceleration = (pin.getFrameClassicalAcceleration
                        if frame == pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
                        else pin.getFrameAcceleration)
        rows = self.contact_model.rows
        for k, frame_id in enumerate(self._contact_ids):
            drift = acceleration(model, data, frame_id, frame).vector
            self._contact_drift[k * rows:(k + 1) * rows] = drift[:rows]
        for k, frame_id in enumerate(self._task_ids):
            self._task_drift[k] = acceleration(model, data, frame_id, frame).vector
        self._drift_generation = generation

    def _centroidal_momentum(self, generation: int) -> np.ndarray:
        """
        Return h_G = [linear; angular] momentum at the CoM, world-aligned, once per update.

        After a forward pass with v of this update (same q and v) only the momentum is summed.
        """
        if self._momentum_generation != generation:
            model, data = self.model.pin_model, self.data
            if self._velocity_pass_generation == generation:
                momentum = pin.computeCentroidalMomentum(model, data)
            else:
                momentum = pin.computeCentroidalMomentum(model, data, self._q,
                                                         self._full_velocity())
            self._momentum[:3], self._momentum[3:] = momentum.linear, momentum.angular
            self._momentum_generation = generation
        return self._views['momentum']

    def _nonlinear_effects(self, with_velocity: bool) -> np.ndarray:
        """
        Return h(q, v) [N m, N]: gravity and velocity terms, in the independent joints.

        RNEA's forward pass leaves the joint velocities of this update in the data: the CoM
        velocity and the momentum read them then.
        """
        model, coupling = self.model.pin_model, self._coupling
        v = self._v if with_velocity else np.zeros(self.model.nv)
        if with_velocity:
            self._velocity_pass_generation = self._generation
        if coupling is None:
            return pin.nonLinearEffects(model, self.data, self._q, v)
        effects = pin.nonLinearEffects(model, self.data, self._q, coupling.expand_v(v))
        return coupling.fold.T.dot(effects)

    def _link_poses(self, generation: int, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Poses of this generation: into `out` if given, else into the buffer read once."""
        if out is not None:
            return self._pose_reader.read(out)
        if self._poses_generation != generation:
            self._pose_reader.read()
            self._poses_generation = generation
        return self._views['poses']

    def _center_of_mass(self, generation: int, view: str) -> np.ndarray:
        """Return the view `view` (com or com_velocity) of this generation, computed once."""
        if self._com_generation != generation and self._velocity_pass_generation == generation:
            pin.centerOfMass(self.model.pin_model, self.data, pin.KinematicLevel.VELOCITY, False)
            self._com[0], self._com[1] = self.data.com[0], self.data.vcom[0]
            self._com_generation = generation
        if self._com_generation != generation:
            jacobian = pin.jacobianCenterOfMass(self.model.pin_model, self.data, False)
            if self._coupling is not None:
                jacobian = jacobian.dot(self._coupling.fold)
            com = self._pinocchio_com
            self._com[0] = self.data.com[0] if com is None else com
            jacobian.dot(self._v, self._com[1])
            self._com_generation = generation
        return self._views[view]


class Kinematics:
    """
    Kinematics that are up to date for one state; valid until the next update.

    Arrays returned are copies or read-only views of numpy buffers the next update overwrites:
    copy to keep. They never point into Pinocchio's memory, so they stay valid after their owner
    is gone. Link poses, the CoM and the stacked J_c are computed when first asked for.
    """

    def __init__(self, owner: WholeBodyKinematics, generation: int, has_velocity: bool):
        self._owner = owner
        self._generation = generation
        self.has_velocity = has_velocity
        """Velocity results (residuals, CoM velocity) exist only when v was given."""

    def _check(self) -> WholeBodyKinematics:
        if self._owner._generation != self._generation:
            raise StaleKinematicsError('kinematics were overwritten by a later update')
        return self._owner

    def _require_velocity(self, what: str) -> None:
        if not self.has_velocity:
            raise VelocityUnknownError(f'{what} needs velocities; this state has none')

    def link_poses(self) -> np.ndarray:
        """(N, 7) world poses [x y z qx qy qz qw] of the selected links, in link_names order."""
        return self._check()._link_poses(self._generation)

    def write_link_poses(self, out: np.ndarray) -> np.ndarray:
        """Write link_poses() into `out`, a C-contiguous (N, 7) float64 array (a message's)."""
        return self._check()._link_poses(self._generation, out)

    def frame_placement(self, name: str) -> pin.SE3:
        """World placement `world_M_frame` of any frame (a copy)."""
        owner = self._check()
        return pin.SE3(owner.data.oMf[owner.model.frame_id(name)])

    def frame_jacobian(self, name: str,
                       reference_frame: 'str | pin.ReferenceFrame' = 'LOCAL_WORLD_ALIGNED'
                       ) -> np.ndarray:
        """6 x nv Jacobian of a frame's twist [linear; angular] in the given reference frame."""
        owner = self._check()
        return owner._independent(pin.getFrameJacobian(
            owner.model.pin_model, owner.data, owner.model.frame_id(name),
            parse_reference_frame(reference_frame)))

    def contact_jacobian(self) -> np.ndarray:
        """Stacked contact Jacobian J_c: rows-per-contact x nv blocks in contact_frames order."""
        owner = self._check()
        rows = owner.contact_rows
        if not owner._jacobians:
            return np.zeros((0, owner.model.nv))
        return np.vstack([jacobian[:rows] for jacobian in owner._jacobians])

    def aligned_contact_jacobians(self) -> list:
        """Each contact frame's 6 x nv Jacobian in LOCAL_WORLD_ALIGNED (read-only use)."""
        return self._check()._aligned_jacobians(self._generation)

    def frame_rotation(self, frame_id: int) -> np.ndarray:
        """World rotation of the frame with Pinocchio index `frame_id` (a copy)."""
        return self._check().data.oMf[frame_id].rotation.copy()

    def nonlinear_effects(self) -> np.ndarray:
        """h(q, v) = C(q, v) v + g(q), in v's layout; velocity terms zero without velocities."""
        return self._check()._nonlinear_effects(self.has_velocity)

    def contact_residual(self) -> np.ndarray:
        """Stacked J_c v: each contact frame's velocity, zero under rigid contact."""
        owner = self._check()
        self._require_velocity('contact residual')
        return owner._views['residual']

    def contact_velocities(self) -> np.ndarray:
        """(n_contacts, 6) twists [linear; angular] of the contact frames in reference_frame."""
        owner = self._check()
        self._require_velocity('contact velocity')
        return owner._views['velocities']

    def task_poses(self) -> np.ndarray:
        """(k, 7) world poses [x y z qx qy qz qw] of the task frames, in task_frames order."""
        owner = self._check()
        owner._task_pose_reader.read()
        return owner._views['task_poses']

    def task_jacobian(self) -> np.ndarray:
        """Stacked task Jacobian: 6 rows per task frame, in reference_frame (6k x nv)."""
        owner = self._check()
        jacobians = owner._tasks(self._generation)
        return np.vstack(jacobians) if jacobians else np.zeros((0, owner.model.nv))

    def task_velocities(self) -> np.ndarray:
        """(k, 6) twists [linear; angular] of the task frames in reference_frame."""
        owner = self._check()
        self._require_velocity('task velocity')
        return owner._task_twists(self._generation)

    def contact_drift(self) -> np.ndarray:
        """Jdot_c v, stacked as contact_residual: d/dt (J_c v) at constant v."""
        owner = self._check()
        self._require_velocity('contact drift')
        owner._drift(self._generation)
        return owner._views['contact_drift']

    def task_drift(self) -> np.ndarray:
        """(k, 6) Jdot v of the task frames: d/dt of task_velocities() at constant v."""
        owner = self._check()
        self._require_velocity('task drift')
        owner._drift(self._generation)
        return owner._views['task_drift']

    def centroidal_momentum(self) -> np.ndarray:
        """Centroidal momentum [linear kg m/s; angular kg m^2/s] at the CoM, world-aligned."""
        owner = self._check()
        self._require_velocity('centroidal momentum')
        return owner._centroidal_momentum(self._generation)

    def centroidal_momentum_matrix(self) -> np.ndarray:
        """A_G (6 x nv), rows linear then angular, world-aligned at the CoM: A_G v = h_G."""
        owner = self._check()
        matrix = pin.computeCentroidalMap(owner.model.pin_model, owner.data, owner._q)
        return owner._independent(matrix)

    def contact_positions(self) -> np.ndarray:
        """(n, 3) world positions of the contact frames' origins (a copy)."""
        owner = self._check()
        return np.array([owner.data.oMf[i].translation for i in owner._contact_ids]).reshape(
            -1, 3)

    def contact_world_velocities(self) -> np.ndarray:
        """(n, 3) world linear velocities of the contact frames' origins."""
        owner = self._check()
        self._require_velocity('contact velocity')
        jacobians = owner._aligned_jacobians(self._generation)
        return np.array([jacobian[:3].dot(owner._v) for jacobian in jacobians]).reshape(-1, 3)

    def task_placements(self) -> list:
        """(rotation, translation) of each task frame in the world (copies)."""
        owner = self._check()
        return [(owner.data.oMf[i].rotation.copy(), owner.data.oMf[i].translation.copy())
                for i in owner._task_ids]

    def com(self) -> np.ndarray:
        """Center of mass position [m] in the world frame."""
        return self._check()._center_of_mass(self._generation, 'com')

    def com_velocity(self) -> np.ndarray:
        """Center of mass velocity [m/s] in the world frame."""
        owner = self._check()
        self._require_velocity('CoM velocity')
        return owner._center_of_mass(self._generation, 'com_velocity')


def pinocchio_view(vectors) -> Optional[np.ndarray]:
    """
    Return a read-only view aliasing `vectors[0]` in Pinocchio's memory, or None if it is a copy.

    Valid while the Data lives; its vectors are sized once, at createData.
    """
    first, again = vectors[0], vectors[0]
    if first.flags.owndata or (first.__array_interface__['data'][0]
                               != again.__array_interface__['data'][0]):
        return None
    return _read_only(first)


def _read_only(array: np.ndarray) -> np.ndarray:
    view = array.view()
    view.flags.writeable = False
    return view
