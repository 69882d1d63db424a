# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The processor's state as diagnostics and reports read it: plain values, taken at once."""

from dataclasses import dataclass
from typing import Optional

from wbk_ros.core import RobotModel
from wbk_ros.pipeline.config.parameters import Config
from wbk_ros.pipeline.health.counters import DurationStats, InputHealth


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
    last_update_ns: Optional[int]
    """Receipt time of the last update's joint state (steady clock; log time in wbk_bag)."""
    contacts: Optional[ContactsSnapshot]
    """None without a configured model or without contact frames."""
