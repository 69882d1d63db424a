# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The base estimate's health (base_source imu): the IMU's flow and the filter's state."""

from typing import Optional

from wbk_ros.pipeline.health.snapshot import ProcessorSnapshot

SILENT_PERIODS = 2.0
"""The IMU has stopped when no sample came for this many report periods (and odom_timeout)."""


def imu_silent_s(snapshot: ProcessorSnapshot, period_s: float, now_ns: int) -> Optional[float]:
    """Return for how long IMU samples have stopped [s]; None while they come."""
    meter = snapshot.health.imu
    silent = meter.age_s(now_ns)
    if silent > max(SILENT_PERIODS * period_s, snapshot.config.odom_timeout):
        return silent
    return None


def base_status(snapshot: ProcessorSnapshot, period_s: float, now_ns: int, ok: int,
                warn: int) -> tuple:
    """Return (level, message, values) of the base filter's status."""
    base, health = snapshot.base_filter, snapshot.health
    rate, _ = health.imu.take_rates(period_s)
    values = {'imu rate [Hz]': f'{rate:.1f}', 'imu age [s]': f'{health.imu.age_s(now_ns):.3f}',
              'imu frame': base.imu_frame or '', 'restarts': base.restarts,
              'last restart': base.restart_reason,
              'stance contacts in the filter': base.stance_contacts,
              'gyro bias [rad/s]': ' '.join(f'{x:.5f}' for x in base.gyro_bias),
              'accelerometer bias [m/s^2]': ' '.join(f'{x:.4f}' for x in base.accel_bias)}
    if base.position_std:
        values['position std x y z [m]'] = ' '.join(f'{x:.4f}' for x in base.position_std)
        values['yaw std [deg]'] = f'{base.yaw_std * 57.29577951308232:.2f}'
    silent = imu_silent_s(snapshot, period_s, now_ns)
    if not health.imu.total:
        return warn, 'awaiting imu', values
    if silent is not None:
        return warn, f'no IMU sample for {silent:.3f} s', values
    if not base.started:
        reason = f' (restarted: {base.restart_reason})' if base.restart_reason else ''
        return warn, f'awaiting the first joint state to start from{reason}', values
    return ok, (f'estimated from the IMU and {base.stance_contacts} stance contacts; yaw and '
                'horizontal position drift'), values
