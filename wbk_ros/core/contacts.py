# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Contacts that come and go: stance, contact forces from efforts, and leg odometry.

Stance is a Schmitt trigger on each contact's normal force; the forces may come from the joint
efforts (quasi-static); leg odometry is the base twist that brings the stance contacts to rest.
"""

import math
from typing import NamedTuple, Optional, Sequence

import eigenpy
import numpy as np

try:
    from wbk_ros.core import _stance
except ImportError:
    _stance = None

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
"""Pivots below this share of the largest count as zero (rank of the base block)."""
IDENTITY = {3: np.eye(3), 6: np.eye(6)}
UNMEASURED = np.eye(3) * UNMEASURED_VARIANCE


def contacts_above_speed(residual: np.ndarray, rows: int, threshold_squared: float) -> int:
    """
    Return a bit mask: bit i set where contact i's residual rows exceed the threshold's square.

    One compiled call where the helper is built (it runs on every update with velocities);
    Python floats otherwise.
    """
    if _stance is not None:
        return _stance.contacts_above_speed(residual, rows, threshold_squared)
    values = residual.tolist()
    return sum(1 << i for i in range(len(values) // rows)
               if math.fsum(x * x for x in values[i * rows:(i + 1) * rows]) > threshold_squared)


def default_thresholds(mass: float, contacts: int, gravity: float = 9.81) -> tuple:
    """(on, off) [N]: half and a quarter of the weight each contact carries when all stand."""
    share = mass * gravity / max(contacts, 1)
    return 0.5 * share, 0.25 * share


class StanceTrigger:
    """
    A Schmitt trigger per contact: in contact above `force_on`, out of it below `force_off`.

    A contact whose force is unknown is UNKNOWN but remembers its last known state: a force that
    returns between the thresholds resumes it. A contact never known takes a first force between
    the thresholds as not in contact (stance needs the `force_on` evidence).
    """

    def __init__(self, contacts: int, force_on: float, force_off: float):
        self.force_on, self.force_off = force_on, force_off
        self.states = np.full(contacts, UNKNOWN, dtype=np.uint8)
        self.last_known = [UNKNOWN] * contacts
        """Each contact's last state from a known force (UNKNOWN: never, or forgotten)."""

    def update(self, forces: Sequence[Optional[float]]) -> np.ndarray:
        """Take each contact's normal force [N] (None: unknown); return the states."""
        states, known = self.states, self.last_known
        for i, force in enumerate(forces):
            if force is None:
                states[i] = UNKNOWN
                continue
            if force > self.force_on:
                known[i] = IN_CONTACT
            elif force < self.force_off or known[i] == UNKNOWN:
                known[i] = NOT_IN_CONTACT
            states[i] = known[i]
        return states

    def forget(self) -> None:
        """Every contact unknown, and no state to resume."""
        self.states[:] = UNKNOWN
        self.last_known = [UNKNOWN] * len(self.states)


def stack_rows(jacobians: Sequence[np.ndarray], rows: int) -> np.ndarray:
    """Stack the first `rows` rows of each 6 x nv Jacobian: the (rows * k, nv) J_c."""
    if rows == 6:
        return np.concatenate(jacobians)
    return np.concatenate([jacobian[:rows] for jacobian in jacobians])


