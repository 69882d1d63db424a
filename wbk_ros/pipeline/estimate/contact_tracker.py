# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
What the contacts say at each update: their stance, the slips, and the base twist of the legs.

The stance comes from a StanceSource (pipeline.stance); slips count only in stance; leg odometry
is fitted over the stance contacts.
"""

from typing import Optional

import numpy as np

from wbk_ros.core import Kinematics, RobotModel, RobotState
from wbk_ros.core.contacts import (
    add_joint_velocity_covariance,
    contacts_above_speed,
    IN_CONTACT,
    leg_odometry,
    LegOdometry,
)
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.pipeline.estimate.stance import StanceSource


class ContactTracker:
    """
    Slips and leg odometry of one set of contact frames, on the stance its source gives.

    Lives as long as the kinematics (contact frames, contact model) and the detection settings.
    While nothing moves faster than slip_threshold the slip check is one compiled call.
    """

    def __init__(self, model: RobotModel, config: Config, stance: StanceSource):
        self.stance = stance
        self.rows = config.contact_model.rows
        count = len(config.contact_frames)
        self.slip_mask = 0
        """Bit i: contact i is in contact and faster than slip_threshold (last update)."""
        self.slips = 0
        """Slips since start: a contact in contact going above slip_threshold."""
        self.with_leg_odometry = config.publish_leg_odometry and model.floating_base and count > 0
        self.leg: Optional[LegOdometry] = None
        """Leg odometry of the last update (base_frame); None when no contact stood."""
        self._slip_squared = config.slip_threshold ** 2
        self._all_in_contact = (IN_CONTACT,) * count
        self._leg = LegOdometry(np.zeros(6), np.zeros((6, 6)), True)
        """The arrays each update's leg odometry is written into."""

    def update(self, k: Kinematics, state: RobotState, joint_stamp_ns: int) -> tuple:
        """Judge stance, slips and leg odometry at an update's kinematics; return the states."""
        states = self.stance.judge(k, state, joint_stamp_ns)
        if k.has_velocity:
            self._check_slips(k.contact_residual(), states)
        if self.with_leg_odometry:
            self.update_leg_odometry(k, state, states)
        return states

    def update_leg_odometry(self, k: Kinematics, state: RobotState, states: tuple) -> None:
        """Fit leg odometry over the stance contacts, in base_frame; None while none stands."""
        self.leg = None
        if not state.joint_velocities_complete or IN_CONTACT not in states:
            return
        stacked = k.stacked_aligned_contact_jacobian()
        if states != self._all_in_contact:
            stacked = stacked[np.repeat(np.array(states) == IN_CONTACT, self.rows)]
        angular = covariance = None
        if state.base_known:
            angular = state.v[3:6]
            if state.twist_covariance is not None:
                covariance = state.twist_covariance[3:, 3:]
        out = self._leg
        leg = leg_odometry(stacked, self.rows, state.v, angular, out, covariance)
        add_joint_velocity_covariance(stacked, state.velocity_variance[6:], out.covariance)
        to_base = state.base_from_root
        if to_base is not None:
            out.twist[:] = to_base.dot(leg.twist)
            out.covariance[:] = to_base.dot(leg.covariance).dot(to_base.T)
        self.leg = LegOdometry(out.twist, out.covariance, leg.angular_from_contacts)

    def _check_slips(self, residual: np.ndarray, states: tuple) -> None:
        """Mark contacts in contact moving faster than slip_threshold; count new slips."""
        fast = contacts_above_speed(residual, self.rows, self._slip_squared)
        if fast and states != self._all_in_contact:
            fast &= sum(1 << i for i, state in enumerate(states) if state == IN_CONTACT)
        if fast != self.slip_mask:
            self.slips += bin(fast & ~self.slip_mask).count('1')
            self.slip_mask = fast

    def forget(self) -> None:
        """Time ran back: the stance source drops what it held."""
        self.stance.forget()
