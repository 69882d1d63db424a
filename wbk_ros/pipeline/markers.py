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

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
import numpy as np
from rclpy.serialization import serialize_message
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from wbk_ros.core import Kinematics
from wbk_ros.core.contacts import IN_CONTACT
from wbk_ros.core.support import signed_distance, support_polygon
from wbk_ros.pipeline import outputs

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


@dataclass(frozen=True)
class Scene:
    """What one update's markers show."""

    com: np.ndarray
    contact_positions: np.ndarray
    """(n, 3) world positions of the contact frames."""
    contact_velocities: Optional[np.ndarray]
    """(n, 3) world linear velocities; None without velocities."""
    states: Sequence[int]
    slipping: Sequence[bool]
    task_placements: Sequence[tuple]
    """(rotation 3 x 3, translation 3) of each task frame in the world."""


def marker_array(scene: Scene, frame_id: str, stamp: tuple, delete_all_first: bool
                 ) -> MarkerArray:
    """Build the MarkerArray of a scene, stamped (sec, nanosec) in `frame_id`."""
    header_stamp = Time(sec=stamp[0], nanosec=stamp[1])
    markers = []
    if delete_all_first:
        markers.append(Marker(action=Marker.DELETEALL))
    support = support_of(scene.contact_positions, scene.states)

    def marker(namespace: str, marker_id: int, kind: int, color: ColorRGBA, scale: tuple
               ) -> Marker:
        m = Marker(ns=namespace, id=marker_id, type=kind, action=Marker.ADD, color=color)
        m.header.frame_id, m.header.stamp = frame_id, header_stamp
        m.pose.orientation.w = 1.0
        m.scale.x, m.scale.y, m.scale.z = scale
        markers.append(m)
        return m

    com = scene.com
    marker('com', 0, Marker.SPHERE, COM_COLOR, (0.06, 0.06, 0.06)).pose.position = _point(com)
    projection = marker('com_projection', 0, Marker.CYLINDER, COM_COLOR, (0.05, 0.05, 0.004))
    projection.pose.position = _point((com[0], com[1], support.ground_z))
    polygon = marker('support_polygon', 0, Marker.LINE_STRIP, POLYGON_COLOR, (0.01, 0.0, 0.0))
    if len(support.polygon):
        corners = [_point((x, y, support.ground_z)) for x, y in support.polygon]
        polygon.points = corners + corners[:1]
    else:
        polygon.action = Marker.DELETE
    for i, position in enumerate(scene.contact_positions):
        arrow = marker('contact_velocity', i, Marker.ARROW, _contact_color(
            scene.states[i], scene.slipping[i]), (0.012, 0.025, 0.03))
        velocity = (np.zeros(3) if scene.contact_velocities is None
                    else scene.contact_velocities[i])
        arrow.points = [_point(position), _point(position + ARROW_SECONDS * velocity)]
    for i, (rotation, translation) in enumerate(scene.task_placements):
        for axis in range(3):
            line = marker('task_axes', 3 * i + axis, Marker.ARROW, AXIS_COLORS[axis],
                          (0.008, 0.016, 0.02))
            line.points = [_point(translation),
                           _point(translation + AXIS_LENGTH * rotation[:, axis])]
    return MarkerArray(markers=markers)


def _contact_color(state: int, slipping: bool) -> ColorRGBA:
    if state != IN_CONTACT:
        return GREY
    return RED if slipping else GREEN


def _point(xyz) -> Point:
    return Point(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


class MarkerOutput:
    """Sends the markers of an update at most `rate` times a second, in receipt time."""

    def __init__(self, sink, rate: float, contacts):
        self._send = sink.add(outputs.MARKERS)
        self._period_ns = int(round(1e9 / rate))
        self._contacts = contacts
        self._last_ns: Optional[int] = None
        self._first = True
        """A new set-up (model or frame sets): its first array starts with DELETEALL."""

    def due(self, receipt_ns: int) -> bool:
        """Tell whether an update received at `receipt_ns` sends markers (time back: yes)."""
        last = self._last_ns
        return last is None or receipt_ns - last >= self._period_ns or receipt_ns < last

    def send(self, k: Kinematics, stamp: tuple, world_frame: str, receipt_ns: int) -> None:
        """Build, serialize and send the markers of `k`."""
        contacts = self._contacts
        scene = Scene(k.com(), k.contact_positions(),
                      k.contact_world_velocities() if k.has_velocity else None,
                      contacts.states.tolist(), contacts.slipping, k.task_placements())
        self._send(serialize_message(marker_array(scene, world_frame, stamp, self._first)))
        self._first = False
        self._last_ns = receipt_ns
