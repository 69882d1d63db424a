# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Recorded messages in log-time order from a rosbag2 bag (MCAP or sqlite3) or one .mcap file.

MCAP is read with the `mcap` library's stream reader, record by record: a recording cut short
by a crash has no summary (which `rosbags` needs to open it), and its records are still read up
to the cut. sqlite3 bags are read with `rosbags`. Either way, what cannot be read ends the
stream with BagDamage saying where, after every message before it.
"""

from collections import deque
from contextlib import closing
from dataclasses import dataclass
import heapq
import logging
from pathlib import Path
import re
import sqlite3
import struct
from typing import Iterator, NamedTuple

from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import breakup_chunk, StreamReader
from wbk_ros.wire.cdr import read_stamp, STAMP_END
import yaml

REORDER_WINDOW = 256
"""Messages held to put a file's slightly out-of-order log times in order."""


class Record(NamedTuple):
    """One recorded message: topic, type, log time [ns] and its CDR bytes."""

    topic: str
    msgtype: str
    log_ns: int
    data: bytes


class BagError(Exception):
    """The input cannot be read at all (not a bag, unknown storage)."""


@dataclass
class BagDamage(Exception):
    """The bag cannot be read past a point; every message before it was delivered."""

    where: str
    reason: str
    line: str = ''
    """The one line a user reads; by default where it stopped and why."""

    def __str__(self) -> str:
        return f'{self.where}: {self.reason}'

    def said(self) -> str:
        """Return the line to print after `wbk_bag: `."""
        return self.line or f'stopped at {self}; output written up to there'


def open_bag(path: Path) -> 'McapBag | SqliteBag':
    """Open a rosbag2 directory (its metadata.yaml optional) or a single .mcap file."""
    if path.is_file() and path.suffix == '.mcap':
        return McapBag([path])
    if not path.is_dir():
        raise BagError(f'{path} is neither a rosbag2 directory nor a .mcap file')
    mcaps, sqlites = _split_files(path, '.mcap'), _split_files(path, '.db3')
    missing = tuple(entry for entry in listed_files(path) if not (path / entry[0]).exists())
    if mcaps:
        return McapBag(mcaps, missing)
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
    streamed record by record, put in order within a window of REORDER_WINDOW messages.
    """

    storage = 'mcap'

    def __init__(self, files: list, missing: tuple = ()):
        self.files = files
        self.missing = missing
        """Files metadata.yaml lists that are not there: (name, first and last log time)."""

    def topics(self) -> dict:
        """Topic -> message type of every channel; BagDamage where nothing can be read."""
        topics, schemas, failure = {}, {}, None
        for file in self.files:
            summary = _summary(file)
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
            summary = _summary(file)
            if summary is None:
                continue
            for channel in summary.channels.values():
                schema = summary.schemas.get(channel.schema_id)
                if channel.topic == topic and schema is not None:
                    return schema.data.decode(errors='replace')
        return ''

    def message_count(self, topics: set) -> tuple:
        """(messages of `topics`, seconds of log time) from the summaries; (None, 0) if cut."""
        count, start, end = 0, None, None
        for file in self.files:
            summary = _summary(file)
            if summary is None or summary.statistics is None:
                return None, 0.0
            statistics = summary.statistics
            count += sum(n for channel_id, n in statistics.channel_message_counts.items()
                         if summary.channels[channel_id].topic in topics)
            start = min(start or statistics.message_start_time, statistics.message_start_time)
            end = max(end or 0, statistics.message_end_time)
        return count, ((end - start) * 1e-9 if start is not None else 0.0)

    def records(self, topics: set) -> Iterator[Record]:
        """Messages of `topics` in log-time order; BagDamage where a file cannot be read on."""
        for file in self.files:
            summary = _summary(file)
            if summary is not None and summary.chunk_indexes:
                yield from _indexed_records(file, summary, topics)
            else:
                yield from _in_order(_streamed_records(file, topics), file)
        _say_missing(self.missing)


def _indexed_records(file: Path, summary, topics: set) -> Iterator[Record]:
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
            kept = [(record.log_time, 1, offset, position, Record(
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


def _streamed_records(file: Path, topics: set) -> Iterator[Record]:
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
                    yield Record(channel[0], channel[1], record.log_time, record.data)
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


def _in_order(records: Iterator[Record], file: Path) -> Iterator[Record]:
    """
    Yield records in log-time order within a window of REORDER_WINDOW (file order on ties).

    Records further out of order are taken as they come, counted, and said once.
    """
    heap: list = []
    last, late = None, 0
    try:
        for sequence, record in enumerate(records):
            heapq.heappush(heap, (record.log_ns, sequence, record))
            if len(heap) > REORDER_WINDOW:
                record = heapq.heappop(heap)[2]
                if last is not None and record.log_ns < last:
                    late += 1
                last = record.log_ns if last is None else max(last, record.log_ns)
                yield record
    finally:
        if late:
            logging.getLogger('wbk_bag').warning(
                '%s has no usable summary and %d messages came out of log-time order beyond '
                'the reorder window of %d: they were taken as they came', file.name, late,
                REORDER_WINDOW)
    while heap:
        yield heapq.heappop(heap)[2]


STAMP_WINDOW_NS = 50_000_000
"""Log time over which one topic's messages are put in stamp order: recorders jitter by ms."""


