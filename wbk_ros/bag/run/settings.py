# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A run's settings: one frozen value built once from the command line."""

from dataclasses import dataclass
from pathlib import Path
from typing import Optional


@dataclass(frozen=True)
class RunSettings:
    """What `wbk_bag` was asked to do; a batch derives each bag's with dataclasses.replace."""

    inputs: tuple
    """Every INPUT given (one bag, several, or folders of bags)."""
    output: Path
    params_file: tuple = ()
    assignments: tuple = ()
    """`-p NAME:=VALUE` assignments, in order."""
    urdf: Optional[Path] = None
    joint_states: Optional[str] = None
    odom: Optional[str] = None
    imu: Optional[str] = None
    wrench_prefix: Optional[str] = None
    """Where the contact wrenches are: PREFIX/<token>/wrench (default <ns>/contacts)."""
    namespace: str = ''
    storage: str = 'mcap'
    tf: float = 30.0
    """/tf and /tf_static rate [Hz] of log time; 0 = off."""
    copy_all: bool = False
    no_copy_inputs: bool = False
    overwrite: bool = False
    report: Optional[Path] = None
    csv: Optional[Path] = None
    jobs: int = 1
    ray: Optional[str] = None
    """A batch on Ray: the cluster's address, '' a local instance; None = not on Ray."""
    resume: bool = False
    quiet: bool = False
    batch: bool = False
    tally: bool = False
    """Keep the run's tallies (a batch's summary row) even without --report or --csv."""

    @property
    def bag(self) -> Path:
        """Return the bag of a single run."""
        return self.inputs[0]
