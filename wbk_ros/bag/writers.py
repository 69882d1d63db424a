# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Where the output bag is serialized and compressed: here, or in a process of its own.

rosbags' writer spends as long per message as the pipeline does, and in Python: on a machine
with two cores `BagWriter` runs it in a child process that receives the held messages in
batches, so the pipeline and the writer each take a core. Both make the same calls on a rosbags
`Writer` in the same order, so the bytes of the bag are the same either way.
"""

import multiprocessing
from pathlib import Path
import signal
from typing import Optional

from rosbags.rosbag2 import Writer
from rosbags.typesys import TypesysError

from wbk_ros.bag.sink import TYPESTORE, UNKNOWN_HASH


def add_connection(writer: Writer, topic: str, msgtype: str, definition: str, qos: tuple):
    """Add a connection: rosbags' typestore definition, else the input's `definition`."""
    try:
        return writer.add_connection(topic, msgtype, typestore=TYPESTORE,
                                     offered_qos_profiles=qos)
    except TypesysError:
        return writer.add_connection(topic, msgtype, msgdef=definition, rihs01=UNKNOWN_HASH,
                                     offered_qos_profiles=qos)


class LocalWriter:
    """A rosbags Writer in this process."""

    def __init__(self, path: Path, storage_plugin):
        self._writer = Writer(path, version=Writer.VERSION_LATEST, storage_plugin=storage_plugin)
        self._writer.open()

    def add_connection(self, topic: str, msgtype: str, definition: str = '', qos: tuple = ()):
        """Add a topic; return the handle its messages are written with."""
        return add_connection(self._writer, topic, msgtype, definition, qos)

    def write_all(self, held: list) -> None:
        """Write (connection, log time, bytes) messages in order."""
        write = self._writer.write
        for connection, log_ns, data in held:
            write(connection, log_ns, data)

    def close(self) -> None:
        """Finish the bag."""
        self._writer.close()


class ProcessWriter:
    """A rosbags Writer in a child process, fed batches of held messages through a pipe."""

    def __init__(self, path: Path, storage_plugin):
        context = multiprocessing.get_context('fork')
        self._pipe, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child, path, storage_plugin),
                                        daemon=True)
        self._process.start()
        child.close()
        self._count = 0
        self._closed = False

    def add_connection(self, topic: str, msgtype: str, definition: str = '', qos: tuple = ()):
        """Add a topic in the child; return its index there."""
        self._pipe.send(('connection', topic, msgtype, definition, qos))
        self._count += 1
        return self._count - 1

    def write_all(self, held: list) -> None:
        """Send (connection index, log time, bytes) messages to the child, which writes them."""
        self._pipe.send(('write', held))

    def close(self) -> None:
        """Finish the bag in the child and wait for it; OSError with its reason if it failed."""
        if self._closed:
            return
        self._closed = True
        self._pipe.send(('close',))
        error = self._pipe.recv()
        self._process.join()
        if error is not None:
            raise OSError(f'writing the output bag failed: {error}')


def _serve(pipe, path: Path, storage_plugin) -> None:
    """Run in the child: make the calls the parent sends, report the close."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    error: Optional[str] = None
    connections = []
    writer = Writer(path, version=Writer.VERSION_LATEST, storage_plugin=storage_plugin)
    try:
        writer.open()
        while True:
            request = pipe.recv()
            if request[0] == 'connection':
                connections.append(add_connection(writer, *request[1:]))
            elif request[0] == 'write':
                write = writer.write
                for index, log_ns, data in request[1]:
                    write(connections[index], log_ns, data)
            else:
                break
        writer.close()
    except Exception as failure:  # noqa: B902 - the parent says it in one line
        error = f'{type(failure).__name__}: {failure}'
    pipe.send(error)


def bag_writer(path: Path, storage_plugin, jobs: int):
    """Return the writer of the output bag: in a process of its own where two cores may work."""
    return ProcessWriter(path, storage_plugin) if jobs > 1 else LocalWriter(path, storage_plugin)
