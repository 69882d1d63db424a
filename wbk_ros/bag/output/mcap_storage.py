# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
rosbags' writer with its MCAP storage writing each message record in one call: the same bytes.

rosbags builds every MCAP Message record from six small writes into a fresh buffer, grows
each chunk's buffer write by write (a megabyte copied again and again as it is reallocated),
and writes a chunk's message index two numbers per call; a bag of a humanoid's outputs holds
ten messages per joint state, and those writes were most of the writer's time. `BagWriter` is
rosbags' `Writer` with the storage below for MCAP: the record's header packed by one struct,
the message appended after it into one chunk buffer sized once, each index packed by one call.
The files are byte for byte rosbags' own (tested against it, compressed and not); bench stage
`python bench/libraries.py` times it against rosbags' plain Writer.

It subclasses rosbags' private McapWriter and PendingChunk, so it is used only with the rosbags
versions it was checked against (TESTED_ROSBAGS); with any other the writer says so once and
writes through rosbags' own MCAP storage.
"""

from collections import defaultdict
from importlib.metadata import version
from io import BytesIO
import logging
import struct

from rosbags.rosbag2 import CompressionMode, StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapWriter, PendingChunk

TESTED_ROSBAGS = ('0.11.9',)
"""rosbags versions this storage was checked against, byte for byte (test_bag_mcap_storage)."""
MESSAGE = struct.Struct('<BQHIQQ')
"""An MCAP Message record: opcode, record length, then channel id, sequence, log, publish time."""
MESSAGE_OPCODE = 0x05
MESSAGE_FIELDS = MESSAGE.size - 9
"""Bytes of the record's own fields before the data (its length counts them)."""
CHUNK_BYTES = 1 << 20
"""rosbags closes a chunk once it holds more than this."""
CHUNK_ROOM = CHUNK_BYTES + (64 << 10)
"""Bytes a chunk's buffer starts with: its last message fits unless it is larger than this."""
CHUNK = struct.Struct('<QQQI')
"""A Chunk record's fields before its compression: start and end time, size, CRC (none: 0)."""
CHUNK_OPCODE, INDEX_OPCODE = 0x06, 0x07
RECORD = struct.Struct('<BQ')
"""A record's opcode and length."""
SIZES = struct.Struct('<QQ')
"""A chunk index's tail: compressed and uncompressed size."""


def chunk_buffer() -> BytesIO:
    """
    Return an empty chunk buffer whose writes fill CHUNK_ROOM bytes without growing it.

    Every chunk of a file is written into it from its start again: a buffer rewritten is never
    reallocated nor cleared, and a chunk is its first `tell()` bytes.
    """
    bio = BytesIO(bytes(CHUNK_ROOM))
    bio.seek(0)
    return bio


def string(text: str) -> bytes:
    """Return an MCAP string: its length (uint32), then its UTF-8 bytes."""
    data = text.encode()
    return struct.pack('<I', len(data)) + data


def record(opcode: int, content: bytes) -> bytes:
    """Return an MCAP record: opcode, length, content."""
    return RECORD.pack(opcode, len(content)) + content


class McapStorage(McapWriter):
    """rosbags' MCAP storage writer, each message record written in one call."""

    def __init__(self, path, compression) -> None:
        super().__init__(path, compression)
        self.chunk = PendingChunk(2**63 - 1, 0, chunk_buffer(), defaultdict(list))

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

    def close(self, version: int, metadata: str) -> None:
        """Finish the file as rosbags does; the file is closed even where that fails."""
        bio = self.bio
        try:
            super().close(version, metadata)
        finally:
            bio.close()

    def close_chunk(self) -> None:
        """Write the open chunk and its message indexes, as rosbags' close_chunk does."""
        chunk, bio = self.chunk, self.bio
        size = chunk.bio.tell()
        compression = string(self.compression)
        chunk_start = bio.tell()
        with chunk.bio.getbuffer() as whole, whole[:size] as content:
            compressed = self.compressor(content)
            length = len(compressed)
            fields = CHUNK.pack(chunk.message_start_time, chunk.message_end_time, size, 0)
            bio.write(RECORD.pack(CHUNK_OPCODE, len(fields) + len(compression) + 8 + length))
            bio.write(fields + compression + struct.pack('<Q', length))
            bio.write(compressed)
        chunk_end = bio.tell()
        offsets = []
        for channel, messages in chunk.msgs.items():
            offsets.append((channel, bio.tell()))
            entries = [number for entry in messages for number in entry]
            bio.write(record(INDEX_OPCODE, struct.pack(
                f'<HI{len(entries)}Q', channel, 8 * len(entries), *entries)))
        index = BytesIO()
        index.write(struct.pack('<QQQQI', chunk.message_start_time, chunk.message_end_time,
                                chunk_start, chunk_end - chunk_start, 10 * len(offsets)))
        index.write(b''.join(struct.pack('<HQ', *offset) for offset in offsets))
        index.write(struct.pack('<Q', bio.tell() - chunk_end) + compression
                    + SIZES.pack(length, size))
        self.chunks.append(index)
        chunk.bio.seek(0)
        self.chunk = PendingChunk(2**63 - 1, 0, chunk.bio, defaultdict(list))


class BagWriter(Writer):
    """rosbags' Writer, its MCAP files written by McapStorage, its connections known by id."""

    STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: McapStorage}
    _said = False

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        installed = rosbags_version()
        if installed not in TESTED_ROSBAGS:
            self.STORAGE_PLUGINS = Writer.STORAGE_PLUGINS
            if not BagWriter._said:
                BagWriter._said = True
                logging.getLogger('wbk_bag').warning(
                    'rosbags %s is not a version the fast MCAP writer was checked with (%s): '
                    "writing through rosbags' own storage", installed, ', '.join(TESTED_ROSBAGS))
        self._by_id: dict = {}
        """Each connection added, by id: rosbags looks every message's up in a list, by value."""

    def add_connection(self, *args, **kwargs):
        """Add a connection as rosbags does; remember it by its id."""
        connection = super().add_connection(*args, **kwargs)
        self._by_id[connection.id] = connection
        return connection

    def write(self, connection, timestamp: int, data) -> None:
        """Write a message as rosbags' Writer.write does: to a connection of this bag."""
        if (self.storage is None or self.compression_mode is CompressionMode.MESSAGE
                or self._by_id.get(connection.id) is not connection):
            super().write(connection, timestamp, data)
            return
        self.storage.write(connection, timestamp, data)
        self.counts[connection.id] += 1
        if timestamp < self.min_timestamp:
            self.min_timestamp = timestamp
        if timestamp > self.max_timestamp:
            self.max_timestamp = timestamp


def rosbags_version() -> str:
    """Return the installed rosbags version."""
    return version('rosbags')
