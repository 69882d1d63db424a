# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A diagnostic_msgs/DiagnosticArray as CDR bytes with zeroed padding: one report, one byte string.

rclpy's serializer leaves the alignment padding after each string as whatever its buffer held,
so the same report serializes to different bytes from run to run; a bag written offline must
hold the same bytes for the same inputs.
"""

from diagnostic_msgs.msg import DiagnosticArray

from wbk_ros.wire.cdr import CdrWriter


def diagnostic_array_cdr(msg: DiagnosticArray) -> bytes:
    """Return the CDR bytes of `msg`, padding zeroed."""
    writer = CdrWriter()
    writer.header(msg)
    writer.uint32(len(msg.status))
    for status in msg.status:
        writer.data += bytes((status.level,)) if isinstance(status.level, int) else status.level
        for text in (status.name, status.message, status.hardware_id):
            writer.string(text)
        writer.uint32(len(status.values))
        for pair in status.values:
            writer.string(pair.key)
            writer.string(pair.value)
    return bytes(writer.data)
