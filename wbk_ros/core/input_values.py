# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What an input value must be: finite, within MAX_MAGNITUDE, a quaternion of unit norm."""

import math
from typing import Sequence

from wbk_ros.core.errors import (
    NonFiniteError,
    NonUnitQuaternionError,
    OutOfRangeError,
    ZeroQuaternionError,
)

QUATERNION_NORM_TOLERANCE = 1e-3
"""A quaternion with |norm - 1| below this is normalized; above it is refused."""
ZERO_NORM = 1e-6
MAX_MAGNITUDE = 1e12
"""Largest accepted |value| [m, rad, m/s, rad/s]: beyond any robot, and far from overflowing
the products the kinematics take of it (found by a property test: v = 1.5e308 made J v inf)."""


def within(values: Sequence[float]) -> bool:
    """Tell whether every |value| is within MAX_MAGNITUDE."""
    return all(abs(value) <= MAX_MAGNITUDE for value in values)


def check_values(values: Sequence[float], what: str) -> None:
    """
    Refuse NaN, Inf and magnitudes beyond MAX_MAGNITUDE.

    A sum of magnitudes within the bound holds every magnitude within it (and is NaN for a NaN),
    so the values are looked at one by one only when it is not.
    """
    if not sum(map(abs, values)) <= MAX_MAGNITUDE:
        if not all(map(math.isfinite, values)):
            raise NonFiniteError(f'{what} contains NaN or Inf')
        if max(map(abs, values)) > MAX_MAGNITUDE:
            raise OutOfRangeError(f'{what} has a value beyond {MAX_MAGNITUDE:g}')


def unit_quaternion(x: float, y: float, z: float, w: float) -> tuple:
    """Normalize a quaternion that is within tolerance of unit norm; refuse others."""
    norm = math.hypot(x, y, z, w)
    if norm < ZERO_NORM:
        raise ZeroQuaternionError('orientation quaternion has zero norm')
    if abs(norm - 1.0) >= QUATERNION_NORM_TOLERANCE:
        raise NonUnitQuaternionError(f'orientation quaternion has norm {norm:.6g}, not 1')
    return x / norm, y / norm, z / norm, w / norm
