# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Mimic joints driven outside Pinocchio, for models its native mimic cannot build.

Pinocchio's `mimic=True` needs a follower of the same configuration space as its leader (a
continuous joint following a revolute one is refused). Such a model is built with its followers
as ordinary joints, and this coupling maps the independent coordinates onto them:
`q_f = m q_l + o` (the angle, for a continuous joint), `v_f = m v_l`, and every Jacobian is
folded back to the independent joints, `J G` with `G = d v_full / d v`.
"""

from dataclasses import dataclass
import math

import numpy as np
import pinocchio as pin

from wbk_ros.core.description import MimicTag
from wbk_ros.core.errors import ModelError


@dataclass(frozen=True)
class _Follower:
    """Where one follower and its (independent) leader live in the full q and v."""

    q_at: int
    unbounded: bool
    leader_q_at: int
    leader_unbounded: bool
    v_at: int
    leader_v_at: int
    multiplier: float
    offset: float


class MimicCoupling:
    """Maps the independent (q, v) of a model onto the full (q, v) Pinocchio runs."""

    def __init__(self, pin_model: pin.Model, tags: dict):
        self._followers = [_follower(pin_model, tag) for tag in _resolved(tags).values()]
        follower_q = {i for f in self._followers
                      for i in range(f.q_at, f.q_at + (2 if f.unbounded else 1))}
        follower_v = {f.v_at for f in self._followers}
        self.q_keep = np.array([i for i in range(pin_model.nq) if i not in follower_q],
                               dtype=np.intp)
        """Entries of the full q that are independent coordinates, in order."""
        self.v_keep = np.array([i for i in range(pin_model.nv) if i not in follower_v],
                               dtype=np.intp)
        v_index = {full: independent for independent, full in enumerate(self.v_keep)}
        q_index = {full: independent for independent, full in enumerate(self.q_keep)}
        self.fold = np.zeros((pin_model.nv, len(self.v_keep)))
        """G = d v_full / d v: `J_full @ fold` is a Jacobian in the independent joints."""
        self.fold[self.v_keep, np.arange(len(self.v_keep))] = 1.0
        for f in self._followers:
            self.fold[f.v_at, v_index[f.leader_v_at]] = f.multiplier
        self.follower_names = tuple(tags)
        self.independent_q = q_index
        """Full q entry -> independent q entry, for the joints that keep theirs."""
        self.independent_v = v_index
        self.full_q = np.zeros(pin_model.nq)
        self.full_v = np.zeros(pin_model.nv)

    @property
    def nq(self) -> int:
        """Size of the independent configuration."""
        return len(self.q_keep)

    @property
    def nv(self) -> int:
        """Size of the independent velocity."""
        return len(self.v_keep)

    def expand_q(self, q: np.ndarray) -> np.ndarray:
        """Return the full configuration of independent q (a buffer the next call overwrites)."""
        full = self.full_q
        full[self.q_keep] = q
        for f in self._followers:
            at = f.leader_q_at
            angle = (math.atan2(full[at + 1], full[at]) if f.leader_unbounded else full[at])
            angle = f.multiplier * angle + f.offset
            if f.unbounded:
                full[f.q_at], full[f.q_at + 1] = math.cos(angle), math.sin(angle)
            else:
                full[f.q_at] = angle
        return full

    def expand_v(self, v: np.ndarray) -> np.ndarray:
        """Return the full velocity of independent v (a buffer the next call overwrites)."""
        return self.fold.dot(v, self.full_v)


def _resolved(tags: dict) -> dict:
    """Each follower's tag with its leader followed back to an independent joint."""
    resolved = {}
    for name, tag in tags.items():
        seen, leader, multiplier, offset = {name}, tag.leader, tag.multiplier, tag.offset
        while leader in tags:
            if leader in seen:
                raise ModelError(f'joint "{name}" mimics itself through a loop of <mimic> tags')
            seen.add(leader)
            upstream = tags[leader]
            leader, multiplier, offset = (upstream.leader, multiplier * upstream.multiplier,
                                          multiplier * upstream.offset + offset)
        resolved[name] = MimicTag(name, leader, multiplier, offset)
    return resolved


def _follower(pin_model: pin.Model, tag: MimicTag) -> _Follower:
    joint, leader = (_one_dof_joint(pin_model, name) for name in (tag.follower, tag.leader))
    return _Follower(joint.idx_q, joint.nq == 2, leader.idx_q, leader.nq == 2, joint.idx_v,
                     leader.idx_v, tag.multiplier, tag.offset)


def _one_dof_joint(pin_model: pin.Model, name: str):
    if not pin_model.existJointName(name):
        raise ModelError(f'mimic joint "{name}" is not a movable joint of the model')
    joint = pin_model.joints[pin_model.getJointId(name)]
    if joint.nv != 1:
        raise ModelError(f'mimic joint "{name}" has {joint.nv} degrees of freedom; '
                         'a mimic couples 1-DoF joints')
    return joint
