# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Joint velocities from positions alone: filtered differentiation, per joint, on its own stamps.

Each joint's backward difference `(q_k - q_{k-1}) / dt` passes a first-order low-pass of cutoff
f_c, `v_k = a v_{k-1} + (1 - a) (q_k - q_{k-1}) / dt` with `a = exp(-2 pi f_c dt)`: the discrete
form of `s / (1 + s / (2 pi f_c))`; the first difference starts it as it is. Continuous joints
are differenced on the circle. Position noise sigma becomes velocity noise of variance
`2 sigma^2 (1 - a)^2 / ((1 + a) dt^2)`.
"""

import math
from typing import Optional

import numpy as np

from wbk_ros.core.model import JointKind, RobotModel

SAMPLES_TO_SETTLE = 2
"""Positions a joint needs before its velocity is given: one difference."""


def differenced_variance(position_noise: float, cutoff_hz: float, dt: float) -> float:
    """Return the variance [(rad/s)^2] white position noise leaves in a filtered difference."""
    a = math.exp(-2.0 * math.pi * cutoff_hz * dt)
    return 2.0 * position_noise ** 2 * (1.0 - a) ** 2 / ((1.0 + a) * dt * dt)


class JointVelocityFilter:
    """Differentiates the joints' positions in a state's q into velocities in its v layout."""

    def __init__(self, model: RobotModel, cutoff_hz: float):
        self.cutoff_hz = cutoff_hz
        self._decay = -2.0 * math.pi * cutoff_hz
        """a = exp(decay * dt); 0 (a plain difference) at cutoff 0."""
        slots = list(model.joint_slots.values())
        self._q_index = np.array([slot.idx_q for slot in slots], dtype=np.intp)
        self._v_index = np.array([slot.idx_v for slot in slots], dtype=np.intp)
        self._circular = np.array([slot.kind is not JointKind.SCALAR for slot in slots])
        count = len(slots)
        self._angle = np.zeros(count)
        self._stamp_ns = np.zeros(count, dtype=np.int64)
        self._samples = np.zeros(count, dtype=np.int64)
        self._plans: dict = {}
        """id(slots) -> (slots, q indices, v indices, circular positions, their cos indices)."""
        self.velocity = np.zeros(count)
        """The filtered velocity of each joint (model joint order)."""
        self.period_s: Optional[float] = None
        """The last joint's sampling period [s]: what the noise of the estimates depends on."""

    def _plan(self, slots) -> tuple:
        plan = self._plans.get(id(slots))
        if plan is None or plan[0] is not slots:
            q_at, circular = self._q_index[slots], self._circular[slots]
            plan = self._plans[id(slots)] = (slots, q_at, self._v_index[slots],
                                             np.flatnonzero(circular), q_at[circular])
        return plan

    def update(self, q: np.ndarray, v: np.ndarray, slots, stamp_ns: int) -> bool:
        """
        Take the positions of the joints `slots` (index or slice) in q at `stamp_ns`.

        Writes their velocity into v; returns whether every one of them has a velocity (each
        has had two positions). A stamp not after a joint's last leaves it as it was.
        """
        _, q_at, v_at, circular, cos_at = self._plan(slots)
        angle = q[q_at]
        if len(circular):
            angle[circular] = np.arctan2(q[cos_at + 1], q[cos_at])
        dt = (stamp_ns - self._stamp_ns[slots]) * 1e-9
        step = angle - self._angle[slots]
        if len(circular):
            step[circular] = np.remainder(step[circular] + math.pi, 2 * math.pi) - math.pi
        samples = self._samples[slots].copy()
        if (samples > 1).all() and (dt > 0).all():
            decay = np.exp(self._decay * dt)
            velocity = decay * self.velocity[slots] + (1.0 - decay) * step / dt
            self._angle[slots], self._stamp_ns[slots] = angle, stamp_ns
            self._samples[slots] = samples + 1
            self.period_s = float(dt[0])
        else:
            velocity = self._update_some(slots, angle, step, dt, samples, stamp_ns)
        self.velocity[slots] = velocity
        v[v_at] = velocity
        return bool(samples.min() + 1 >= SAMPLES_TO_SETTLE) if len(samples) else True

    def _update_some(self, slots, angle, step, dt, samples, stamp_ns) -> np.ndarray:
        """Update the joints whose stamp moved on; start those never seen."""
        moving = (samples > 0) & (dt > 0)
        later = (samples == 0) | (dt > 0)
        safe = np.where(moving, dt, 1.0)
        decay = np.where(samples > 1, np.exp(self._decay * safe), 0.0)
        velocity = np.where(moving, decay * self.velocity[slots] + (1.0 - decay) * step / safe,
                            self.velocity[slots])
        self._angle[slots] = np.where(later, angle, self._angle[slots])
        self._stamp_ns[slots] = np.where(later, stamp_ns, self._stamp_ns[slots])
        self._samples[slots] = samples + later
        if moving.any():
            self.period_s = float(dt[moving][0])
        return velocity

    @property
    def estimated(self) -> np.ndarray:
        """Tell, per joint (model joint order), whether its velocity was estimated here."""
        return self._samples > 0

    def v_indices(self, slots) -> np.ndarray:
        """Return where the joints `slots` sit in v."""
        return self._plan(slots)[2]

    def variance(self, position_noise: float) -> float:
        """Return the estimates' noise variance [(rad/s)^2] at the last sampling period."""
        if self.period_s is None:
            return math.inf
        return differenced_variance(position_noise, self.cutoff_hz, self.period_s)

    def forget(self) -> None:
        """Time ran back: every joint starts again from its next position."""
        self._samples[:] = 0
        self.velocity[:] = 0.0
