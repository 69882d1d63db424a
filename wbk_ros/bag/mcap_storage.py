# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
rosbags' writer with its MCAP storage writing each message record in one call: the same bytes.

rosbags builds every MCAP Message record from six small writes into a fresh buffer; a bag of
a humanoid's outputs holds ten messages per joint state, and those writes were most of the
writer's time. `BagWriter` is rosbags' `Writer` with the storage below for MCAP: the record's
header packed by one struct, the message appended after it, the chunk's bookkeeping as rosbags
keeps it. The files are byte for byte rosbags' own (tested against it).
"""

import struct

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapWriter

MESSAGE = struct.Struct('<BQHIQQ')
"""An MCAP Message record: opcode, record length, then channel id, sequence, log, publish time."""
MESSAGE_OPCODE = 0x05
MESSAGE_FIELDS = MESSAGE.size - 9
"""Bytes of the record's own fields before the data (its length counts them)."""
CHUNK_BYTES = 1 << 20
"""rosbags closes a chunk once it holds more than this."""


class McapStorage(McapWriter):
    """rosbags' MCAP storage writer, each message record written in one call."""

    def write(self, connection, timestamp: int, data) -> None:
        """Write a message record into the open chunk, as rosbags' McapWriter.write does."""
        if timestamp < self.message_start_time:
            self.message_start_time = timestamp
        if timestamp > self.message_end_time:
            self.message_end_time = timestamp
        channel = connection.id
        self.channel_stats[channel] += 1
        chunk = self.chunk
        if timestamp < chunk.message_start_time:
            chunk.message_start_time = timestamp
        if timestamp > chunk.message_end_time:
            chunk.message_end_time = timestamp
        bio = chunk.bio
        chunk.msgs[channel].append((timestamp, bio.tell()))
        size = data.nbytes if isinstance(data, memoryview) else len(data)
        bio.write(MESSAGE.pack(MESSAGE_OPCODE, MESSAGE_FIELDS + size, channel, 0, timestamp,
                               timestamp))
        bio.write(data)
        if bio.tell() > CHUNK_BYTES:
            self.close_chunk()


class BagWriter(Writer):
    """rosbags' Writer, its MCAP files written by McapStorage."""

    STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: McapStorage}
