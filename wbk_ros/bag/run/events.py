# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What a wbk_bag run learns from the processor's events: damage, updates, the report's rows."""

from collections import Counter
from typing import Optional

from wbk_ros.bag.report import run_report as report
from wbk_ros.core import RobotModel
from wbk_ros.pipeline.estimate.result import UpdateResult
from wbk_ros.pipeline.ingest.events import ProcessorListener


class RunEvents(ProcessorListener):
    """What a run learns from the processor's events: damage, updates, the report's rows."""

    def __init__(self, tally: Optional[report.RunTally], rows: int):
        self.tally = tally
        self.rows = rows
        self.updates = 0
        self.joint_states = 0
        """Joint states read from the bag (the run counts them as it hands them over)."""
        self.refused: Counter = Counter()
        """Inputs refused, by reason."""
        self.damaged = False
        """A message was refused as malformed: in a bag that is damage (rmw wrote whole CDR)."""
        self.has_mass = True
        """The model in use has mass: its CoM is a number."""
        self.write_failure: Optional[OSError] = None
        """Why the CSV could not be written (a full disk); its rows stop there."""

    def on_model(self, model: RobotModel) -> None:
        """Note whether the new model has a CoM."""
        self.has_mass = model.mass > 0

    def on_update(self, result: UpdateResult) -> None:
        """Count the update; keep its numbers for the report when it had velocities."""
        self.updates += 1
        k = result.kinematics
        if self.tally is not None and k.has_velocity and self.write_failure is None:
            com, com_velocity = (k.com(), k.com_velocity()) if self.has_mass else (None, None)
            try:
                self.tally.add(result.received_ns, k.contact_residual().reshape(-1, self.rows),
                               com, com_velocity, result.contact_states)
            except OSError as error:
                self.write_failure = error

    def on_rejection(self, reason: str, text: str) -> None:
        """Count the refusal; a malformed message is damage."""
        self.refused[reason] += 1
        if reason == 'malformed':
            self.damaged = True

    def summary(self) -> str:
        """Return the run's last line: updates written of joint states read, refusals."""
        refused = ', '.join(f'{reason} {count}' for reason, count in self.refused.most_common())
        return (f'{self.updates} updates written of {self.joint_states} joint states read'
                + (f'; refused: {refused}' if refused else ''))
