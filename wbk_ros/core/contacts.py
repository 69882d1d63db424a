# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Contacts that come and go: stance, contact forces from efforts, and leg odometry.

Stance is a Schmitt trigger on each contact's normal force; the forces may come from the joint
efforts (quasi-static); leg odometry is the base twist that brings the stance contacts to rest.
"""

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

NOT_IN_CONTACT, IN_CONTACT, UNKNOWN = 0, 1, 2
"""Contact states as `~/contact_states` carries them."""
STATE_NAMES = ('not in contact', 'in contact', 'unknown')
"""What each contact state value means, for reports."""
VELOCITY_VARIANCE_FLOOR = 1e-6
"""Smallest variance [(m/s)^2, (rad/s)^2] of a leg odometry estimate: 1 mm/s, where the stance
rows fit exactly (no redundancy to judge agreement by)."""
UNMEASURED_VARIANCE = 1e6
"""Variance of a leg odometry component the contacts do not determine (taken from odometry)."""
RANK_TOLERANCE = 1e-9
"""Singular values below this share of the largest count as zero."""


def default_thresholds(mass: float, contacts: int, gravity: float = 9.81) -> tuple:
    """(on, off) [N]: half and a quarter of the weight each contact carries when all stand."""
    share = mass * gravity / max(contacts, 1)
    return 0.5 * share, 0.25 * share


class StanceTrigger:
    """
    A Schmitt trigger per contact: in contact above `force_on`, out of it below `force_off`.

    A contact whose force is unknown is UNKNOWN; its first known force between the thresholds
    counts as not in contact (stance needs the `force_on` evidence).
    """

    def __init__(self, contacts: int, force_on: float, force_off: float):
        self.force_on, self.force_off = force_on, force_off
        self.states = np.full(contacts, UNKNOWN, dtype=np.uint8)

    def update(self, forces: Sequence[Optional[float]]) -> np.ndarray:
        """Take each contact's normal force [N] (None: unknown); return the states."""
        states = self.states
        for i, force in enumerate(forces):
            if force is None:
                states[i] = UNKNOWN
            elif force > self.force_on:
                states[i] = IN_CONTACT
            elif force < self.force_off or states[i] == UNKNOWN:
                states[i] = NOT_IN_CONTACT
        return states


def forces_from_efforts(jacobians: Sequence[np.ndarray], rows: int, effects: np.ndarray,
                        efforts: np.ndarray) -> np.ndarray:
    """
    Contact forces (contacts, rows) that explain the joint efforts quasi-statically.

    On the joint rows, `tau = h(q, v) - sum_i J_i^T f_i`; solved for all f_i together in least
    squares. With LOCAL_WORLD_ALIGNED Jacobians each f_i is the force (then torque) on the robot
    at the contact frame's origin in world axes: its normal force is f_i[2].
    """
    if not jacobians:
        return np.zeros((0, rows))
    stacked = np.vstack([jacobian[:rows, 6:] for jacobian in jacobians])
    forces = np.linalg.lstsq(stacked.T, effects[6:] - efforts[6:], rcond=None)[0]
    return forces.reshape(len(jacobians), rows)


@dataclass(frozen=True)
class LegOdometry:
    """A base twist [linear; angular] in the root joint frame, with its 6 x 6 covariance."""

    twist: np.ndarray
    covariance: np.ndarray
    angular_from_contacts: bool
    """False where the stance rows do not fix the angular velocity (taken from odometry)."""


def leg_odometry(jacobians: Sequence[np.ndarray], rows: int, v: np.ndarray,
                 angular: Optional[np.ndarray] = None) -> LegOdometry:
    """
    Solve `J_c v = 0` over the stance contacts' rows for the base block, joint velocities given.

    `jacobians` are the stance contacts' 6 x nv Jacobians in LOCAL or LOCAL_WORLD_ALIGNED (the
    least-squares fit is the same in both: each contact's rows only turn). Where they do not
    determine the angular velocity (one point contact, or two), `angular` [rad/s, root frame;
    None: unknown, taken as 0] is used and its variance is UNMEASURED_VARIANCE. The variance of
    the rest is the fit's residual variance (how well the contacts agree) times (A^T A)^-1.
    """
    stacked = np.vstack([jacobian[:rows] for jacobian in jacobians])
    base, joints = stacked[:, :6], stacked[:, 6:].dot(v[6:])
    singular = np.linalg.svd(base, compute_uv=False)
    covariance = np.zeros((6, 6))
    if len(singular) == 6 and singular[-1] > RANK_TOLERANCE * singular[0]:
        twist, covariance[:] = _fit(base, -joints)
        return LegOdometry(twist, covariance, True)
    omega = np.zeros(3) if angular is None else np.asarray(angular, dtype=float)
    linear, covariance[:3, :3] = _fit(base[:, :3], -joints - base[:, 3:].dot(omega))
    covariance[3:, 3:] = np.eye(3) * UNMEASURED_VARIANCE
    return LegOdometry(np.concatenate([linear, omega]), covariance, False)


def _fit(matrix: np.ndarray, target: np.ndarray) -> tuple:
    """Least squares of `matrix x = target` (full column rank): x and its covariance."""
    u, singular, vt = np.linalg.svd(matrix, full_matrices=False)
    x = vt.T.dot(u.T.dot(target) / singular)
    redundancy = matrix.shape[0] - matrix.shape[1]
    residual = matrix.dot(x) - target
    variance = VELOCITY_VARIANCE_FLOOR
    if redundancy > 0:
        variance = max(residual.dot(residual) / redundancy, variance)
    return x, (vt.T / singular ** 2).dot(vt) * variance
