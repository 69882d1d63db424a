# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The floating base estimated from the IMU and the stance legs (base_source: imu).

Each IMU sample propagates the contact-aided invariant EKF; each joint state corrects it with
the stance contacts' positions, which the legs' forward kinematics give in the IMU frame, and
writes the estimate into the held state as odometry would. The filter's body is the IMU frame
(any frame fixed to the root link); the outputs are the base frame's.
"""

from collections import deque
import math
from typing import Callable, Optional

import numpy as np
import pinocchio as pin

from wbk_ros.core import FrameError, NonFiniteError, RobotModel, RobotState
from wbk_ros.core.contacts import IN_CONTACT
from wbk_ros.core.errors import UnusableFrameError
from wbk_ros.core.kinematics import WholeBodyKinematics
from wbk_ros.estimation.frame_odometry import (
    ODOMETRY_VALUES,
    odometry_values,
    placement_values,
)
from wbk_ros.estimation.invariant_ekf import ContactInvariantEKF
from wbk_ros.estimation.noise import FilterNoise, ImuNoise
from wbk_ros.estimation.so3 import gravity_aligned
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.wire.imu import ImuMessage

IDENTITY_POSE = np.array((0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0))
MAX_QUEUED = 64
"""IMU samples kept ahead of the joint states; beyond, the filter runs on to the newest."""
COVARIANCE_EVERY = 10
"""Updates between two computations of the contacts' kinematic covariances."""


def filter_noise(config: Config) -> FilterNoise:
    """Return the filter's noise model from the parameters."""
    return FilterNoise(imu=ImuNoise(config.imu_gyro_noise, config.imu_accel_noise,
                                    config.imu_gyro_bias_walk, config.imu_accel_bias_walk))


