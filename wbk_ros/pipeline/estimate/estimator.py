# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The kinematics and contacts of one configuration: the held state in, an UpdateResult out."""

from typing import Optional

import numpy as np

from wbk_ros.core import Kinematics, RobotModel, RobotState, WholeBodyKinematics
from wbk_ros.core.contacts import LegOdometry
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.pipeline.estimate.contact_tracker import ContactTracker
from wbk_ros.pipeline.estimate.result import UpdateResult
from wbk_ros.pipeline.estimate.stance import stance_source


class Estimator:
    """
    Runs one update: kinematics, then stance, slips and leg odometry, copied into a result.

    The two steps are two calls, so the link poses can be sent between them: they need no
    contact judged.

    Lives as long as the kinematics parameters (links, frames, contact model, reference frame,
    detection, thresholds); the processor builds a new one when they change.
    """

    def __init__(self, model: RobotModel, config: Config, previous: Optional['Estimator'] = None):
        """
        Set up for `config`, keeping some of `previous`, the configuration before.

        Its stance and slip count stay where the contact frames and detection do (on another
        model, the stance states are carried over).
        """
        self.kinematics = WholeBodyKinematics(
            model, config.links or None, config.contact_frames, config.contact_model,
            config.reference_frame, config.task_frames,
            config.publish_drift or config.publish_momentum)
        self.stance = stance_source(model, config, previous and previous.stance)
        self.contacts = ContactTracker(model, config, self.stance)
        if (previous is not None and type(previous.stance) is type(self.stance)
                and previous.stance.frames == self.stance.frames):
            self.contacts.slips = previous.contacts.slips
        self.legs_without_base = (self.contacts.with_leg_odometry
                                  and not self.stance.measures_forces)
        """Leg odometry can be published before any odometry: fixed stance needs no vertical."""

    def kinematics_of(self, state: RobotState) -> Kinematics:
        """Run the forward pass of the held state (base known), with v where known."""
        return self.kinematics.update(state.q, state.v if state.has_velocity else None)

    def judge(self, k: Kinematics, state: RobotState, stamp: tuple, received_ns: int,
              base_odometry: Optional[np.ndarray] = None) -> UpdateResult:
        """
        Judge the contacts at `k` (the held state's kinematics), stamped (sec, nanosec).

        `base_odometry` is the estimated base's, where the base filter gave the state its base.
        """
        contacts = self.contacts
        states = contacts.update(k, state, stamp[0] * 1_000_000_000 + stamp[1])
        forces, leg = self.stance.normal_forces, contacts.leg
        return UpdateResult(stamp, received_ns, k, True, states,
                            None if forces is None else tuple(forces.tolist()),
                            contacts.slip_mask, None if leg is None else _copy(leg),
                            None if base_odometry is None else base_odometry.copy())

    def update_legs_only(self, state: RobotState, stamp: tuple, received_ns: int
                         ) -> UpdateResult:
        """Compute leg odometry alone, from the joints (no base pose or twist known yet)."""
        k = self.kinematics.update(state.q, None)
        states = tuple(self.stance.states.tolist())
        self.contacts.update_leg_odometry(k, state, states)
        leg = self.contacts.leg
        return UpdateResult(stamp, received_ns, k, False, states, None, 0,
                            None if leg is None else _copy(leg))

    def forget(self) -> None:
        """Time ran back: drop held measurements."""
        self.contacts.forget()


def _copy(leg: LegOdometry) -> LegOdometry:
    return LegOdometry(leg.twist.copy(), leg.covariance.copy(), leg.angular_from_contacts)
