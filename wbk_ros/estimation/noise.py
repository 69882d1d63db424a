# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The filter's noise model: the IMU's densities and random walks, the contacts' and joints'."""

from typing import NamedTuple


class ImuNoise(NamedTuple):
    """
    White noise densities and bias random walks of a 3-axis IMU, as datasheets give them.

    Densities are continuous-time: a sample at rate f has standard deviation density * sqrt(f).
    """

    gyro: float = 3e-4
    """Angular rate noise density [rad/s/sqrt(Hz)] (0.017 deg/s/sqrt(Hz))."""
    accel: float = 2e-3
    """Specific force noise density [m/s^2/sqrt(Hz)] (200 ug/sqrt(Hz))."""
    gyro_bias_walk: float = 2e-5
    """Gyro bias random walk [rad/s^2/sqrt(Hz)]."""
    accel_bias_walk: float = 3e-4
    """Accelerometer bias random walk [m/s^3/sqrt(Hz)]."""


MEMS_IMU = ImuNoise()
"""A typical MEMS IMU of a legged robot (BMI088, ICM-42688 class)."""


class FilterNoise(NamedTuple):
    """Everything the filter is told about its inputs' noise."""

    imu: ImuNoise = MEMS_IMU
    contact_walk: float = 0.01
    """Stance contact drift density [m/s/sqrt(Hz)]: feet that roll, sink or creep."""
    kinematics: float = 0.003
    """Contact position error [m] of the forward kinematics beyond the joints' (the model)."""
    initial_tilt: float = 0.2
    """Standard deviation [rad] of roll and pitch at the start: the accelerometer of a robot
    already walking reads its sway too (10 degrees and more)."""
    initial_velocity: float = 0.1
    """Standard deviation [m/s] of each base velocity component at the start."""
    initial_gyro_bias: float = 0.01
    """Standard deviation [rad/s] of each gyro bias at the start."""
    initial_accel_bias: float = 0.1
    """Standard deviation [m/s^2] of each accelerometer bias at the start."""
