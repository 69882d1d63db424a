# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""sqlite3 rosbag2 files, read with sqlite3 itself: from their own topics table, file by file."""

from contextlib import closing
from pathlib import Path
import sqlite3
from typing import Iterator

from rosbags.rosbag2.metadata import parse_qos
from wbk_ros.bag.input.messages import BagDamage, BagMessage, raise_missing, RecordedTopic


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
        """Return the definition the message_definitions table gives a topic's type ('' none)."""
        kind = self.topics().get(topic)
        for file in self.files:
            rows = self._optional(file, 'SELECT encoded_message_definition FROM '
                                        'message_definitions WHERE topic_type = ?', (kind,))
            if rows:
                return rows[0][0]
        return ''

    def recorded(self, topic: str) -> RecordedTopic:
        """Return the QoS and type hash of the topics table (none from older schemas)."""
        for file in self.files:
            rows = self._optional(file, 'SELECT offered_qos_profiles, type_description_hash '
                                        'FROM topics WHERE name = ?', (topic,))
            if rows:
                return RecordedTopic(tuple(parse_qos(rows[0][0] or '[]')), rows[0][1] or '')
        return RecordedTopic()

    def _optional(self, file: Path, query: str, parameters=()) -> list:
        """Run a query on a table or column older schemas lack: [] where it fails."""
        try:
            return self._query(file, query, parameters)
        except BagDamage:
            return []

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

    def messages(self, topics: set) -> Iterator[BagMessage]:
        """Messages of `topics` in timestamp order; BagDamage where a row cannot be read."""
        query = self.QUERY.format(', '.join('?' * len(topics)))
        for file in self.files:
            count = 0
            try:
                with closing(sqlite3.connect(f'file:{file}?mode=ro', uri=True)) as connection:
                    for topic, msgtype, log_ns, data in connection.execute(query,
                                                                           tuple(topics)):
                        count += 1
                        yield BagMessage(topic, msgtype, log_ns, bytes(data))
            except sqlite3.Error as error:
                raise BagDamage(f'{file.name} after {count} messages',
                                f'{type(error).__name__}: {error}') from None
        raise_missing(self.missing)
