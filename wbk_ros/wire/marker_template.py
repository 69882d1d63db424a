# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A visualization_msgs/MarkerArray laid out as CDR once, its numbers patched in place per send.

Building a dozen Marker objects and serializing them with rclpy costs more than an update of
the kinematics, on every send. The array's shape is fixed for a set of contacts and task frames
(a line strip keeps room for every contact, its unused points repeating the last), so stamps,
actions, positions, points and colours sit at fixed offsets, found while the bytes are written
and checked once against rclpy's own reading of them.
"""

from dataclasses import dataclass
from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
import numpy as np
from rclpy.serialization import deserialize_message
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from wbk_ros.wire.cdr import CdrWriter, FLOAT64, INT32, LayoutError, STAMP


@dataclass(frozen=True)
class MarkerSpec:
    """One marker of the array: what stays fixed, and how many points it carries."""

    ns: str
    marker_id: int
    kind: int
    scale: tuple
    color: ColorRGBA
    points: int = 0


class MarkerSlots:
    """Writable views of one marker's numbers inside the array's bytes."""

    def __init__(self, buffer: bytearray, offsets: tuple, points: int):
        action_at, position_at, color_at, points_at = offsets
        self._buffer, self._action_at = buffer, action_at
        self.position = np.frombuffer(buffer, '<f8', 3, position_at)
        self.color = np.frombuffer(buffer, '<f4', 4, color_at)
        self.points = np.frombuffer(buffer, '<f8', 3 * points, points_at).reshape(points, 3)

    def set_action(self, action: int) -> None:
        """Set the marker's action (ADD, DELETE)."""
        INT32.pack_into(self._buffer, self._action_at, action)


class MarkerArrayTemplate:
    """The CDR bytes of a MarkerArray of fixed shape, stamped and filled in place."""

    def __init__(self, frame_id: str, specs: Sequence[MarkerSpec], delete_all_first: bool):
        writer, self._stamps = CdrWriter(), []
        writer.uint32(len(specs) + (1 if delete_all_first else 0))
        if delete_all_first:
            self._write(writer, frame_id, MarkerSpec('', 0, Marker.ARROW, (0.0, 0.0, 0.0),
                                                     ColorRGBA()), Marker.DELETEALL)
        offsets = [self._write(writer, frame_id, spec, Marker.ADD) for spec in specs]
        self.buffer = writer.data
        """The array's CDR bytes, patched in place; send them as they are."""
        self.slots = [MarkerSlots(self.buffer, at, spec.points)
                      for at, spec in zip(offsets, specs)]
        """Each spec's marker, in order."""
        self._check(frame_id, specs, delete_all_first)

    def _write(self, writer: CdrWriter, frame_id: str, spec: MarkerSpec, action: int) -> tuple:
        """Append one Marker; return where its action, position, colour and points are."""
        self._stamps.append(writer.stamp(0, 0))
        writer.string(frame_id)
        writer.string(spec.ns)
        writer.int32(spec.marker_id)
        writer.int32(spec.kind)
        action_at = writer.int32(action)
        position_at = writer.values(7)
        FLOAT64.pack_into(writer.data, position_at + 48, 1.0)
        writer.float64s_at(writer.values(3), spec.scale)
        color_at = writer.values(4, 4)
        np.frombuffer(writer.data, '<f4', 4, color_at)[:] = (
            spec.color.r, spec.color.g, spec.color.b, spec.color.a)
        writer.int32(0)
        writer.uint32(0)
        writer.boolean(False)
        writer.uint32(spec.points)
        points_at = writer.values(3 * spec.points)
        writer.uint32(0)
        writer.string('')
        writer.int32(0)
        writer.uint32(0)
        writer.string('')
        writer.string('')
        writer.uint32(0)
        writer.uint32(0)
        writer.string('')
        writer.string('')
        writer.string('')
        writer.uint32(0)
        writer.boolean(False)
        return action_at, position_at, color_at, points_at

    def stamp(self, sec: int, nanosec: int) -> None:
        """Stamp every marker's header."""
        for at in self._stamps:
            STAMP.pack_into(self.buffer, at, sec, nanosec)

    def _check(self, frame_id: str, specs: Sequence[MarkerSpec], delete_all_first: bool
               ) -> None:
        """Fill marker values, and require rclpy to read the bytes as the message they make."""
        expected = MarkerArray()
        if delete_all_first:
            expected.markers.append(_marker(frame_id, MarkerSpec(
                '', 0, Marker.ARROW, (0.0, 0.0, 0.0), ColorRGBA()), Marker.DELETEALL))
        for n, (spec, slots) in enumerate(zip(specs, self.slots)):
            slots.position[:] = (n + 0.25, n + 0.5, n + 0.75)
            slots.points[:] = np.arange(slots.points.size).reshape(-1, 3) + n
            marker = _marker(frame_id, spec, Marker.ADD)
            marker.pose.position = Point(x=n + 0.25, y=n + 0.5, z=n + 0.75)
            marker.points = [Point(x=float(x), y=float(y), z=float(z))
                             for x, y, z in slots.points.tolist()]
            expected.markers.append(marker)
        self.stamp(7, 8)
        try:
            readback = deserialize_message(bytes(self.buffer), MarkerArray)
        except Exception as error:  # noqa: B902 - rclpy raises several types for bad bytes
            raise LayoutError(f'MarkerArray laid out as CDR does not read: {error}') from None
        if readback != expected:
            raise LayoutError('MarkerArray laid out as CDR does not read back')
        for slots in self.slots:
            slots.position[:] = 0.0
            slots.points[:] = 0.0


def _marker(frame_id: str, spec: MarkerSpec, action: int) -> Marker:
    """Return the Marker rclpy would send for a spec (colour rounded to float32, as sent)."""
    color = ColorRGBA(**{c: float(np.float32(getattr(spec.color, c))) for c in 'rgba'})
    marker = Marker(ns=spec.ns, id=spec.marker_id, type=spec.kind, action=action, color=color)
    marker.header.frame_id = frame_id
    marker.header.stamp = Time(sec=7, nanosec=8)
    marker.pose.orientation.w = 1.0
    marker.scale.x, marker.scale.y, marker.scale.z = spec.scale
    return marker
