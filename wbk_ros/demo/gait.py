# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Stepping for the demo humanoid, kinematically consistent with a planted stance foot.

Joint motion is scripted; the base follows from the stance sole: its pose from the sole's fixed
world pose and the leg's forward kinematics, its twist from J_c v = 0 solved for the base block.
In place by default; with a stride (hip pitch swung forward, the ankle keeping the sole level)
and a turn (hip yaw) it walks: each step's stance sole lies where the swing sole landed.
The stance sole carries the body weight, the swing sole a trace of it; the joint efforts are the
quasi-static ones of that support. A slide (`slip_step`) moves the stance sole for one step.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence

import numpy as np
import pinocchio as pin

from wbk_ros.core import RobotModel, RobotState

STEP_PERIOD = 0.8
"""Seconds per step; the stance foot alternates every step."""
SWING_LIFT = 0.35
"""Extra hip/knee flexion [rad] of the swing leg at mid-step."""
STANCE_DIP = 0.08
"""Extra hip/knee flexion [rad] of the stance leg at mid-step (the base bobs)."""
SWAY = 0.06
"""Hip and ankle roll [rad] at mid-step towards the stance side."""
NOMINAL_PITCH = (-0.3, 0.6, -0.3)
"""Hip pitch, knee, ankle pitch [rad] of a leg at rest."""
HEAD_RATE = 0.5
"""Head yaw rate [rad/s]; the head is on a continuous joint and turns without end."""
SWING_LOAD = 0.01
"""Share of the body weight a swing sole's sensor reads (noise, cable drag)."""
SLIDE_SPEED = 0.3
"""Speed [m/s] along world x of a stance sole that slides."""
GRAVITY = 9.81


@dataclass(frozen=True)
class GaitSample:
    """One instant of the motion: what JointState and Odometry carry."""

    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    base_pose: np.ndarray
    """Pose of base_link in the world: [x y z qx qy qz qw]."""
    base_twist: np.ndarray
    """Twist of base_link expressed in base_link: [vx vy vz wx wy wz]."""
    stance: str
    """Side of the planted foot: 'l' or 'r'."""
    sole_forces: dict
    """Side -> force [N] on the robot at that sole, in the sole's frame."""
    joint_efforts: np.ndarray
    """Quasi-static joint efforts of that support, in joint_names order (empty if not asked)."""