class ImuBase:
    """
    The base filter of one model and configuration: IMU samples in, the base into the state.

    Restarts (every contact and the biases forgotten, the base unknown until the next joint
    state) where time runs back, the IMU falls silent longer than `odom_timeout`, or the
    estimate stops being finite; `restarts` counts them and `restart_reason` says the last.
    """

    def __init__(self, model: RobotModel, config: Config, log_warning: Callable[[str], None]):
        self.model = model
        self.filter = ContactInvariantEKF(filter_noise(config))
        self.kinematics = WholeBodyKinematics(model, (model.root_link,), config.contact_frames)
        """Contact positions and Jacobians in the root frame: its base stays at the identity."""
        self.contact_frames = tuple(config.contact_frames)
        self.use_orientation = config.use_imu_orientation
        self.position_variance = config.joint_position_noise ** 2
        self.kinematics_variance = self.filter.noise.kinematics ** 2
        self.timeout_ns = int(config.odom_timeout * 1e9)
        self.gyro_density = config.imu_gyro_noise
        self.warn = log_warning
        self._q = model.neutral()
        self._q[:7] = IDENTITY_POSE
        self._imu_M_root = (np.eye(3), np.zeros(3))
        """(rotation, translation) of the root frame in the IMU frame."""
        self._kinematics_noise = self.kinematics_variance * np.eye(3)
        self._covariances = np.zeros((len(self.contact_frames), 3, 3))
        self._all_contacts = tuple(range(len(self.contact_frames)))
        self._until_covariances = 0
        self._base_frame: Optional[str] = None
        self._placements: tuple = ()
        """Placements (placement_values) of the root and of `_base_frame` on the IMU; the same
        object twice where the base frame is the root."""
        self._root_values = np.zeros(ODOMETRY_VALUES)
        self._stances: dict = {}
        """Stance bytes -> (standing contacts, their rows or None for all)."""
        self.imu_frame: Optional[str] = None
        self._root_M_imu = pin.SE3.Identity()
        self.sample: Optional[tuple] = None
        """(gyro, specific force, orientation) of the last IMU sample, in the IMU frame."""
        self.period_s = 0.0
        """Seconds between the held IMU sample and the one before it."""
        self.time_ns: Optional[int] = None
        """The filter's time: the last IMU or joint stamp it was propagated to."""
        self.imu_stamp_ns: Optional[int] = None
        """Stamp of the newest IMU sample."""
        self._queue: deque = deque()
        self._held_ns: Optional[int] = None
        """Stamp of the held sample."""
        """(stamp, sample) of IMU samples after the filter's time, oldest first."""
        self.started = False
        self.restarts = 0
        self.restart_reason = ''
        self.last: Optional[np.ndarray] = None
        """The base frame's odometry of the last update: nav_msgs/Odometry's 85 numbers."""
        self._values = np.zeros(ODOMETRY_VALUES)

    def take_imu(self, msg: ImuMessage, stamp_ns: int, base_frame: str) -> None:
        """Propagate to the sample's stamp with the sample before; hold this one (StateError)."""
        values = msg.angular_velocity + msg.linear_acceleration
        if not math.isfinite(sum(values)):
            raise NonFiniteError('IMU angular velocity or linear acceleration is not finite')
        orientation = None
        if self.use_orientation:
            orientation = np.array(msg.orientation)
            norm = float(np.linalg.norm(orientation))
            if not (math.isfinite(norm) and abs(norm - 1.0) < 1e-3):
                raise NonFiniteError(f'IMU orientation is not a unit quaternion (norm {norm:g})')
        self._use_frame(msg.frame_id or base_frame)
        last = self.imu_stamp_ns
        if last is not None and abs(stamp_ns - last) > self.timeout_ns:
            self.restart(f'the IMU stamp jumped by {(stamp_ns - last) * 1e-9:+.3f} s')
            last = None
        sample = np.array(values)
        held = (sample[:3], sample[3:], orientation)
        self.imu_stamp_ns = stamp_ns if last is None else max(stamp_ns, last)
        if self.time_ns is None or stamp_ns <= self.time_ns:
            self._hold(stamp_ns, held)
            self.time_ns = stamp_ns if self.time_ns is None else self.time_ns
            return
        self._queue.append((stamp_ns, held))
        if len(self._queue) > MAX_QUEUED:
            self._advance(self._queue[-1][0])

    def _use_frame(self, frame: str) -> None:
        if frame == self.imu_frame:
            return
        try:
            self._root_M_imu = self.model.root_from_frame(frame, 'IMU frame')
        except FrameError as error:
            raise UnusableFrameError(str(error)) from None
        imu_M_root = self._root_M_imu.inverse()
        self._imu_M_root = (imu_M_root.rotation.copy(), imu_M_root.translation.copy())
        if self.imu_frame is not None:
            self.restart(f'the IMU frame changed to "{frame}"')
        self.imu_frame = frame
        self._base_frame = None

    def _hold(self, stamp_ns: int, sample: tuple) -> None:
        """Hold a sample from its stamp on; its period is the time since the one before."""
        if self._held_ns is not None and stamp_ns > self._held_ns:
            self.period_s = (stamp_ns - self._held_ns) * 1e-9
        self._held_ns, self.sample = stamp_ns, sample

    def _advance(self, stamp_ns: int) -> None:
        """
        Propagate the filter to `stamp_ns` through the queued samples up to it, in stamp order.

        Each sample is held from its stamp to the next one's (or to `stamp_ns`): samples that
        came before a joint state of an earlier stamp wait for it, so the legs correct the
        filter at their own instant whatever order the inputs arrived in.
        """
        queue, ekf = self._queue, self.filter
        while queue and queue[0][0] <= stamp_ns:
            stamp, held = queue.popleft()
            if self.started and stamp > self.time_ns:
                ekf.propagate(self.sample[0], self.sample[1], (stamp - self.time_ns) * 1e-9)
                self.time_ns = stamp
            self._hold(stamp, held)
        if self.started and stamp_ns > self.time_ns:
            ekf.propagate(self.sample[0], self.sample[1], (stamp_ns - self.time_ns) * 1e-9)
        self.time_ns = max(self.time_ns, stamp_ns)

    def update(self, state: RobotState, stamp_ns: int, stance: np.ndarray) -> bool:
        """
        Correct with the stance legs at a joint state; write the base into `state`.

        Returns whether the base is known (an IMU sample came and the joints are complete).
        """
        if self.sample is None or not state.joints_complete:
            return False
        if stamp_ns - self.imu_stamp_ns > self.timeout_ns:
            self.restart(f'no IMU sample for {(stamp_ns - self.imu_stamp_ns) * 1e-9:.3f} s')
            return False
        if self.time_ns is not None:
            self._advance(stamp_ns)
        positions, covariances = self._measurements(state)
        standing, rows = self._standing(stance)
        if not self.started:
            self._start(positions, rows)
        if rows is None:
            self.filter.set_stance(standing, positions, covariances)
        else:
            self.filter.set_stance(standing, positions[rows], covariances[rows])
        ekf = self.filter
        if not math.isfinite(float(ekf.state.sum()) + float(ekf.covariance.trace())):
            self.restart('the estimate was not finite')
            return False
        self._write_base(state)
        return True

    def _standing(self, stance: np.ndarray) -> tuple:
        """Return (the standing contacts, their rows; None for all) of a stance, kept by value."""
        key = stance.tobytes()
        known = self._stances.get(key)
        if known is None:
            rows = np.flatnonzero(stance == IN_CONTACT)
            known = self._stances[key] = (tuple(rows.tolist()),
                                          None if len(rows) == len(stance) else rows)
        return known

    def _measurements(self, state: RobotState) -> tuple:
        """
        Return the contacts' positions [m] in the IMU frame and their covariances [m^2].

        A covariance is the joints' position noise through the contact's Jacobian, beside the
        model's own error; the Jacobians change slowly with the joints, so they are taken
        afresh every COVARIANCE_EVERY updates only (a pass over every joint's Jacobian costs
        several forward passes).
        """
        q = self._q
        q[7:] = state.q[7:]
        k = self.kinematics.update(q)
        rotation, offset = self._imu_M_root
        positions = k.contact_positions().dot(rotation.T) + offset
        if self._until_covariances <= 0:
            moved = rotation.dot(np.stack([jacobian[:3, 6:] for jacobian in
                                           self.kinematics.aligned_contact_jacobians()]))
            moved = moved.transpose(1, 0, 2)
            self._covariances = (self.position_variance * np.matmul(moved, moved.transpose(
                0, 2, 1)) + self._kinematics_noise)
            self._until_covariances = COVARIANCE_EVERY
        self._until_covariances -= 1
        return positions, self._covariances

    def _start(self, positions: np.ndarray, standing: Optional[np.ndarray]) -> None:
        """Start at the first joint state: the root above the origin, the stance on z = 0."""
        gyro, accel, orientation = self.sample
        if orientation is not None:
            rotation = pin.Quaternion(orientation[3], *orientation[:3]).matrix()
        else:
            rotation = gravity_aligned(accel)
        feet = positions if standing is None or not len(standing) else positions[standing]
        below = -float(np.mean(feet.dot(rotation.T)[:, 2])) if len(feet) else 0.0
        root_offset = rotation.dot(self._imu_M_root[1])
        position = np.array((-root_offset[0], -root_offset[1], below))
        self.filter.start(rotation, position, yaw_known=orientation is not None)
        self.started = True

    def _write_base(self, state: RobotState) -> None:
        """Write the root's pose and twist into the state; keep the base frame's odometry."""
        gyro = self.sample[0]
        variance = self.gyro_density ** 2 / self.period_s if self.period_s > 0 else 0.0
        if state.base_frame != self._base_frame:
            imu_M_root = self._root_M_imu.inverse()
            root_M_base = self.model.root_from_frame(state.base_frame)
            root = placement_values(imu_M_root)
            self._placements = (root, root if root_M_base.isIdentity()
                                else placement_values(imu_M_root * root_M_base))
            self._base_frame = state.base_frame
        root, base = self._placements
        values = odometry_values(self.filter, gyro, base, variance, self._values)
        self.last = values
        if base is not root:
            values = odometry_values(self.filter, gyro, root, variance, self._root_values)
        state.set_root(values[:7], values[43:49], values[49:].reshape(6, 6).copy())

    def restart(self, reason: str) -> None:
        """Forget the estimate: the filter starts again at the next joint state."""
        self.started = False
        self.sample = None
        self.time_ns = self.imu_stamp_ns = self._held_ns = None
        self._queue.clear()
        self.restarts += 1
        self.restart_reason = reason
        self.last = None
        self.warn(f'base filter restarted: {reason}')
