# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Where the output bag is serialized and compressed: here, or in a process of its own.

rosbags' writer spends as long per message as the pipeline does, and in Python: on a machine
with two cores `ProcessWriter` runs it in a child process that receives the held messages in
batches through shared memory, so the pipeline and the writer each take a core. Both make the
same calls on a rosbags `Writer` in the same order, so the bytes of the bag are the same
either way. Where shared memory lacks the room (a container's small /dev/shm), the bag is
written here.
"""

import multiprocessing
from multiprocessing import shared_memory
from pathlib import Path
import shutil
import signal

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


SLAB_BYTES = 8 << 20
"""Bytes of one shared-memory slab: about two batches of held messages (4096 are ~4 MB)."""
SHARED_MEMORY = Path('/dev/shm')
SLABS = 3
"""Slabs in turn: the writer empties one while the pipeline fills the next."""


class ProcessWriter:
    """
    A rosbags Writer in a child process, fed batches of held messages.

    The bytes of a batch are copied into a shared-memory slab and only (connection, log time,
    offset, size) go through the pipe: pickling and piping every byte cost the pipeline a
    fifth of its time. The child says when it has written a slab, and the slab is filled
    again only then; a message larger than a slab goes through the pipe whole.
    """

    def __init__(self, path: Path, storage_plugin):
        context = multiprocessing.get_context('fork')
        self._slabs = [shared_memory.SharedMemory(create=True, size=SLAB_BYTES)
                       for _ in range(SLABS)]
        self._busy = [False] * SLABS
        self._next = 0
        self._pipe, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child, path, storage_plugin,
                                                             self._slabs), daemon=True)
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
        entries, at, slab = [], 0, None
        for connection, log_ns, data in held:
            size = len(data)
            if size > SLAB_BYTES:
                self._send_slab(slab, entries)
                entries, at, slab = [], 0, None
                self._pipe.send(('write', [(connection, log_ns, data)]))
                continue
            if slab is None or at + size > SLAB_BYTES:
                self._send_slab(slab, entries)
                entries, at, slab = [], 0, self._free_slab()
            self._slabs[slab].buf[at:at + size] = data
            entries.append((connection, log_ns, at, size))
            at += size
        self._send_slab(slab, entries)

    def _free_slab(self) -> int:
        """Return the next slab, once the child has written what it held."""
        slab = self._next
        while self._busy[slab]:
            kind, written = self._pipe.recv()
            if kind == 'error':
                raise OSError(f'writing the output bag failed: {written}')
            self._busy[written] = False
        self._next = (slab + 1) % SLABS
        return slab

    def _send_slab(self, slab, entries: list) -> None:
        if slab is not None and entries:
            self._busy[slab] = True
            self._pipe.send(('slab', slab, entries))

    def close(self) -> None:
        """Finish the bag in the child and wait for it; OSError with its reason if it failed."""
        if self._closed:
            return
        self._closed = True
        try:
            self._pipe.send(('close',))
            error = None
            while True:
                kind, value = self._pipe.recv()
                if kind != 'written':
                    error = value
                    break
        except (EOFError, OSError) as failure:
            error = f'the writer process ended: {failure}'
        self._process.join()
        for slab in self._slabs:
            slab.close()
            slab.unlink()
        if error is not None:
            raise OSError(f'writing the output bag failed: {error}')


def _serve(pipe, path: Path, storage_plugin, slabs: list) -> None:
    """Run in the child: make the calls the parent sends, say each slab written, the close."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    connections = []
    writer = Writer(path, version=Writer.VERSION_LATEST, storage_plugin=storage_plugin)
    try:
        writer.open()
        write = writer.write
        while True:
            request = pipe.recv()
            if request[0] == 'connection':
                connections.append(add_connection(writer, *request[1:]))
            elif request[0] == 'slab':
                view = slabs[request[1]].buf
                for index, log_ns, at, size in request[2]:
                    write(connections[index], log_ns, bytes(view[at:at + size]))
                pipe.send(('written', request[1]))
            elif request[0] == 'write':
                for index, log_ns, data in request[1]:
                    write(connections[index], log_ns, data)
            else:
                break
        writer.close()
        pipe.send(('closed', None))
    except Exception as failure:  # noqa: B902 - the parent says it in one line
        pipe.send(('error', f'{type(failure).__name__}: {failure}'))


def bag_writer(path: Path, storage_plugin, jobs: int):
    """Return the writer of the output bag: in a process of its own where two cores may work."""
    if jobs > 1 and _room_for_slabs():
        return ProcessWriter(path, storage_plugin)
    return LocalWriter(path, storage_plugin)


def _room_for_slabs() -> bool:
    """Tell whether shared memory holds the slabs twice over (a full one ends in SIGBUS)."""
    try:
        return shutil.disk_usage(SHARED_MEMORY).free >= 2 * SLABS * SLAB_BYTES
    except OSError:
        return False