class SteppingGait:
    """Stepping in place: `sample(t)` gives joints and a base consistent with the stance sole."""

    def __init__(self, model: RobotModel, slip_step: Optional[int] = None,
                 with_efforts: bool = True, stride: float = 0.0, turn: float = 0.0):
        """
        Step in place, or walk: `stride` [rad] of hip pitch each way, `turn` [rad] of yaw a step.

        The stride and the turn reach zero speed at each touch-down: the base velocity stays
        continuous through the stance changes.
        """
        self.model = model
        self.stride, self.turn = stride, turn
        self.slip_step = slip_step
        """The step (0, 1, ...) during which the stance sole slides; None: it never does."""
        self.with_efforts = with_efforts
        """Compute the joint efforts (RNEA per sample); without, samples carry none."""
        self.weight = pin.computeTotalMass(model.pin_model) * GRAVITY
        self.joint_names = model.joint_names
        self._data = model.pin_model.createData()
        self._state = RobotState(model)
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self._sole_ids = {side: model.frame_id(f'{side}_sole') for side in 'lr'}
        q_rest, _ = self._joints(0.0)
        base_M_soles = self._base_M_soles(q_rest)
        # Base above the origin, soles flat on the ground (z = 0).
        height = -base_M_soles['l'].translation[2]
        world_M_base = pin.SE3(np.eye(3), np.array([0.0, 0.0, height]))
        self._stance_soles = [world_M_base * base_M_soles['l']]
        """World pose of each step's stance sole, found as the steps are first sampled."""

    def stance_sole(self, step: int) -> pin.SE3:
        """Return the world pose of the stance sole of `step`: where the last swing sole landed."""
        soles = self._stance_soles
        while len(soles) <= step:
            n = len(soles)
            base_M = self._base_M_soles(self._joints(n * STEP_PERIOD)[0])
            landed, lifted = ('l', 'r') if n % 2 == 0 else ('r', 'l')
            soles.append(soles[-1] * base_M[lifted].inverse() * base_M[landed])
        return soles[step]

    def sample(self, t: float) -> GaitSample:
        """Joint and base state at time t [s]."""
        step = int(t // STEP_PERIOD)
        stance = 'l' if step % 2 == 0 else 'r'
        joint_q, joint_v = self._joints(t)
        base_M_soles = self._base_M_soles(joint_q)
        base_M_sole = base_M_soles[stance]
        offset, speed = self._slide(t)
        world_M_sole = self.stance_sole(max(step, 0))
        world_M_sole = pin.SE3(world_M_sole.rotation, world_M_sole.translation + offset)
        world_M_base = world_M_sole * base_M_sole.inverse()
        q = np.concatenate([pin.SE3ToXYZQUAT(world_M_base), self._to_q(joint_q)])
        model, data, sole = self.model.pin_model, self._data, self._sole_ids[stance]
        jacobian = pin.computeFrameJacobian(model, data, q, sole, pin.ReferenceFrame.LOCAL)
        sole_twist = np.concatenate([world_M_sole.rotation.T @ speed, np.zeros(3)])
        base_twist = np.linalg.solve(jacobian[:, :6], sole_twist - jacobian[:, 6:] @ joint_v)
        loads = {side: np.array([0.0, 0.0, self.weight * (1.0 if side == stance else SWING_LOAD)])
                 for side in 'lr'}
        forces = {side: (world_M_base * base_M_soles[side]).rotation.T @ load
                  for side, load in loads.items()}
        efforts = (self._efforts(q, np.concatenate([base_twist, joint_v]), loads)
                   if self.with_efforts else np.zeros(0))
        return GaitSample(joint_q, joint_v, q[:7].copy(), base_twist, stance, forces, efforts)

    def _slide(self, t: float) -> tuple:
        """World offset [m] of the soles slid so far, and the stance sole's velocity [m/s]."""
        if self.slip_step is None:
            return np.zeros(3), np.zeros(3)
        sliding = min(max(t - self.slip_step * STEP_PERIOD, 0.0), STEP_PERIOD)
        moving = 0.0 < sliding < STEP_PERIOD
        return (np.array([SLIDE_SPEED * sliding, 0.0, 0.0]),
                np.array([SLIDE_SPEED if moving else 0.0, 0.0, 0.0]))

    def _efforts(self, q: np.ndarray, v: np.ndarray, loads: dict) -> np.ndarray:
        """Quasi-static efforts `tau = h(q, v) - sum J_i^T f_i` of the soles' world loads."""
        model, data = self.model.pin_model, self._data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        tau = pin.nonLinearEffects(model, data, q, v)
        for side, frame_id in self._sole_ids.items():
            jacobian = pin.getFrameJacobian(model, data, frame_id,
                                            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            tau -= jacobian[:3].T @ loads[side]
        return np.array([tau[self.model.joint_slots[name].idx_v] for name in self.joint_names])

    def _joints(self, t: float) -> tuple:
        """Joint positions and velocities by the scripted pattern, in joint_names order."""
        position = np.zeros(len(self.joint_names))
        velocity = np.zeros(len(self.joint_names))
        step = int(t // STEP_PERIOD)
        s = (t % STEP_PERIOD) / STEP_PERIOD
        bump = math.sin(math.pi * s) ** 2
        bump_rate = math.pi * math.sin(2 * math.pi * s) / STEP_PERIOD
        stance = 'l' if step % 2 == 0 else 'r'
        sway_sign = 1.0 if stance == 'l' else -1.0
        reach = math.cos(math.pi * s)
        reach_rate = -math.pi * math.sin(math.pi * s) / STEP_PERIOD

        def put(name: str, value: float, rate: float) -> None:
            position[self._index[name]] = value
            velocity[self._index[name]] = rate

        for side in 'lr':
            flex = SWING_LIFT if side != stance else STANCE_DIP
            hip, knee, ankle = NOMINAL_PITCH
            put(f'{side}_hip_pitch', hip - flex * bump, -flex * bump_rate)
            put(f'{side}_knee', knee + 2 * flex * bump, 2 * flex * bump_rate)
            put(f'{side}_ankle_pitch', ankle - flex * bump, -flex * bump_rate)
            put(f'{side}_hip_roll', sway_sign * SWAY * bump, sway_sign * SWAY * bump_rate)
            put(f'{side}_ankle_roll', -sway_sign * SWAY * bump, -sway_sign * SWAY * bump_rate)
            if self.stride or self.turn:
                self._swing_forward(put, position, velocity, side,
                                    reach if side == stance else -reach,
                                    reach_rate if side == stance else -reach_rate)
        phase = 2 * math.pi * t / (2 * STEP_PERIOD)
        rate = 2 * math.pi / (2 * STEP_PERIOD)
        put('l_shoulder_pitch', 0.3 * math.sin(phase), 0.3 * rate * math.cos(phase))
        put('r_shoulder_pitch', -0.3 * math.sin(phase), -0.3 * rate * math.cos(phase))
        put('l_elbow', -0.4, 0.0)
        put('r_elbow', -0.4, 0.0)
        put('torso_yaw', 0.1 * math.sin(phase), 0.1 * rate * math.cos(phase))
        put('head_yaw', math.remainder(HEAD_RATE * t, 2 * math.pi), HEAD_RATE)
        return position, velocity

    def _swing_forward(self, put, position: Sequence[float], velocity: Sequence[float],
                       side: str, reach: float, rate: float) -> None:
        """Add the stride (hip pitch, the ankle undoing it) and the turn (hip yaw) of a leg."""
        index = self._index
        for name, gain in ((f'{side}_hip_pitch', -self.stride),
                           (f'{side}_ankle_pitch', self.stride),
                           (f'{side}_hip_yaw', 0.5 * self.turn)):
            put(name, position[index[name]] + gain * reach, velocity[index[name]] + gain * rate)

    def _to_q(self, joint_positions: np.ndarray) -> np.ndarray:
        """Joint part of Pinocchio's q (continuous joints as cos, sin), assembled by the core."""
        self._state.set_joints(self.joint_names, joint_positions)
        return self._state.q[7:].copy()

    def _base_M_soles(self, joint_positions: np.ndarray) -> dict:
        q = np.concatenate([[0, 0, 0, 0, 0, 0, 1], self._to_q(joint_positions)])
        pin.framesForwardKinematics(self.model.pin_model, self._data, q)
        return {side: pin.SE3(self._data.oMf[i]) for side, i in self._sole_ids.items()}
