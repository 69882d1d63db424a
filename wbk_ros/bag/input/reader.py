# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Recorded messages in log-time order from a rosbag2 bag (MCAP or sqlite3) or one .mcap file.

An MCAP file with its summary is read through its chunk indexes in log-time order; one
without (a recording cut short by a crash) is streamed record by record up to the cut. sqlite3
files are read by bag.sqlite_bag. Either way, what cannot be read ends the stream with
BagDamage saying where, after every message before it.
"""

import heapq
from pathlib import Path
import re
import struct
from typing import Iterator, Optional

from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import breakup_chunk, StreamReader
from rosbags.rosbag2.metadata import parse_qos
from wbk_ros.bag.input.messages import (
    BagDamage, BagError, BagMessage, raise_missing, RecordedTopic)
from wbk_ros.bag.input.metadata import bag_information, MetadataError
from wbk_ros.bag.input.order import in_log_order
from wbk_ros.bag.input.sqlite_bag import SqliteBag


def open_bag(path: Path) -> 'McapBag | SqliteBag':
    """Open a rosbag2 directory (its metadata.yaml optional) or a single .mcap file."""
    if path.is_file() and path.suffix == '.mcap':
        return McapBag([path])
    if not path.is_dir():
        raise BagError(f'{path} is neither a rosbag2 directory nor a .mcap file')
    mcaps, sqlites = _split_files(path, '.mcap'), _split_files(path, '.db3')
    missing = tuple(entry for entry in listed_files(path) if not (path / entry[0]).exists())
    if mcaps:
        return McapBag(mcaps, missing, recorded_topics(path))
    if sqlites:
        return SqliteBag(sqlites, missing)
    if missing:
        raise BagDamage(path.name, f'nothing could be read: every file its metadata.yaml lists '
                                   f'is missing ({", ".join(n for n, _, _ in missing)})')
    raise BagError(f'{path} holds no .mcap or .db3 file')


def _split_files(path: Path, suffix: str) -> list:
    """Return a bag's files of one storage in split order (name_0, name_1, ..., name_10)."""
    def index(file: Path) -> tuple:
        found = re.search(r'_(\d+)$', file.stem)
        return (int(found.group(1)) if found else -1, file.name)
    return sorted(path.glob(f'*{suffix}'), key=index)


class McapBag:
    """
    Messages of MCAP files in log-time order.

    A file with its summary is read through its chunk indexes, chunk by chunk as log time
    reaches them (converters store topic after topic); a file without one (cut short) is
    streamed record by record, put in order within a window of LOG_ORDER_WINDOW messages.
    """

    storage = 'mcap'

    def __init__(self, files: list, missing: tuple = (), recorded: Optional[dict] = None):
        self.files = files
        self.missing = missing
        """Files metadata.yaml lists that are not there: (name, first and last log time)."""
        self._recorded = recorded or {}
        """Topic -> RecordedTopic, from metadata.yaml."""
        self._summaries = {file: _summary(file) for file in files}
        """Each file's MCAP summary, parsed once; None where unusable (a file cut short)."""

    def topics(self) -> dict:
        """Topic -> message type of every channel; BagDamage where nothing can be read."""
        topics, schemas, failure = {}, {}, None
        for file in self.files:
            summary = self._summaries[file]
            if summary is not None:
                topics.update({channel.topic: summary.schemas[channel.schema_id].name
                               if channel.schema_id in summary.schemas else ''
                               for channel in summary.channels.values()})
                continue
            try:
                for record in _stream(file):
                    if isinstance(record, Schema):
                        schemas[record.id] = record.name
                    elif isinstance(record, Channel):
                        topics[record.topic] = schemas.get(record.schema_id, '')
            except Exception as error:  # noqa: B902 - every decoding failure is damage
                failure = failure or (file, error)
        if not topics and failure is not None:
            file, error = failure
            raise BagDamage(file.name, f'nothing could be read: {_mcap_reason(error)}')
        return topics

    def definition(self, topic: str) -> str:
        """Return the message definition the files' schema gives a topic ('' where none)."""
        for file in self.files:
            summary = self._summaries[file]
            if summary is None:
                continue
            for channel in summary.channels.values():
                schema = summary.schemas.get(channel.schema_id)
                if channel.topic == topic and schema is not None:
                    return schema.data.decode(errors='replace')
        return ''

    def recorded(self, topic: str) -> RecordedTopic:
        """Return the QoS and type hash recorded: metadata.yaml's, else the channel's QoS."""
        if topic in self._recorded:
            return self._recorded[topic]
        for summary in self._summaries.values():
            for channel in summary.channels.values() if summary is not None else ():
                if channel.topic == topic and 'offered_qos_profiles' in channel.metadata:
                    return RecordedTopic(tuple(parse_qos(
                        channel.metadata['offered_qos_profiles'])))
        return RecordedTopic()

    def message_count(self, topics: set) -> tuple:
        """(messages of `topics`, seconds of log time) from the summaries; (None, 0) if cut."""
        count, start, end = 0, None, None
        for file in self.files:
            summary = self._summaries[file]
            if summary is None or summary.statistics is None:
                return None, 0.0
            statistics = summary.statistics
            count += sum(n for channel_id, n in statistics.channel_message_counts.items()
                         if summary.channels[channel_id].topic in topics)
            start = min(start or statistics.message_start_time, statistics.message_start_time)
            end = max(end or 0, statistics.message_end_time)
        return count, ((end - start) * 1e-9 if start is not None else 0.0)

    def messages(self, topics: set) -> Iterator[BagMessage]:
        """Messages of `topics` in log-time order; BagDamage where a file cannot be read on."""
        for file in self.files:
            summary = self._summaries[file]
            if summary is not None and summary.chunk_indexes:
                yield from _indexed_records(file, summary, topics)
            else:
                yield from in_log_order(_streamed_records(file, topics), file.name)
        raise_missing(self.missing)


