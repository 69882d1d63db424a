# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The offline copy floor: wbk_bag's reading and writing, with nothing computed.

Reads INPUT with wbk_bag's reader, copies the inputs, and for every joint state writes as many
output messages, of the same topics and sizes as REFERENCE (a wbk_bag output) holds, with the
same writer.
"""

from pathlib import Path
import sys

from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from wbk_ros.bag.input.reader import open_bag
from wbk_ros.bag.output.definitions import typestore

INPUTS = ('/joint_states', '/odom', '/robot_description')


def reference_outputs(path: Path) -> tuple:
    """(per-joint-state outputs, one-off outputs) of a wbk_bag output: (topic, type, size)."""
    with Reader(path) as reader:
        joint_states = sum(c.msgcount for c in reader.connections if c.topic == '/joint_states')
        sizes = {}
        for connection, _, data in reader.messages():
            if connection.topic not in INPUTS:
                sizes.setdefault(connection.topic, (connection.msgtype, len(data)))
        counts = {c.topic: c.msgcount for c in reader.connections}
    each = [(t, kind, size) for t, (kind, size) in sizes.items() if counts[t] == joint_states]
    once = [(t, kind, size) for t, (kind, size) in sizes.items() if counts[t] != joint_states]
    return each, once


def main() -> int:
    source, output, reference = (Path(arg) for arg in sys.argv[1:4])
    each, once = reference_outputs(reference)
    bag = open_bag(source)
    plugin = StoragePlugin.MCAP
    with Writer(output, version=Writer.VERSION_LATEST, storage_plugin=plugin) as bag_out:
        def connect(topic, kind):
            return bag_out.add_connection(topic, kind, typestore=typestore())
        copies = {}
        outputs = [(connect(topic, kind), bytearray(size)) for topic, kind, size in each]
        for topic, kind, size in once:
            bag_out.write(connect(topic, kind), 0, bytes(size))
        write = bag_out.write
        for record in bag.messages(set(INPUTS)):
            connection = copies.get(record.topic)
            if connection is None:
                connection = copies[record.topic] = connect(record.topic, record.msgtype)
            write(connection, record.log_ns, record.data)
            if record.topic == '/joint_states':
                for output, payload in outputs:
                    write(output, record.log_ns, payload)
    return 0


if __name__ == '__main__':
    sys.exit(main())
