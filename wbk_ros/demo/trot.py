# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A trotting quadruped, kinematically consistent: stance feet at rest, the base moving.

The base follows a circle at a steady speed, bobbing and rocking a little; diagonal pairs of
feet alternate, each stance foot planted where the base will be over it at mid-stance, each
swing foot carried to its next spot on a minimum-jerk path with a lift. The joints follow by
inverse kinematics of each leg (Newton on Pinocchio's Jacobian, to 1e-12 m); their velocities
from the feet's velocities relative to the base, so J_c v = 0 holds for every stance foot.
"""

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from wbk_ros.core import RobotModel, RobotState

GRAVITY = np.array((0.0, 0.0, -9.81))
TROT_PERIOD = 0.5
"""Seconds per gait cycle; each diagonal pair stands half of it."""
SPEED = 0.3
"""Base speed [m/s] along its circle."""
RADIUS = 3.0
"""Radius [m] of the base's circle."""
LIFT = 0.04
"""Height [m] a swing foot is lifted to at mid-swing."""
BOB, ROCK = 0.008, 0.03
"""Base height [m] and roll/pitch [rad] oscillation amplitudes, twice per cycle."""
DIFFERENCE_STEP = 1e-5
"""Seconds either side for the base's derivatives by central differences."""
STANDING = {'HFE': 0.8, 'KFE': -1.6}
"""Front legs' hip and knee [rad] at rest; hind legs take the opposite signs."""
FEET = ('FL_FOOT', 'FR_FOOT', 'HL_FOOT', 'HR_FOOT')
PHASE = {'FL_FOOT': 0.0, 'HR_FOOT': 0.0, 'FR_FOOT': 0.5, 'HL_FOOT': 0.5}
"""Where in the cycle each foot's stance starts (diagonal pairs together)."""


class TrotSample(NamedTuple):
    """One instant of the trot: what JointState, Odometry, the IMU and the feet carry."""

    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    base_pose: np.ndarray
    """[x y z qx qy qz qw] of the base in the world."""
    base_twist: np.ndarray
    """[linear; angular] of the base, expressed in the base."""
    stance: tuple
    """Per foot (FEET order): standing."""
    gyro: np.ndarray
    """True angular velocity [rad/s] of the base, in the base."""
    specific_force: np.ndarray
    """True specific force [m/s^2] at the base origin, in the base."""
    foot_rotations: tuple
    """World rotation of each foot frame (for its force sensor's frame)."""


def _minimum_jerk(s: float) -> tuple:
    """Return the minimum-jerk blend 10s^3 - 15s^4 + 6s^5 and its derivative in s."""
    return (s ** 3 * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) ** 2)


