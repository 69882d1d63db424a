# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
RViz markers of one update, and the support polygon they and the report share.

The centre of mass and its ground projection, the support polygon, an arrow per contact along
its velocity, and an axis triad per task frame.

Namespaces and ids are stable (an id per contact and per task axis, in parameter order), so each
array replaces the last one's markers in place; a DELETEALL leads the first array after the
model or the frame sets change.
"""

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker

from wbk_ros.core import WholeBodyKinematics
from wbk_ros.core.contacts import IN_CONTACT
from wbk_ros.core.support_polygon import signed_distance, support_polygon
from wbk_ros.pipeline.encode import outputs
from wbk_ros.pipeline.encode.rate_cap import RateCap
from wbk_ros.pipeline.estimate.result import UpdateResult
from wbk_ros.wire.marker_template import MarkerArrayTemplate, MarkerSpec

ARROW_SECONDS = 0.25
"""An arrow is as long as its contact moves in this time [s]."""
AXIS_LENGTH = 0.1
"""Length of each task-frame axis [m]."""
GREEN = ColorRGBA(r=0.1, g=0.8, b=0.2, a=1.0)
"""In contact and slower than slip_threshold."""
RED = ColorRGBA(r=0.9, g=0.1, b=0.1, a=1.0)
"""In contact and slipping."""
GREY = ColorRGBA(r=0.55, g=0.55, b=0.55, a=1.0)
"""Not in contact, or unknown."""
AXIS_COLORS = (ColorRGBA(r=1.0, a=1.0), ColorRGBA(g=1.0, a=1.0), ColorRGBA(b=1.0, a=1.0))
COM_COLOR = ColorRGBA(r=1.0, g=0.75, b=0.0, a=1.0)
POLYGON_COLOR = ColorRGBA(r=0.2, g=0.4, b=1.0, a=1.0)


@dataclass(frozen=True)
class Support:
    """The stance contacts' support polygon on the plane of the lowest of them."""

    polygon: np.ndarray
    """(m, 2) corners, counter-clockwise; empty while no contact stands."""
    ground_z: float
    """Height [m] of the lowest stance contact, the plane the polygon lies in."""

    def margin(self, com: Sequence[float]) -> Optional[float]:
        """Return the CoM's signed distance [m] to the polygon's edge (positive inside)."""
        return signed_distance(com, self.polygon) if len(self.polygon) else None


def support_of(positions: np.ndarray, states: Sequence[int]) -> Support:
    """Return the support of the contacts in contact, from their world positions (n, 3)."""
    stance = positions[[state == IN_CONTACT for state in states]] if len(positions) else positions
    if not len(stance):
        return Support(np.zeros((0, 2)), 0.0)
    return Support(support_polygon(stance[:, :2]), float(stance[:, 2].min()))


class MarkerOutput:
    """
    Sends the markers of an update at most `rate` times a second, in receipt time.

    The array is a CDR template per world frame (wire.marker_template): a send writes numbers
    into it, and the first send of a set-up sends a copy that starts with DELETEALL.
    """

    def __init__(self, sink, rate: float, kinematics: WholeBodyKinematics, with_com: bool = True):
        self._send = sink.add(outputs.MARKERS)
        self._with_com = with_com
        """The model has mass: without, the CoM and its projection are deleted, not drawn."""
        self._cap = RateCap(rate)
        count, tasks = len(kinematics.contact_frames), len(kinematics.task_frames)
        self._specs = [
            MarkerSpec('com', 0, Marker.SPHERE, (0.06, 0.06, 0.06), COM_COLOR),
            MarkerSpec('com_projection', 0, Marker.CYLINDER, (0.05, 0.05, 0.004), COM_COLOR),
            MarkerSpec('support_polygon', 0, Marker.LINE_STRIP, (0.01, 0.0, 0.0),
                       POLYGON_COLOR, count + 1),
            *(MarkerSpec('contact_velocity', i, Marker.ARROW, (0.012, 0.025, 0.03), GREY, 2)
              for i in range(count)),
            *(MarkerSpec('task_axes', 3 * i + axis, Marker.ARROW, (0.008, 0.016, 0.02),
                         AXIS_COLORS[axis], 2) for i in range(tasks) for axis in range(3))]
        self._templates: dict = {}
        self._first = True
        """A new set-up (model or frame sets): its first array starts with DELETEALL."""

    def due(self, receipt_ns: int) -> bool:
        """Tell whether an update received at `receipt_ns` sends markers (time back: yes)."""
        return self._cap.due(receipt_ns)

    def send(self, result: UpdateResult, world_frame: str) -> None:
        """Write the markers of an update into the template and send it."""
        template = self._template(world_frame, self._first)
        self._fill(template.slots, result)
        template.stamp(*result.stamp)
        self._send(template.buffer)
        self._first = False
        self._cap.took(result.received_ns)

    def _template(self, world_frame: str, delete_all_first: bool) -> MarkerArrayTemplate:
        key = (world_frame, delete_all_first)
        template = self._templates.get(key)
        if template is None:
            template = self._templates[key] = MarkerArrayTemplate(
                world_frame, self._specs, delete_all_first)
        return template

    def _fill(self, slots: list, result: UpdateResult) -> None:
        k, states, slipping = result.kinematics, result.contact_states, result.slipping
        positions = k.contact_positions()
        polygon = slots[2]
        support = support_of(positions, states)
        corners = len(support.polygon)
        if self._with_com:
            com = k.com()
            slots[0].position[:] = com
            slots[1].position[:] = (com[0], com[1], support.ground_z)
        else:
            slots[0].set_action(Marker.DELETE)
        slots[1].set_action(Marker.ADD if corners and self._with_com else Marker.DELETE)
        polygon.set_action(Marker.ADD if corners else Marker.DELETE)
        if corners:
            polygon.points[:corners, :2] = support.polygon
            polygon.points[corners:, :2] = support.polygon[0]
            polygon.points[:, 2] = support.ground_z
        velocities = k.contact_world_velocities() if k.has_velocity else None
        for i, arrow in enumerate(slots[3:3 + len(positions)]):
            arrow.points[0] = positions[i]
            arrow.points[1] = positions[i] if velocities is None else (
                positions[i] + ARROW_SECONDS * velocities[i])
            arrow.color[:] = _rgba(_contact_color(states[i], slipping[i]))
        axes = slots[3 + len(positions):]
        for i, (rotation, translation) in enumerate(k.task_placements()):
            for axis in range(3):
                points = axes[3 * i + axis].points
                points[0] = translation
                points[1] = translation + AXIS_LENGTH * rotation[:, axis]


def _contact_color(state: int, slipping: bool) -> ColorRGBA:
    if state != IN_CONTACT:
        return GREY
    return RED if slipping else GREEN


def _rgba(color: ColorRGBA) -> tuple:
    return color.r, color.g, color.b, color.a