def forces_from_efforts(stacked: np.ndarray, rows: int, effects: np.ndarray,
                        efforts: np.ndarray, normal: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Contact forces (contacts, rows) that explain the joint efforts quasi-statically.

    On the joint rows, `tau = h(q, v) - sum_i J_i^T f_i`; solved for all f_i together in least
    squares, `stacked` being the contacts' stacked J_c (C-contiguous). With LOCAL_WORLD_ALIGNED
    Jacobians each f_i is the force (then torque) on the robot at the contact frame's origin in
    world axes: its normal force is f_i[2], written into `normal` if given. The normal equations
    are solved in one compiled call (`_stance.c`); contacts the joints cannot tell
    apart, or a tree the helper was not built in, take Eigen's pivoting QR.
    """
    normal = np.empty(len(stacked) // rows) if normal is None else normal
    if _stance is not None:
        forces = np.empty(len(stacked))
        if _stance.forces(stacked, effects, efforts, rows, forces, normal):
            return forces.reshape(-1, rows)
    forces = eigenpy.ColPivHouseholderQR(stacked[:, 6:].T).solve(effects[6:] - efforts[6:])
    normal[:] = forces[2::rows]
    return forces.reshape(-1, rows)


class LegOdometry(NamedTuple):
    """A base twist [linear; angular] in the root joint frame, with its 6 x 6 covariance."""

    twist: np.ndarray
    covariance: np.ndarray
    angular_from_contacts: bool
    """False where the stance rows do not fix the angular velocity (taken from odometry)."""


def leg_odometry(stacked: np.ndarray, rows: int, v: np.ndarray,
                 angular: Optional[np.ndarray] = None, out: Optional[LegOdometry] = None,
                 angular_covariance: Optional[np.ndarray] = None) -> LegOdometry:
    """
    Solve `J_c v = 0` over the stance contacts' rows for the base block, joint velocities given.

    `stacked` is the stance contacts' J_c in LOCAL or LOCAL_WORLD_ALIGNED (the least-squares fit
    is the same in both: each contact's rows only turn). The covariance is the fit's residual
    variance (how well the contacts agree) times (A^T A)^-1. Where the rows leave directions of
    the base twist free (one point contact: every rotation about it; two: the rotation about
    the line through them), those are borrowed from `angular` [rad/s, root frame; None: 0],
    whose 3 x 3 `angular_covariance` (None or all zeros: unknown, UNMEASURED_VARIANCE) is
    propagated into every block, linear and cross terms included. `out` lends its twist and
    covariance arrays to write into.
    """
    twist, covariance = (np.zeros(6), np.zeros((6, 6))) if out is None else out[:2]
    if (rows == 6 or len(stacked) >= 9) and _fit(stacked, v, None, twist, covariance):
        return LegOdometry(twist, covariance, True)
    _fit_borrowing(stacked, v, angular, angular_covariance, twist, covariance)
    return LegOdometry(twist, covariance, False)


def add_joint_velocity_covariance(stacked: np.ndarray, variance: np.ndarray,
                                  covariance: np.ndarray) -> None:
    """
    Add to `covariance` (6 x 6) what the joint velocities' noise gives leg odometry's twist.

    The twist is linear in the joint velocities, `x = M v_j`: `M = -A^+ B` (A the stance rows'
    base columns, B their joint columns), its free directions (rotations about one or two
    point contacts) replaced by the borrowed angular velocity, which the joints do not move:
    `M = (I - N P S_omega) (-A^+ B)`. `variance` holds each joint's, in v[6:]'s order. Where
    the rows fix the whole twist (the usual stance) A^+ is `(A^T A)^-1 A^T`, a 6 x 6 solve: one
    compiled call where the helper is built.
    """
    full = len(stacked) >= 6
    if full and _stance is not None and _stance.joint_noise(stacked, variance, covariance):
        return
    matrix, joints = stacked[:, :6], stacked[:, 6:]
    spread = (joints * variance).dot(joints.T)
    """B Sigma B^T: the noise of the stance rows' joint part."""
    if full:
        normal = eigenpy.LLT(matrix.T.dot(matrix))
        if normal.rcond() > RANK_TOLERANCE:
            pseudo = normal.solve(matrix.T)
            covariance += pseudo.dot(spread).dot(pseudo.T)
            return
    block = _base_block(matrix)
    mapping = block.kept.dot(block.pseudo)
    covariance += mapping.dot(spread).dot(mapping.T)


class _BaseBlock(NamedTuple):
    """The stance rows' base block A as least squares needs it, free directions included."""

    pseudo: np.ndarray
    """A^+ (6 x rows), the minimum-norm inverse."""
    rank: int
    borrow: np.ndarray
    """N P (6 x 3): how a borrowed angular velocity moves the twist (zero at full rank)."""
    kept: np.ndarray
    """M = I - N P S_omega: what of a fitted twist stays once the free directions are borrowed."""


def _base_block(matrix: np.ndarray) -> _BaseBlock:
    """Return A^+, A's rank and the borrowing of its free directions, N being its null space."""
    u, singular, vt = np.linalg.svd(matrix, full_matrices=True)
    rank = int(np.sum(singular > RANK_TOLERANCE * singular[0])) if len(singular) else 0
    pseudo = (vt[:rank].T / singular[:rank]).dot(u[:, :rank].T)
    null = vt[rank:].T
    borrow = null.dot(np.linalg.pinv(null[3:])) if rank < 6 else np.zeros((6, 3))
    kept = np.eye(6)
    kept[:, 3:] -= borrow
    return _BaseBlock(pseudo, rank, borrow, kept)


def _fit_borrowing(stacked: np.ndarray, v: np.ndarray, angular: Optional[np.ndarray],
                   angular_covariance: Optional[np.ndarray], twist: np.ndarray,
                   covariance: np.ndarray) -> None:
    """
    Fit what the rows fix, borrow the free directions from the given angular velocity.

    With A the base columns, b = -J_joints v_joints and N an orthonormal basis of A's null
    space: x = x_p + N P (omega - x_p[3:]), P = (N_omega)^+, x_p = A^+ b. To first order
    Sigma = M Sigma_p M^T + N P Sigma_omega P^T N^T, M = I - N P S_omega, Sigma_p = s^2 (A^T A)^+.
    """
    matrix, moved = stacked[:, :6], -stacked[:, 6:].dot(v[6:])
    block = _base_block(matrix)
    particular = block.pseudo.dot(moved)
    residual = matrix.dot(particular) - moved
    redundancy = len(stacked) - block.rank
    variance = (max(residual.dot(residual) / redundancy, VELOCITY_VARIANCE_FLOOR) if redundancy > 0
                else VELOCITY_VARIANCE_FLOOR)
    omega = np.zeros(3) if angular is None else np.asarray(angular, dtype=float)
    sigma_omega = (UNMEASURED if angular_covariance is None or not np.any(angular_covariance)
                   else np.asarray(angular_covariance, dtype=float))
    borrow, kept = block.borrow, block.kept
    twist[:] = particular + borrow.dot(omega - particular[3:])
    fitted = variance * block.pseudo.dot(block.pseudo.T)
    covariance[:] = kept.dot(fitted).dot(kept.T) + borrow.dot(sigma_omega).dot(borrow.T)


def _fit(stacked: np.ndarray, v: np.ndarray, angular: Optional[np.ndarray], twist: np.ndarray,
         covariance: np.ndarray) -> bool:
    """
    Fit the base block (or its linear part, `angular` given) into twist and covariance.

    False where the rows do not determine the unknowns. One compiled call where the helper is
    built; Eigen's Cholesky otherwise.
    """
    if _stance is not None:
        return _stance.base_twist(stacked, v, angular, VELOCITY_VARIANCE_FLOOR,
                                  UNMEASURED_VARIANCE, twist, covariance)
    inverse, rss = _fit_by_eigen(stacked, v, angular, twist)
    if inverse is None:
        return False
    unknowns = len(inverse)
    redundancy = len(stacked) - unknowns
    variance = max(rss / redundancy, VELOCITY_VARIANCE_FLOOR) if redundancy > 0 else \
        VELOCITY_VARIANCE_FLOOR
    covariance[:unknowns, :unknowns] = inverse * variance
    if angular is not None:
        covariance[3:, 3:] = UNMEASURED
    return True


def _fit_by_eigen(stacked: np.ndarray, v: np.ndarray, angular: Optional[np.ndarray],
                  twist: np.ndarray) -> tuple:
    """Fit without the helper, into twist: ((A^T A)^-1 or None where singular, residual sum)."""
    moved = stacked[:, 6:].dot(v[6:])
    if angular is None:
        matrix = stacked[:, :6]
    else:
        matrix, twist[3:] = stacked[:, :3], angular
        moved = moved + stacked[:, 3:6].dot(angular)
    normal = eigenpy.LLT(matrix.T.dot(matrix))
    if normal.rcond() <= RANK_TOLERANCE:
        return None, 0.0
    columns = matrix.shape[1]
    twist[:columns] = -normal.solve(matrix.T.dot(moved))
    residual = matrix.dot(twist[:columns]) + moved
    return normal.solve(IDENTITY[columns]), float(residual.dot(residual))
