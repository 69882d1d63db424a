# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Which contacts stand, judged per update, and what the standing ones say of the base.

Held wrenches or joint efforts go through the stance trigger; slips count only in stance; leg
odometry is fitted over the stance contacts.
"""

from dataclasses import dataclass
import math
from typing import Optional

import numpy as np
import pinocchio as pin

from wbk_ros.core import (
    ContactDetection,
    Kinematics,
    NonFiniteError,
    RobotModel,
    RobotState,
)
from wbk_ros.core.contacts import (
    default_thresholds,
    fast_contacts,
    forces_from_efforts,
    IN_CONTACT,
    leg_odometry,
    LegOdometry,
    NOT_IN_CONTACT,
    stack_rows,
    StanceTrigger,
    UNKNOWN,
)
from wbk_ros.pipeline.config import Config
from wbk_ros.wire.inputs import WrenchReader


@dataclass
class _HeldWrench:
    """The last wrench of one contact: the force on the robot in a model frame, and its stamp."""

    frame_id: int
    force: np.ndarray
    stamp_ns: int
    stale: bool = False
    """Counted once as stale; a newer wrench clears it."""


class ContactTracker:
    """
    Per-contact stance, normal force and slip of one set of contact frames, and leg odometry.

    Lives as long as the kinematics (contact frames, contact model) and the detection settings.
    In `fixed` detection every contact is in contact and nothing is computed for it per update
    but the slip check, which is one dot product while nothing slips.
    """

    def __init__(self, model: RobotModel, config: Config, with_leg_odometry: bool):
        self.model = model
        self.frames = tuple(config.contact_frames)
        self.detection = config.contact_detection
        self.measures_forces = self.detection is not ContactDetection.FIXED
        """Normal forces are measured (wrench) or estimated (effort); else all stand."""
        self._judge = {ContactDetection.WRENCH: self._wrench_forces,
                       ContactDetection.EFFORT: self._effort_forces}.get(self.detection)
        self.rows = config.contact_model.rows
        count = len(self.frames)
        derived_on, derived_off = default_thresholds(
            pin.computeTotalMass(model.pin_model), count)
        self.trigger = StanceTrigger(count, config.contact_force_on or derived_on,
                                     config.contact_force_off or derived_off)
        if self.detection is ContactDetection.FIXED:
            self.trigger.states[:] = IN_CONTACT
        self.normal_forces = np.full(count, math.nan)
        """Normal force [N] along world +z of each contact at the last update; NaN unknown."""
        self._slipping_mask = 0
        """Bit i: contact i is in contact and faster than slip_threshold (last update)."""
        self.slips = 0
        """Slips since start: a contact in contact going above slip_threshold."""
        self.with_leg_odometry = with_leg_odometry and model.floating_base and count > 0
        self.leg: Optional[LegOdometry] = None
        """Leg odometry of the last update (in base_frame); None when no contact stood."""
        self._slip_squared = config.slip_threshold ** 2
        self._stale_after_ns = int(config.odom_timeout * 1e9)
        self._index = {frame: i for i, frame in enumerate(self.frames)}
        self._readers = [WrenchReader() for _ in self.frames]
        self._wrenches: list = [None] * count
        self._frame_ids: dict = {}
        self._leg = LegOdometry(np.zeros(6), np.zeros((6, 6)), True)
        """The arrays each update's leg odometry is written into."""
        self._stacked: tuple = (None, None)
        """(Kinematics, its stacked J_c): shared by the effort forces and leg odometry."""
        self.stale_count = 0

    def keep_in(self, states: np.ndarray, forces: Optional[np.ndarray]) -> None:
        """
        Keep the states (uint8) and normal forces in the given arrays from now on.

        The encoder hands over its messages' own number blocks: an update then writes its
        states and forces straight into the bytes that are sent.
        """
        states[:] = self.trigger.states
        self.trigger.states = states
        if forces is not None:
            forces[:] = self.normal_forces
            self.normal_forces = forces

    def keep_leg_in(self, values: np.ndarray) -> None:
        """Write leg odometry into `values` from now on: a twist, then its 6 x 6 covariance."""
        values[:6], values[6:] = self._leg.twist, self._leg.covariance.reshape(-1)
        self._leg = LegOdometry(values[:6], values[6:].reshape(6, 6), True)
        if self.leg is not None:
            self.leg = LegOdometry(self._leg.twist, self._leg.covariance,
                                   self.leg.angular_from_contacts)

    @property
    def states(self) -> np.ndarray:
        """Each contact's state: 1 in contact, 0 not, 2 unknown."""
        return self.trigger.states

    def take_wrench(self, frame: str, data: bytes, clock_ns) -> None:
        """
        Hold a serialized WrenchStamped for contact `frame`; StateError or FrameError if unfit.

        An unfit wrench makes its contact unknown until a good one comes; a wrench for a frame
        that is no contact (any more) is ignored.
        """
        i = self._index.get(frame)
        if i is None:
            return
        self._wrenches[i] = None
        msg = self._readers[i].read(data)
        if not all(map(math.isfinite, msg.force)):
            raise NonFiniteError(f'wrench for contact "{frame}" contains NaN or Inf')
        frame_id = self._frame_ids.get(msg.frame_id)
        if frame_id is None:
            frame_id = self._frame_ids[msg.frame_id] = self.model.frame_id(
                msg.frame_id, 'wrench frame')
        stamp_ns = msg.sec * 1_000_000_000 + msg.nanosec or clock_ns()
        self._wrenches[i] = _HeldWrench(frame_id, np.array(msg.force), stamp_ns)

    def update(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> None:
        """Judge stance, slips and leg odometry at the kinematics of a published update."""
        if self._judge is not None:
            self.trigger.update(self._judge(k, state, joint_stamp_ns))
        if k.has_velocity:
            self._check_slips(k.contact_residual())
        if self.with_leg_odometry:
            self.update_leg_odometry(k, state)

    def _stacked_jacobian(self, k: Kinematics) -> np.ndarray:
        """Return this update's contact J_c in LOCAL_WORLD_ALIGNED, stacked once."""
        if self._stacked[0] is not k:
            self._stacked = (k, stack_rows(k.aligned_contact_jacobians(), self.rows))
        return self._stacked[1]

    def update_leg_odometry(self, k: Kinematics, state: RobotState) -> None:
        """Leg odometry of the stance contacts, in base_frame; None while none stands."""
        self.leg = None
        if not state.joint_velocities_complete:
            return
        stacked = self._stacked_jacobian(k)
        if self.measures_forces:
            states = self.trigger.states.tolist()
            if IN_CONTACT not in states:
                return
            if NOT_IN_CONTACT in states or UNKNOWN in states:
                stacked = stacked[np.repeat(self.trigger.states == IN_CONTACT, self.rows)]
        angular = state.v[3:6] if state.base_known else None
        out = self._leg
        leg = leg_odometry(stacked, self.rows, state.v, angular, out)
        to_base = state.base_from_root
        if to_base is not None:
            out.twist[:] = to_base.dot(leg.twist)
            out.covariance[:] = to_base.dot(leg.covariance).dot(to_base.T)
        self.leg = LegOdometry(out.twist, out.covariance, leg.angular_from_contacts)

    def _wrench_forces(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> list:
        forces = self.normal_forces
        oldest = joint_stamp_ns - self._stale_after_ns
        for i, held in enumerate(self._wrenches):
            if held is not None and held.stamp_ns < oldest:
                if not held.stale:
                    held.stale = True
                    self.stale_count += 1
                held = None
            forces[i] = (math.nan if held is None
                         else float(k.frame_rotation(held.frame_id)[2].dot(held.force)))
        return [None if math.isnan(force) else force for force in forces]

    def _effort_forces(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> list:
        forces = self.normal_forces
        if not state.efforts_complete or not self.frames:
            forces[:] = math.nan
            return [None] * len(self.frames)
        forces_from_efforts(self._stacked_jacobian(k), self.rows, k.nonlinear_effects(),
                            state.tau, forces)
        return forces.tolist()

    def _check_slips(self, residual: np.ndarray) -> None:
        """Mark contacts in contact moving faster than slip_threshold; count new slips."""
        fast = fast_contacts(residual, self.rows, self._slip_squared)
        if self.measures_forces:
            fast &= sum(1 << i for i, state in enumerate(self.trigger.states.tolist())
                        if state == IN_CONTACT)
        if fast != self._slipping_mask:
            self.slips += bin(fast & ~self._slipping_mask).count('1')
            self._slipping_mask = fast

    @property
    def slipping(self) -> tuple:
        """In contact and faster than slip_threshold at the last update with velocities."""
        return tuple(bool(self._slipping_mask >> i & 1) for i in range(len(self.frames)))

    def forget(self) -> None:
        """Drop held wrenches (time ran back): their contacts are unknown until new ones."""
        self._wrenches = [None] * len(self.frames)
        if self.measures_forces:
            self.trigger.states[:] = UNKNOWN