def _indexed_records(file: Path, summary, topics: set) -> Iterator[BagMessage]:
    """
    Yield a file's messages in log-time order through its chunk indexes (file order on ties).

    A chunk is decoded when log time reaches its first message, so memory holds the chunks
    that overlap in time; a chunk in order that ends before anything else begins (as recorders
    write them) is yielded as it is. A chunk that cannot be decoded ends the file there.
    """
    channels = {channel_id: (channel.topic, summary.schemas[channel.schema_id].name
                             if channel.schema_id in summary.schemas else '')
                for channel_id, channel in summary.channels.items()}
    heap = [(index.message_start_time, 0, index.chunk_start_offset, 0, index)
            for index in summary.chunk_indexes
            if not index.message_index_offsets or any(
                channels.get(channel_id, ('',))[0] in topics
                for channel_id in index.message_index_offsets)]
    heapq.heapify(heap)
    count = 0
    with open(file, 'rb') as stream:
        while heap:
            log_ns, kind, offset, position, item = heapq.heappop(heap)
            if kind == 1:
                count += 1
                yield item
                continue
            try:
                stream.seek(offset + 1 + 8)
                chunk = Chunk.read(ReadDataStream(stream))
                decoded = breakup_chunk(chunk, validate_crc=True)
            except Exception as error:  # noqa: B902 - every decoding failure is damage
                raise BagDamage(f'{file.name} after {count} messages (chunk at byte {offset})',
                                _mcap_reason(error)) from None
            kept = [(record.log_time, 1, offset, position, BagMessage(
                channel[0], channel[1], record.log_time, record.data))
                for position, record in enumerate(decoded) if isinstance(record, Message)
                for channel in (channels.get(record.channel_id),)
                if channel is not None and channel[0] in topics]
            if kept and (not heap or kept[-1][0] < heap[0][0]) and all(
                    a[0] <= b[0] for a, b in zip(kept, kept[1:])):
                count += len(kept)
                yield from (item[4] for item in kept)
                continue
            for item in kept:
                heapq.heappush(heap, item)


def _streamed_records(file: Path, topics: set) -> Iterator[BagMessage]:
    """Yield a file's messages in file order, record by record, up to where it cannot be read."""
    schemas, channels, count = {}, {}, 0
    with open(file, 'rb') as stream:
        records = StreamReader(stream, validate_crcs=True).records
        while True:
            try:
                record = next(records, None)
            except Exception as error:  # noqa: B902 - every decoding failure is damage
                if _ends_at_a_record_boundary(file):
                    return
                raise BagDamage(f'{file.name} after {count} messages (byte {stream.tell()})',
                                _mcap_reason(error)) from None
            if record is None:
                return
            if isinstance(record, Message):
                channel = channels.get(record.channel_id)
                count += 1
                if channel is not None and channel[0] in topics:
                    yield BagMessage(channel[0], channel[1], record.log_time, record.data)
            elif isinstance(record, Schema):
                schemas[record.id] = record.name
            elif isinstance(record, Channel):
                channels[record.id] = (record.topic, schemas.get(record.schema_id, ''))


RECORD_FRAME = struct.Struct('<BQ')
"""An MCAP record's opcode and content length."""
MAGIC_SIZE = 8


def _ends_at_a_record_boundary(file: Path) -> bool:
    """Tell whether the file's records end exactly where it does: whole, only unfinished."""
    size, at = file.stat().st_size, MAGIC_SIZE
    with open(file, 'rb') as stream:
        while at + RECORD_FRAME.size <= size:
            stream.seek(at)
            _, length = RECORD_FRAME.unpack(stream.read(RECORD_FRAME.size))
            at += RECORD_FRAME.size + length
    return at == size


def _summary(file: Path):
    """Return the file's MCAP summary (channels, schemas, chunk indexes); None if unusable."""
    with open(file, 'rb') as stream:
        try:
            return make_reader(stream).get_summary()
        except Exception:  # noqa: B902 - a summary that cannot be read is no summary
            return None


def _stream(file: Path) -> Iterator:
    with open(file, 'rb') as stream:
        yield from StreamReader(stream).records


def _mcap_reason(error: Exception) -> str:
    text = str(error) or type(error).__name__
    if isinstance(error, (EOFError, struct.error)) or 'EndOfFile' in type(error).__name__:
        return 'the file ends inside a record (a recording cut short)'
    return f'{type(error).__name__}: {text}'


def recorded_topics(path: Path) -> dict:
    """Return {topic: RecordedTopic} of metadata.yaml's topics ({} where there is none)."""
    try:
        information = bag_information(path)
        return {entry['topic_metadata']['name']: RecordedTopic(
            tuple(parse_qos(entry['topic_metadata'].get('offered_qos_profiles') or [])),
            entry['topic_metadata'].get('type_description_hash') or '')
            for entry in information.get('topics_with_message_count') or []}
    except (OSError, MetadataError, KeyError, TypeError, ValueError, AttributeError):
        return {}


def listed_files(path: Path) -> list:
    """Return (name, first log time, last log time) of each file metadata.yaml lists."""
    metadata = path / 'metadata.yaml'
    if not metadata.is_file():
        return []
    try:
        information = bag_information(path)
        listed = []
        for entry in information.get('files') or []:
            start = int(entry['starting_time']['nanoseconds_since_epoch'])
            listed.append((entry['path'], start, start + int(entry['duration']['nanoseconds'])))
        return listed or [(name, None, None) for name in information['relative_file_paths']]
    except (MetadataError, KeyError, TypeError, ValueError, OSError):
        return []