class TrotGait:
    """A quadruped of four 3-joint legs named like solo12's, trotting on a circle."""

    def __init__(self, model: RobotModel):
        self.model = model
        self.joint_names = model.joint_names
        self._data = model.pin_model.createData()
        self._state = RobotState(model)
        self._feet = [model.frame_id(foot) for foot in FEET]
        self._legs = [[model.joint_slots[f'{foot[:2]}_{joint}'].idx_v - 6
                       for joint in ('HAA', 'HFE', 'KFE')] for foot in FEET]
        self._joints = np.array([STANDING.get(name[3:], 0.0) * (1 if name[0] == 'F' else -1)
                                 for name in self.joint_names])
        nominal = self._foot_positions(self._joints)
        self.height = -float(np.mean(nominal[:, 2]))
        self._nominal = nominal + np.array((0.0, 0.0, self.height))
        """Each foot under its hip at rest, in a level base frame at height 0 (on the ground)."""
        self.weight = model.mass * -GRAVITY[2]

    def base(self, t: float) -> pin.SE3:
        """World pose of the base at time t."""
        yaw = SPEED / RADIUS * t
        wave = 4.0 * math.pi * t / TROT_PERIOD
        rotation = pin.rpy.rpyToMatrix(ROCK * math.sin(wave), ROCK * math.cos(wave), yaw)
        position = np.array((RADIUS * math.sin(yaw), RADIUS * (1.0 - math.cos(yaw)),
                             self.height + BOB * math.sin(wave)))
        return pin.SE3(rotation, position)

    def _base_motion(self, t: float) -> tuple:
        """(pose, world linear velocity, body angular velocity, world acceleration) at t."""
        h = DIFFERENCE_STEP
        before, now, after = self.base(t - h), self.base(t), self.base(t + h)
        velocity = (after.translation - before.translation) / (2 * h)
        acceleration = (after.translation - 2 * now.translation + before.translation) / (h * h)
        angular = pin.log3(before.rotation.T.dot(after.rotation)) / (2 * h)
        return now, velocity, angular, acceleration

    def _foot_target(self, foot: int, t: float) -> tuple:
        """World position and velocity of a foot at t, and whether it stands."""
        phase = (t / TROT_PERIOD - PHASE[FEET[foot]]) % 1.0
        cycle = math.floor(t / TROT_PERIOD - PHASE[FEET[foot]])
        if phase < 0.5:
            return self._stance_spot(foot, cycle), np.zeros(3), True
        start, end = self._stance_spot(foot, cycle), self._stance_spot(foot, cycle + 1)
        s = (phase - 0.5) * 2.0
        blend, rate = _minimum_jerk(s)
        rate /= TROT_PERIOD / 2.0
        lift = LIFT * math.sin(math.pi * s) ** 2
        lift_rate = LIFT * math.pi * math.sin(2 * math.pi * s) / (TROT_PERIOD / 2.0)
        position = start + blend * (end - start) + np.array((0.0, 0.0, lift))
        velocity = rate * (end - start) + np.array((0.0, 0.0, lift_rate))
        return position, velocity, False

    def _stance_spot(self, foot: int, cycle: int) -> np.ndarray:
        """Where a foot stands in a cycle: under its hip when the base is at mid-stance."""
        middle = (cycle + PHASE[FEET[foot]] + 0.25) * TROT_PERIOD
        base = self.base(middle)
        level = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, SPEED / RADIUS * middle),
                        base.translation * np.array((1.0, 1.0, 0.0)))
        return level.act(self._nominal[foot])

    def sample(self, t: float) -> TrotSample:
        """Return the trot's state at time t [s]."""
        base, velocity, angular, acceleration = self._base_motion(t)
        rotation = base.rotation
        targets = [self._foot_target(i, t) for i in range(len(FEET))]
        wanted = np.array([rotation.T.dot(p - base.translation) for p, _, _ in targets])
        joints = self._solve(wanted)
        jacobians = self._leg_jacobians(joints)
        joint_velocities = np.zeros(len(joints))
        for i, (_, foot_velocity, _) in enumerate(targets):
            relative = rotation.T.dot(foot_velocity - velocity) - np.cross(angular, wanted[i])
            joint_velocities[self._legs[i]] = np.linalg.solve(jacobians[i], relative)
        twist = np.concatenate((rotation.T.dot(velocity), angular))
        feet = tuple(rotation.dot(self._data.oMf[frame].rotation) for frame in self._feet)
        return TrotSample(joints, joint_velocities, pin.SE3ToXYZQUAT(base), twist,
                          tuple(standing for _, _, standing in targets), angular,
                          rotation.T.dot(acceleration - GRAVITY), feet)

    def _q(self, joints: np.ndarray) -> np.ndarray:
        self._state.set_joints(self.joint_names, joints)
        q = self._state.q.copy()
        q[:7] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        return q

    def _foot_positions(self, joints: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(self.model.pin_model, self._data, self._q(joints))
        return np.array([self._data.oMf[frame].translation for frame in self._feet])

    def _leg_jacobians(self, joints: np.ndarray) -> list:
        """Each leg's 3 x 3 Jacobian of its foot position (base frame) in its joints."""
        model, data = self.model.pin_model, self._data
        pin.computeJointJacobians(model, data, self._q(joints))
        pin.updateFramePlacements(model, data)
        return [pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
                [:3, 6:][:, leg] for frame, leg in zip(self._feet, self._legs)]

    def _solve(self, wanted: np.ndarray) -> np.ndarray:
        """Joints that put each foot at `wanted` (base frame), from the last solution."""
        joints = self._joints
        for _ in range(30):
            error = wanted - self._foot_positions(joints)
            if np.abs(error).max() < 1e-12:
                break
            step = np.zeros(len(joints))
            for jacobian, leg, e in zip(self._leg_jacobians(joints), self._legs, error):
                step[leg] = np.linalg.solve(jacobian, e)
            joints = joints + step
        self._joints = joints
        return joints
