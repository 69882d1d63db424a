# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Whole-body kinematics of a state: link poses, frame and contact Jacobians, residuals, CoM."""

from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

from wbk_ros.core.center_of_mass import CenterOfMassReader
from wbk_ros.core.contacts import stack_rows
from wbk_ros.core.frame_poses import FramePoseReader
from wbk_ros.core.frame_velocities import FrameVelocityReader
from wbk_ros.core.kinematics_view import Kinematics, read_only
from wbk_ros.core.model import RobotModel
from wbk_ros.core.reference_frames import (
    ContactModel,
    parse_contact_model,
    parse_reference_frame,
)

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
VELOCITY_PASS = 'velocity pass'
"""Cache key set once a forward pass with this update's v ran (second-order or RNEA's)."""
SECOND_ORDER_PASS = 'second-order pass'
"""Cache key set once the pass with v and zero joint acceleration ran."""
JACOBIAN_PASS = 'jacobian pass'
"""Cache key set once the joint Jacobians of this update's q were computed."""
FRAME_PLACEMENTS = 'frame placements'
"""Cache key set once every frame's world placement (`data.oMf`) of this update was computed."""


class WholeBodyKinematics:
    """
    Runs the Pinocchio work once per state; what it derives is cached until the next update.

    Per update: forward kinematics (with v where given, one pass). Everything else (link poses
    and the CoM from the joints' placements, each contact frame's twist `{}_R v_i = J_i v` in
    `reference_frame` R from the pass's joint velocities, the frames' placements, the
    Jacobians, task quantities, drift, momentum) is computed on first request and kept in one
    cache that `update()` clears: the default outputs need no Jacobian nor any frame's
    placement, and a pass over every joint's Jacobian costs as much as the forward kinematics.
    The methods below read the last update; `Kinematics` is the handle that checks it is still
    the last.
    """

    def __init__(self, model: RobotModel, links: Optional[Sequence[str]] = None,
                 contact_frames: Sequence[str] = (), contact_model: 'str | ContactModel' = 'point',
                 reference_frame: 'str | pin.ReferenceFrame' = 'LOCAL_WORLD_ALIGNED',
                 task_frames: Sequence[str] = (), second_order: bool = False):
        self.model = model
        self.data = model.pin_model.createData()
        """Pinocchio's data of the last update."""
        self.link_names = tuple(links) if links else model.link_names
        self.contact_frames = tuple(contact_frames)
        self.task_frames = tuple(task_frames)
        self.second_order = second_order
        """Each update with v runs the second-order forward pass (v, zero joint acceleration):
        drift, momentum, the CoM and task twists read it, not passes of their own."""
        self.contact_model = parse_contact_model(contact_model)
        self.reference_frame = parse_reference_frame(reference_frame)
        self.contact_ids = tuple(model.frame_id(name, 'contact frame')
                                 for name in self.contact_frames)
        """Pinocchio frame index of each contact frame."""
        self.task_ids = tuple(model.frame_id(name, 'task frame') for name in self.task_frames)
        """Pinocchio frame index of each task frame."""
        self.generation = 0
        """Counts updates: a Kinematics handle is valid while its generation is this one."""
        self.has_velocity = False
        """The last update was given v."""
        self.v = np.zeros(model.nv)
        """The velocity of the last update that had one (independent coordinates)."""
        self._coupling = model.coupling
        """Set where mimic joints are driven here: Pinocchio runs the full q, v."""
        self.link_pose_reader = FramePoseReader(
            model.pin_model, self.data, [model.frame_id(name, 'link') for name in self.link_names])
        """Reads the selected links' world poses from the last update's joint placements."""
        self._task_poses = FramePoseReader(model.pin_model, self.data, self.task_ids)
        self._contact_poses = FramePoseReader(model.pin_model, self.data, self.contact_ids)
        self._com_reader = CenterOfMassReader(model.pin_model, self.data)
        self._contact_twists = FrameVelocityReader(model.pin_model, self.data, self.contact_ids,
                                                   self.reference_frame)
        rows, contacts = self.contact_model.rows, len(self.contact_ids)
        self._velocities = np.zeros((contacts, 6))
        self._constraint_rows = np.array(
            [6 * k + r for k in range(contacts) for r in range(rows)], dtype=np.intp)
        """Entries of the flattened contact velocities that are constraint rows."""
        self._residual_is_view = rows == 6
        """Surface contacts: the residual is the flattened twists themselves."""
        self._residual = (self._velocities.reshape(-1) if self._residual_is_view
                          else np.zeros(rows * contacts))
        self._com = np.zeros((2, 3))
        self._zero_a = np.zeros(model.pin_model.nv)
        """The joint acceleration of the second-order pass."""
        self._q: Optional[np.ndarray] = None
        """The configuration of the last update, as given (not copied): Pinocchio's full one
        where mimics are driven here."""
        self._cache: dict = {}
        """What this update derived (twists, poses, Jacobians, ...); cleared by update()."""
        self._read_only = {name: read_only(array) for name, array in (
            ('twists', self._velocities), ('residual', self._residual),
            ('com', self._com[0]), ('com_velocity', self._com[1]),
            ('poses', self.link_pose_reader.poses), ('task_poses', self._task_poses.poses))}

    @property
    def contact_rows(self) -> int:
        """Constraint rows per contact frame (3 for point, 6 for surface contacts)."""
        return self.contact_model.rows

    def update(self, q: np.ndarray, v: Optional[np.ndarray] = None) -> 'Kinematics':
        """Compute the kinematics of configuration q and, if given, velocity v."""
        model, data = self.model.pin_model, self.data
        coupling = self._coupling
        cache = self._cache
        cache.clear()
        self._q = q = q if coupling is None else coupling.expand_q(q)
        self.has_velocity = has_velocity = v is not None
        if has_velocity:
            self.v[:] = v
            if self.second_order:
                pin.forwardKinematics(model, data, q, self.full_velocity(), self._zero_a)
                cache[SECOND_ORDER_PASS] = True
            else:
                pin.forwardKinematics(model, data, q, self.full_velocity())
            cache[VELOCITY_PASS] = True
        else:
            pin.forwardKinematics(model, data, q)
        self.generation += 1
        return Kinematics(self, self.generation, has_velocity)

    def independent(self, jacobian: np.ndarray) -> np.ndarray:
        """Return a Jacobian in the independent joints: followers' columns folded into leaders'."""
        return jacobian if self._coupling is None else jacobian.dot(self._coupling.fold)

    def full_velocity(self) -> np.ndarray:
        """Return the last velocity in Pinocchio's layout (followers too where driven here)."""
        return self.v if self._coupling is None else self._coupling.expand_v(self.v)

    def link_poses(self) -> np.ndarray:
        """(N, 7) world poses [x y z qx qy qz qw] of the selected links, read-only."""
        if 'poses' not in self._cache:
            self.link_pose_reader.read()
            self._cache['poses'] = True
        return self._read_only['poses']

    def contact_velocities(self) -> np.ndarray:
        """(n, 6) twists [linear; angular] `{}_R v_i = J_i v` of the contact frames (read-only)."""
        if 'twists' not in self._cache:
            self._contact_twists.read(self._velocities)
            if not self._residual_is_view:
                self._velocities.reshape(-1).take(self._constraint_rows, 0, self._residual,
                                                  'clip')
            self._cache['twists'] = True
        return self._read_only['twists']

    def contact_residual(self) -> np.ndarray:
        """Stacked `J_c v` in R: each contact's constraint rows, zero under rigid contact."""
        if 'twists' not in self._cache:
            self.contact_velocities()
        return self._read_only['residual']

    def contact_jacobians(self) -> list:
        """`{}_R J_i`, the 6 x nv Jacobian of each contact frame in R."""
        jacobians = self._cache.get('contact jacobians')
        if jacobians is None:
            jacobians = self._cache['contact jacobians'] = self._frame_jacobians(
                self.contact_ids, self.reference_frame)
        return jacobians

    def aligned_contact_jacobians(self) -> list:
        """`{}_W J_i` of each contact frame, in LOCAL_WORLD_ALIGNED (its own frame, world axes)."""
        if self.reference_frame == LWA:
            return self.contact_jacobians()
        aligned = self._cache.get('aligned')
        if aligned is None:
            aligned = self._cache['aligned'] = self._frame_jacobians(self.contact_ids, LWA)
        return aligned

    def _frame_jacobians(self, frame_ids: Sequence[int], frame: pin.ReferenceFrame) -> list:
        """Return the frames' Jacobians in `frame`, in the independent joints."""
        self._joint_jacobians()
        model, data = self.model.pin_model, self.data
        return [self.independent(pin.getFrameJacobian(model, data, frame_id, frame))
                for frame_id in frame_ids]

    def _joint_jacobians(self) -> None:
        """Compute every joint's Jacobian at this update's placements, once."""
        if JACOBIAN_PASS not in self._cache:
            pin.computeJointJacobians(self.model.pin_model, self.data)
            self._cache[JACOBIAN_PASS] = True

    def stacked_aligned_contact_jacobian(self) -> np.ndarray:
        """Return the constraint rows of every `{}_W J_i` stacked: the (rows * n, nv) J_c."""
        stacked = self._cache.get('stacked aligned')
        if stacked is None:
            stacked = self._cache['stacked aligned'] = stack_rows(
                self.aligned_contact_jacobians(), self.contact_rows)
        return stacked

    def task_jacobians(self) -> list:
        """`{}_R J_t`, the 6 x nv Jacobian of each task frame in R."""
        jacobians = self._cache.get('task jacobians')
        if jacobians is None:
            jacobians = self._cache['task jacobians'] = self._frame_jacobians(
                self.task_ids, self.reference_frame)
        return jacobians

    def task_poses(self) -> np.ndarray:
        """(k, 7) world poses [x y z qx qy qz qw] of the task frames, read-only."""
        if 'task poses' not in self._cache:
            self._task_poses.read()
            self._cache['task poses'] = True
        return self._read_only['task_poses']

    def task_velocities(self) -> np.ndarray:
        """(k, 6) twists [linear; angular] of the task frames in R: J_t v, or the pass's."""
        twists = self._cache.get('task twists')
        if twists is None:
            twists = np.zeros((len(self.task_ids), 6))
            if VELOCITY_PASS in self._cache:
                model, data, frame = self.model.pin_model, self.data, self.reference_frame
                for i, twist in zip(self.task_ids, twists):
                    twist[:] = pin.getFrameVelocity(model, data, i, frame).vector
            else:
                for jacobian, twist in zip(self.task_jacobians(), twists):
                    jacobian.dot(self.v, twist)
            twists = self._cache['task twists'] = read_only(twists)
        return twists

    def _second_order_pass(self) -> None:
        if SECOND_ORDER_PASS not in self._cache:
            pin.forwardKinematics(self.model.pin_model, self.data, self._q,
                                  self.full_velocity(), self._zero_a)
            self._cache[SECOND_ORDER_PASS] = self._cache[VELOCITY_PASS] = True

    def drift(self) -> tuple:
        """
        Return (contact drift, task drift): Jdot v of the contacts (residual rows) and tasks, in R.

        Jdot v is the time derivative of J v along the motion at constant v. That is each
        frame's acceleration at zero joint acceleration, from one second-order forward pass: the
        spatial acceleration in LOCAL and WORLD, the classical one (of the frame's origin, world
        axes) in LOCAL_WORLD_ALIGNED. Pinocchio's Jacobian time variation is not used: with
        native mimic joints it is wrong for frames past them (Talos' right gripper, by 4 m/s^2
        against finite differences).
        """
        drift = self._cache.get('drift')
        if drift is not None:
            return drift
        self._second_order_pass()
        model, data, frame = self.model.pin_model, self.data, self.reference_frame
        acceleration = (pin.getFrameClassicalAcceleration if frame == LWA
                        else pin.getFrameAcceleration)
        rows = self.contact_model.rows
        contacts = np.zeros(rows * len(self.contact_ids))
        for k, frame_id in enumerate(self.contact_ids):
            contacts[k * rows:(k + 1) * rows] = acceleration(model, data, frame_id,
                                                             frame).vector[:rows]
        tasks = np.zeros((len(self.task_ids), 6))
        for k, frame_id in enumerate(self.task_ids):
            tasks[k] = acceleration(model, data, frame_id, frame).vector
        drift = self._cache['drift'] = (read_only(contacts), read_only(tasks))
        return drift

    def centroidal_momentum(self) -> np.ndarray:
        """
        Return h_G = [linear; angular] momentum at the CoM, world-aligned.

        After a forward pass with this update's v (same q and v) only the momentum is summed.
        """
        momentum = self._cache.get('momentum')
        if momentum is None:
            model, data = self.model.pin_model, self.data
            if VELOCITY_PASS in self._cache:
                value = pin.computeCentroidalMomentum(model, data)
            else:
                value = pin.computeCentroidalMomentum(model, data, self._q, self.full_velocity())
            momentum = self._cache['momentum'] = read_only(
                np.concatenate((value.linear, value.angular)))
        return momentum

    def centroidal_momentum_matrix(self) -> np.ndarray:
        """A_G (6 x nv), rows linear then angular, world-aligned at the CoM: A_G v = h_G."""
        return self.independent(pin.computeCentroidalMap(self.model.pin_model, self.data,
                                                         self._q))

    def nonlinear_effects(self) -> np.ndarray:
        """
        Return h(q, v) [N m, N]: gravity and velocity terms, in the independent joints.

        RNEA's forward pass leaves the joint velocities of this update in the data: the CoM
        velocity and the momentum read them then.
        """
        effects = self._cache.get('nonlinear effects')
        if effects is not None:
            return effects
        model, coupling = self.model.pin_model, self._coupling
        v = self.v if self.has_velocity else np.zeros(self.model.nv)
        if coupling is None:
            effects = pin.nonLinearEffects(model, self.data, self._q, v)
        else:
            effects = coupling.fold.T.dot(pin.nonLinearEffects(model, self.data, self._q,
                                                               coupling.expand_v(v)))
        if self.has_velocity:
            self._cache[VELOCITY_PASS] = True
        self._cache['nonlinear effects'] = effects
        return effects

    def center_of_mass(self) -> tuple:
        """Return (position [m], velocity [m/s]) of the CoM in the world frame, read-only."""
        if 'com' not in self._cache:
            self._com_reader.read(VELOCITY_PASS in self._cache, self._com)
            self._cache['com'] = True
        return self._read_only['com'], self._read_only['com_velocity']

    def contact_world_velocities(self) -> np.ndarray:
        """(n, 3) world linear velocities of the contact frames' origins, from the pass's."""
        if self.reference_frame == LWA:
            return self.contact_velocities()[:, :3].copy()
        model, data = self.model.pin_model, self.data
        return np.array([pin.getFrameVelocity(model, data, frame_id, LWA).linear
                         for frame_id in self.contact_ids]).reshape(-1, 3)

    def contact_positions(self) -> np.ndarray:
        """(n, 3) world positions of the contact frames' origins (a copy)."""
        return self._contact_poses.read()[:, :3].copy()

    def frame_placement(self, frame_id: int) -> pin.SE3:
        """World placement `world_M_frame` of the frame with Pinocchio index `frame_id`."""
        if FRAME_PLACEMENTS not in self._cache:
            pin.updateFramePlacements(self.model.pin_model, self.data)
            self._cache[FRAME_PLACEMENTS] = True
        return self.data.oMf[frame_id]

    def frame_jacobian(self, frame_id: int, reference_frame: pin.ReferenceFrame) -> np.ndarray:
        """6 x nv Jacobian of a frame's twist [linear; angular] in `reference_frame`."""
        return self._frame_jacobians((frame_id,), reference_frame)[0]
