# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""MCAP files written with the mcap library, as recorders and converters write them."""
from pathlib import Path
import struct

from mcap.writer import CompressionType, Writer
from rclpy.serialization import serialize_message
from std_msgs.msg import String
from wbk_ros.bag.output.definitions import typestore

TYPES = {'/odom': 'nav_msgs/msg/Odometry', '/joint_states': 'sensor_msgs/msg/JointState',
         '/robot_description': 'std_msgs/msg/String'}
COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
               'none': CompressionType.NONE}
MAGIC_SIZE = 8


def write_mcap(path: Path, messages: list, urdf: str = '', by_topic: bool = False,
               chunk_size: int = 1 << 20, compression: str = 'zstd',
               summary: bool = True) -> Path:
    """
    Write (log_ns, topic, bytes) messages into one .mcap file (rosbag2's ros2 profile).

    `by_topic` stores them topic after topic, as converters do; otherwise in the given order.
    Without `summary` the file ends after its data section, as a recorder killed at the right
    moment leaves it.
    """
    if urdf:
        messages = [(messages[0][0] - 1, '/robot_description',
                     serialize_message(String(data=urdf))), *messages]
    if by_topic:
        messages = sorted(messages, key=lambda m: (list(TYPES).index(m[1]), m[0]))
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=COMPRESSION[compression],
                        use_summary_offsets=summary, use_statistics=summary,
                        repeat_channels=summary, repeat_schemas=summary)
        writer.start(profile='ros2', library='wbk_ros tests')
        channels = {}
        for topic, kind in TYPES.items():
            schema = writer.register_schema(kind, 'ros2msg',
                                            typestore().generate_msgdef(kind)[0].encode())
            channels[topic] = writer.register_channel(topic, 'cdr', schema)
        for log_ns, topic, data in messages:
            writer.add_message(channels[topic], log_ns, data, log_ns)
        writer.finish()
    if not summary:
        data = path.read_bytes()
        path.write_bytes(data[:data_end(data)])
    return path


def records(data: bytes) -> list:
    """Return (offset, opcode, size) of every record of an MCAP file, in file order."""
    found, at = [], MAGIC_SIZE
    while at + 9 <= len(data) - MAGIC_SIZE:
        opcode, length = struct.unpack_from('<BQ', data, at)
        found.append((at, opcode, 9 + length))
        at += 9 + length
    return found


DATA_END = 0x0F
CHUNK = 0x06


def data_end(data: bytes) -> int:
    """Return the offset just after the last chunk's records: where the data section ends."""
    ends = [at for at, opcode, _ in records(data) if opcode == DATA_END]
    return ends[0]
