# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What an input value must be: finite, within MAX_MAGNITUDE, a quaternion of unit norm, sized."""

import math
from typing import Sequence

import numpy as np

from wbk_ros.core.errors import (
    LengthMismatchError,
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


def flat_values(values: Sequence[float], size: int, what: str) -> Sequence[float]:
    """Return a message array as a flat sequence, () if absent; refuse a wrong length."""
    if len(values) == 0:
        return ()
    if isinstance(values, np.ndarray):
        if values.ndim != 1:
            raise LengthMismatchError(f'joint {what} values must be a flat sequence')
        values = values.tolist()
    if len(values) != size:
        raise LengthMismatchError(f'{len(values)} {what} values for {size} joint names')
    return values


def merge_joints(positions: Sequence[float], velocities: Sequence[float], maps: tuple,
                 q: np.ndarray, v: np.ndarray) -> int:
    """Do what `_merge.joints` does, with numpy: 1 (nothing written) if a value is refused."""
    if not (within(positions) and within(velocities)):
        return 1
    scalar_from, scalar_to, cos_from, cos_to, v_from, v_to = maps
    if len(positions):
        values = np.asarray(positions, dtype=float)
        q[scalar_to] = values[scalar_from]
        q[cos_to] = np.cos(values[cos_from])
        q[cos_to + 1] = np.sin(values[cos_from])
    if len(velocities):
        v[v_to] = np.asarray(velocities, dtype=float)[v_from]
    return 0
