# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The rotation-group series an IMU's integration needs, on Pinocchio's `exp3` and `Jexp3`.

`Gamma_m(phi) = sum_n phi^n / (n + m)!` with `phi = [phi]_x` (Hartley et al. 2020, eq. 40):
Gamma_0 is the rotation `exp3`, Gamma_1 its left Jacobian, Gamma_2 the double integral.
"""

import math

import numpy as np
import pinocchio as pin

SMALL_ANGLE = 1e-5
"""Below this rotation [rad] the series are summed to their first terms (the closed forms
divide by powers of the angle)."""


def skew(vector: np.ndarray) -> np.ndarray:
    """Return `[w]_x`, the 3 x 3 cross-product matrix of w: `[w]_x u = w x u`."""
    x, y, z = vector
    return np.array(((0.0, -z, y), (z, 0.0, -x), (-y, x, 0.0)))


def left_jacobian(phi: np.ndarray) -> np.ndarray:
    """Return Gamma_1(phi), SO(3)'s left Jacobian: `exp3(phi + d) = exp3(J_l d) exp3(phi)`."""
    return pin.Jexp3(phi).T


def gamma2(phi: np.ndarray) -> np.ndarray:
    """Return Gamma_2(phi) = sum phi^n / (n + 2)!: the position term of a constant-rate step."""
    angle = math.sqrt(float(phi.dot(phi)))
    cross = skew(phi)
    if angle < SMALL_ANGLE:
        return 0.5 * np.eye(3) + cross / 6.0 + cross.dot(cross) / 24.0
    return (0.5 * np.eye(3) + (angle - math.sin(angle)) / angle ** 3 * cross
            + (angle ** 2 + 2.0 * math.cos(angle) - 2.0) / (2.0 * angle ** 4) * cross.dot(cross))


def gravity_aligned(specific_force: np.ndarray) -> np.ndarray:
    """
    Return the rotation world <- sensor with no yaw that explains a specific force at rest.

    At rest an accelerometer reads `R^T (0, 0, +g)`: the world's up in the sensor frame.
    """
    up = np.asarray(specific_force, dtype=float)
    up = up / np.linalg.norm(up)
    axis = np.cross(up, (0.0, 0.0, 1.0))
    sine, cosine = np.linalg.norm(axis), float(up[2])
    if sine < 1e-12:
        return np.eye(3) if cosine > 0 else np.diag((1.0, -1.0, -1.0))
    return pin.exp3(axis / sine * math.atan2(sine, cosine))


def yaw_of(rotation: np.ndarray) -> float:
    """Return the yaw [rad] (rotation about world z) of a rotation world <- body, ZYX order."""
    return math.atan2(rotation[1, 0], rotation[0, 0])
