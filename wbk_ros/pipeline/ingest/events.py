# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What the input processor tells whoever listens: one method per kind of event."""

from wbk_ros.core import RobotModel
from wbk_ros.pipeline.estimate.result import UpdateResult


class ProcessorListener:
    """
    Receives the processor's events as they happen, in order; each method does nothing here.

    A listener runs inside the input's call: it must be quick and must not raise (what it
    raises is counted as `internal_error` and logged, as any input fault).
    """

    def on_model(self, model: RobotModel) -> None:
        """Take note: a new robot model is in use (the held state starts anew)."""

    def on_base(self, stamp_ns: int) -> None:
        """Take note: odometry was taken, the held base is that of `stamp_ns`."""

    def on_imu(self, stamp_ns: int) -> None:
        """Take note: an IMU sample was taken into the base filter (base_source imu)."""

    def on_joints(self, stamp_ns: int) -> None:
        """Take note: a joint state was taken into the held state (an update may follow)."""

    def on_update(self, result: UpdateResult) -> None:
        """Take note: an update ran and its outputs were sent."""

    def on_rejection(self, reason: str, text: str) -> None:
        """Take note: an input was refused (`reason`: its diagnostics counter)."""

    def on_time_jump(self, stamp_ns: int) -> None:
        """Take note: a joint-state stream went back to `stamp_ns`; the base was dropped."""
