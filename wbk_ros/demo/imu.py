# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A MEMS IMU riding the demo's base: rate and specific force of its consistent motion, made real.

The truth is the IMU frame's motion as the gait moves it: its angular velocity, and its specific
force `f = R^T (a - g)` with `a` the frame origin's world acceleration (a central difference of
its world velocity, 0.1 ms either side). Each axis then gets a bias (a turn-on value, then a
random walk) and white noise, of the densities a datasheet gives (ImuNoise).
"""

from typing import Callable, NamedTuple, Optional

import numpy as np
import pinocchio as pin

from wbk_ros.demo.gait import SteppingGait
from wbk_ros.estimation.noise import ImuNoise, MEMS_IMU

IMU_FRAME = 'imu_link'
GRAVITY = np.array((0.0, 0.0, -9.81))
DIFFERENCE_STEP = 1e-4
"""Seconds either side of a sample for the acceleration's central difference."""
TURN_ON_GYRO_BIAS = 0.005
"""Standard deviation [rad/s] of each gyro axis's bias at power-on (0.3 deg/s)."""
TURN_ON_ACCEL_BIAS = 0.05
"""Standard deviation [m/s^2] of each accelerometer axis's bias at power-on (5 mg)."""


class ImuSample(NamedTuple):
    """What the IMU measured at one instant, in its frame, beside the truth."""

    angular_velocity: np.ndarray
    linear_acceleration: np.ndarray
    true_angular_velocity: np.ndarray
    true_specific_force: np.ndarray


class GaitImuTruth:
    """What an ideal IMU on the demo's imu_link reads as the stepping gait moves it."""

    def __init__(self, gait: SteppingGait):
        self.gait = gait
        self._base_M_imu = gait.model.root_from_frame(IMU_FRAME)

    def _world_motion(self, t: float) -> tuple:
        """World rotation of the IMU, its world angular and linear velocity at time t."""
        sample = self.gait.sample(t)
        world_M_base = pin.XYZQUATToSE3(sample.base_pose)
        rotation = world_M_base.rotation
        angular = rotation.dot(sample.base_twist[3:])
        lever = rotation.dot(self._base_M_imu.translation)
        linear = rotation.dot(sample.base_twist[:3]) + np.cross(angular, lever)
        return rotation.dot(self._base_M_imu.rotation), angular, linear

    def __call__(self, t: float) -> tuple:
        """Return the true angular velocity and specific force in the IMU frame at time t."""
        rotation, angular, _ = self._world_motion(t)
        before = self._world_motion(t - DIFFERENCE_STEP)[2]
        after = self._world_motion(t + DIFFERENCE_STEP)[2]
        acceleration = (after - before) / (2 * DIFFERENCE_STEP)
        return rotation.T.dot(angular), rotation.T.dot(acceleration - GRAVITY)


class SimulatedImu:
    """A MEMS IMU: `sample(t)` at increasing times gives noisy, biased measurements."""

    def __init__(self, truth: Callable[[float], tuple], noise: ImuNoise = MEMS_IMU,
                 seed: int = 0, ideal: bool = False):
        """`truth(t)` gives the ideal (angular velocity, specific force) in the IMU frame."""
        self.truth = truth
        self.noise = noise
        self.ideal = ideal
        """No bias and no noise: the truth alone."""
        self._rng = np.random.default_rng(seed)
        self.gyro_bias = self._rng.normal(scale=TURN_ON_GYRO_BIAS, size=3)
        self.accel_bias = self._rng.normal(scale=TURN_ON_ACCEL_BIAS, size=3)
        self._last_t: Optional[float] = None

    def sample(self, t: float) -> ImuSample:
        """Measure at time t [s] (after the last sample's)."""
        gyro, force = self.truth(t)
        if self.ideal:
            return ImuSample(gyro, force, gyro, force)
        dt = 0.0 if self._last_t is None else t - self._last_t
        self._last_t = t
        noise, rng = self.noise, self._rng
        if dt > 0:
            self.gyro_bias = self.gyro_bias + rng.normal(
                scale=noise.gyro_bias_walk * np.sqrt(dt), size=3)
            self.accel_bias = self.accel_bias + rng.normal(
                scale=noise.accel_bias_walk * np.sqrt(dt), size=3)
        spread = 1.0 / np.sqrt(dt) if dt > 0 else 0.0
        return ImuSample(gyro + self.gyro_bias + rng.normal(scale=noise.gyro * spread, size=3),
                         force + self.accel_bias + rng.normal(scale=noise.accel * spread,
                                                              size=3),
                         gyro, force)
