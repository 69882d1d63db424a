# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What one update produced: a plain, immutable value that encoders and listeners read."""

from typing import NamedTuple, Optional

import numpy as np

from wbk_ros.core import Kinematics
from wbk_ros.core.contacts import LegOdometry


class UpdateResult(NamedTuple):
    """
    The outputs of one update of the held state, stamped with its joint state.

    `kinematics` is valid until the next update (task quantities, drift and momentum are read
    from it where they are on); everything else is a copy that stays.
    """

    stamp: tuple
    """(sec, nanosec) of the joint state that made the update."""
    received_ns: int
    """When that joint state came: steady clock in the node, log time in wbk_bag."""
    kinematics: Kinematics
    with_base: bool
    """The base pose and twist were known: every output; False: leg odometry alone."""
    contact_states: tuple
    """Per contact: 1 in contact, 0 not, 2 unknown."""
    normal_forces: Optional[tuple]
    """Per contact normal force [N] along world +z (NaN unknown); None where not measured."""
    slip_mask: int
    """Bit i: contact i is in contact and faster than slip_threshold."""
    leg_odometry: Optional[LegOdometry]
    """Base twist [linear; angular] in base_frame with its covariance; None: no stance."""
    base_odometry: Optional[np.ndarray] = None
    """The estimated base (base_source imu) as nav_msgs/Odometry's 85 numbers: base_frame's
    pose and its covariance in the world, its twist and covariance in base_frame."""

    @property
    def slipping(self) -> tuple:
        """Per contact: in contact and faster than slip_threshold."""
        return tuple(bool(self.slip_mask >> i & 1) for i in range(len(self.contact_states)))