def in_stamp_order(records: Iterator[Record], topic: str,
                   window_ns: int = STAMP_WINDOW_NS) -> Iterator[Record]:
    """
    Yield records with those of `topic` in header-stamp order within `window_ns` of log time.

    A recorder logs a message when it comes, a few ms off its stamp: the topic's messages are
    permuted among their own places by stamp, every other record keeps its place, so recorder
    jitter makes no stamp go backwards. Bytes that hold no stamp keep their place too.
    """
    held: deque = deque()
    """(log time, record or None): the records of the window, None for a place of `topic`."""
    stamped: list = []
    """(stamp, arrival, record) of the topic's records in the window."""
    arrival = 0
    push, pop, hold, release = heapq.heappush, heapq.heappop, held.append, held.popleft
    try:
        for record in records:
            log_ns = record.log_ns
            if record.topic == topic and len(record.data) >= STAMP_END:
                arrival += 1
                push(stamped, (read_stamp(record.data), arrival, record))
                hold((log_ns, None))
            else:
                hold((log_ns, record))
            oldest = log_ns - window_ns
            while held[0][0] < oldest:
                kept = release()[1]
                yield kept if kept is not None else pop(stamped)[2]
    except BagDamage:
        yield from _release(held, stamped)
        raise
    yield from _release(held, stamped)


def _release(held: deque, stamped: list) -> Iterator[Record]:
    while held:
        _, kept = held.popleft()
        yield kept if kept is not None else heapq.heappop(stamped)[2]


class SqliteBag:
    """Messages of sqlite3 rosbag2 files, read with sqlite3 itself, file by file by timestamp."""

    storage = 'sqlite3'
    QUERY = ('SELECT t.name, t.type, m.timestamp, m.data FROM messages m JOIN topics t '
             'ON m.topic_id = t.id WHERE t.name IN ({}) ORDER BY m.timestamp, m.id')

    def __init__(self, files: list, missing: tuple = ()):
        self.files = files
        self.missing = missing
        """Files metadata.yaml lists that are not there: (name, first and last log time)."""

    def _query(self, file: Path, query: str, parameters=()) -> list:
        try:
            with closing(sqlite3.connect(f'file:{file}?mode=ro', uri=True)) as connection:
                return connection.execute(query, parameters).fetchall()
        except sqlite3.Error as error:
            raise BagDamage(file.name, f'nothing could be read: {error}') from None

    def topics(self) -> dict:
        """Topic -> message type of every file's topics table."""
        topics = {}
        for file in self.files:
            topics.update(self._query(file, 'SELECT name, type FROM topics'))
        return topics

    def definition(self, topic: str) -> str:
        """Return '' : a sqlite3 bag keeps no message definitions."""
        return ''

    def message_count(self, topics: set) -> tuple:
        """(messages of `topics`, seconds of log time) of every file."""
        count, start, end = 0, None, None
        marks = ', '.join('?' * len(topics))
        for file in self.files:
            n, first, last = self._query(
                file, 'SELECT COUNT(*), MIN(m.timestamp), MAX(m.timestamp) FROM messages m '
                      f'JOIN topics t ON m.topic_id = t.id WHERE t.name IN ({marks})',
                tuple(topics))[0]
            count += n
            if first is not None:
                start = first if start is None else min(start, first)
                end = last if end is None else max(end, last)
        return count, ((end - start) * 1e-9 if start is not None else 0.0)

    def records(self, topics: set) -> Iterator[Record]:
        """Messages of `topics` in timestamp order; BagDamage where a row cannot be read."""
        query = self.QUERY.format(', '.join('?' * len(topics)))
        for file in self.files:
            count = 0
            try:
                with closing(sqlite3.connect(f'file:{file}?mode=ro', uri=True)) as connection:
                    for topic, msgtype, log_ns, data in connection.execute(query,
                                                                           tuple(topics)):
                        count += 1
                        yield Record(topic, msgtype, log_ns, bytes(data))
            except sqlite3.Error as error:
                raise BagDamage(f'{file.name} after {count} messages',
                                f'{type(error).__name__}: {error}') from None
        _say_missing(self.missing)


def listed_files(path: Path) -> list:
    """Return (name, first log time, last log time) of each file metadata.yaml lists."""
    metadata = path / 'metadata.yaml'
    if not metadata.is_file():
        return []
    try:
        information = yaml.safe_load(metadata.read_text())['rosbag2_bagfile_information']
        listed = []
        for entry in information.get('files') or []:
            start = int(entry['starting_time']['nanoseconds_since_epoch'])
            listed.append((entry['path'], start, start + int(entry['duration']['nanoseconds'])))
        return listed or [(name, None, None) for name in information['relative_file_paths']]
    except (yaml.YAMLError, KeyError, TypeError, ValueError, OSError):
        return []


def _say_missing(missing: tuple) -> None:
    """Raise the damage of files the metadata lists and the bag lacks, once the rest is read."""
    if not missing:
        return
    names = ', '.join(name for name, _, _ in missing)
    times = '; '.join(f'{name}: log time {start * 1e-9:.3f} to {end * 1e-9:.3f} s'
                      if start is not None else f'{name}: log times unknown'
                      for name, start, end in missing)
    raise BagDamage(names, f'missing (listed in metadata.yaml; {times})',
                    f'the bag lacks {names}: missing, though its metadata.yaml lists it '
                    f'({times}); the files that exist were processed')
