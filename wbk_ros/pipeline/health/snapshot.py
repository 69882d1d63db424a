# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The processor's state as diagnostics and reports read it: plain values, taken at once."""

from dataclasses import dataclass
from typing import Optional

import numpy as np

from wbk_ros.core import RobotModel, StaleKinematicsError
from wbk_ros.core.contacts import UNKNOWN
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.pipeline.encode.markers import support_of
from wbk_ros.pipeline.health.counters import DurationStats, InputHealth

NO_MASS = 'no CoM: the model has no mass'


@dataclass(frozen=True)
class ContactsSnapshot:
    """Stance, forces, slips and residuals of the configured contacts."""

    frames: tuple
    detection: str
    measures_forces: bool
    force_on: float
    """Trigger thresholds [N] in use (derived ones included); NaN under fixed detection."""
    force_off: float
    stale_count: int
    slips: int
    """Slips since start: a contact in contact going above slip_threshold."""
    states: tuple
    """Per contact: 1 in contact, 0 not, 2 unknown."""
    normal_forces: Optional[tuple]
    unknown: tuple
    """(frame, why) of each contact whose state is unknown."""
    residual_norms: Optional[tuple]
    """|J_c v| per contact at the last update; None when it had no velocities."""
    support_margin: 'float | str | None'
    """CoM to support polygon edge [m] at the last update (positive inside); a string where
    there is no polygon; None before any update."""


@dataclass(frozen=True)
class BaseFilterSnapshot:
    """The base filter under base_source imu."""

    imu_frame: Optional[str]
    started: bool
    restarts: int
    restart_reason: str
    stance_contacts: int
    """Contacts the filter holds (standing)."""
    gyro_bias: tuple
    accel_bias: tuple
    position_std: tuple
    """Standard deviation [m] of x, y, z (ROS pose covariance); () before the start."""
    yaw_std: Optional[float]
    """Standard deviation [rad] of the yaw; None before the start."""


@dataclass(frozen=True)
class ProcessorSnapshot:
    """Model, inputs and contacts as the processor holds them."""

    model: Optional[RobotModel]
    model_problem: str
    """Why nothing is published ('' once model and parameters fit)."""
    config: Config
    health: InputHealth
    """The live counters (diagnostics takes the period's rates from them)."""
    compute: DurationStats
    published_links: int
    awaiting: tuple
    """What publishing waits for, one phrase each."""
    joints_without_velocity: tuple
    odometry_age_s: Optional[float]
    """Joint-state stamp minus the paired odometry stamp [s]; None when not paired."""
    joint_states_refused: Optional[str]
    """The reason of the last joint state refused, where no update came after it."""
    odometry_refused: Optional[str]
    """Why the last odometry was refused, where none was taken after it."""
    last_update_ns: Optional[int]
    """Receipt time of the last update's joint state (steady clock; log time in wbk_bag)."""
    contacts: Optional[ContactsSnapshot]
    """None without a configured model or without contact frames."""
    base_filter: Optional[BaseFilterSnapshot] = None
    """None unless base_source is imu."""
    estimated_velocities: tuple = ()
    """Joints whose velocities are estimated from their positions."""


def snapshot_of(processor) -> ProcessorSnapshot:
    """Take an InputProcessor's snapshot now."""
    state, estimator = processor.state, processor.estimator
    return ProcessorSnapshot(
        processor.model, processor.model_problem, processor.config, processor.health,
        processor.compute, len(estimator.kinematics.link_names) if estimator else 0,
        _awaiting(processor), state.joints_without_velocity if state is not None else (),
        processor.odometry_age_s(), _refusing(processor), processor.odometry_refusal,
        processor.last_update_ns,
        _contacts_snapshot(processor), _base_filter_snapshot(processor),
        _estimated_velocities(processor))


def _estimated_velocities(processor) -> tuple:
    velocities, model = processor.velocity_filter, processor.model
    if velocities is None or model is None:
        return ()
    return tuple(name for name, estimated in zip(model.joint_names, velocities.estimated)
                 if estimated)


def _base_filter_snapshot(processor) -> Optional[BaseFilterSnapshot]:
    base = processor.imu_base
    if base is None:
        return None
    ekf, odometry = base.filter, base.last
    position_std, yaw_std = (), None
    if base.started and odometry is not None:
        pose_covariance = odometry[7:43].reshape(6, 6)
        position_std = tuple(np.sqrt(np.maximum(np.diag(pose_covariance)[:3], 0.0)).tolist())
        yaw_std = float(np.sqrt(max(pose_covariance[5, 5], 0.0)))
    return BaseFilterSnapshot(base.imu_frame, base.started, base.restarts, base.restart_reason,
                              len(ekf.contact_ids), tuple(ekf.gyro_bias.tolist()),
                              tuple(ekf.accel_bias.tolist()), position_std, yaw_std)


def _refusing(processor) -> Optional[str]:
    """Return why joint states are refused, where the last one was and no update came since."""
    refusal, last_update_ns = processor.last_joint_refusal, processor.last_update_ns
    if refusal is None or (last_update_ns is not None and refusal[1] < last_update_ns):
        return None
    return refusal[0]


def _awaiting(processor) -> tuple:
    state = processor.state
    if state is None:
        return ('robot_description' if processor.model is None
                else 'parameters that fit the model',)
    awaited = []
    missing = state.missing_joints
    if missing and processor.config.require_all_joints:
        awaited.append(f'joint_states for {len(missing)} joints: {" ".join(missing)}')
    if not state.base_known:
        awaited.append('odom' if processor.imu_base is None else 'imu and a base estimate')
    return tuple(awaited)


def _contacts_snapshot(processor) -> Optional[ContactsSnapshot]:
    estimator, config = processor.estimator, processor.config
    if estimator is None or not config.contact_frames:
        return None
    stance, states = estimator.stance, tuple(estimator.stance.states.tolist())
    norms = margin = None
    result = processor.last_result
    try:
        if result is not None:
            k = result.kinematics
            if k.has_velocity:
                norms = tuple(np.linalg.norm(
                    k.contact_residual().reshape(len(states), -1), axis=1).tolist())
            margin = (support_of(k.contact_positions(), states).margin(k.com()[:2])
                      if processor.model.mass > 0 else NO_MASS)
            if margin is None:
                margin = 'no contact in contact'
    except StaleKinematicsError:
        pass
    forces = stance.normal_forces
    unknown = tuple(
        (frame, stance.unknown_reason(i, processor.state, processor.last_joint_stamp_ns))
        for i, (frame, contact) in enumerate(zip(config.contact_frames, states))
        if contact == UNKNOWN)
    return ContactsSnapshot(
        config.contact_frames, config.contact_detection.value, stance.measures_forces,
        stance.force_on, stance.force_off, stance.stale_count, estimator.contacts.slips,
        states, None if forces is None else tuple(forces.tolist()), unknown, norms, margin)
