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

from contextlib import suppress
import multiprocessing
from multiprocessing import shared_memory
from pathlib import Path
import shutil
import signal
import struct

from rosbags.typesys import get_types_from_msg, get_typestore, Stores

from wbk_ros.bag.output import definitions
from wbk_ros.bag.output.mcap_storage import BagWriter
from wbk_ros.bag.output.paths import OUTPUT_MARK, OUTPUT_MARK_VALUE
from wbk_ros.bag.output.sink import UNKNOWN_HASH


def add_connection(writer: BagWriter, topic: str, msgtype: str, definition: str, qos: tuple,
                   type_hash: str = ''):
    """
    Add a connection: rosbags' typestore definition, else the input's `definition`.

    A type the typestore lacks (a robot's own message) keeps the input's `type_hash`, else the
    hash its definition gives, so that readers that check it (rosbags' AnyReader) open the bag.
    """
    known = definitions.definition(msgtype)
    if known is not None:
        return writer.add_connection(topic, msgtype, msgdef=known[0], rihs01=known[1],
                                     offered_qos_profiles=qos)
    return writer.add_connection(topic, msgtype, msgdef=definition,
                                 rihs01=type_hash or definition_hash(msgtype, definition),
                                 offered_qos_profiles=qos)


def definition_hash(msgtype: str, definition: str) -> str:
    """Return the RIHS01 hash of a ros2msg definition; UNKNOWN_HASH where it cannot be parsed."""
    try:
        store = get_typestore(Stores.EMPTY)
        store.register(get_types_from_msg(definition, msgtype))
        return store.hash_rihs01(msgtype)
    except Exception:  # noqa: B902 - rosbags raises several types for a definition it cannot read
        return UNKNOWN_HASH


class LocalWriter:
    """
    A rosbags Writer in this process, given messages held in batches.

    Writers take `put(connection, log time, bytes)`, copy the bytes at once (a message buffer
    is written again by the next update), and write what they hold on `flush()`, in the order
    it was put; `held` counts what they hold.
    """

    def __init__(self, path: Path, storage_plugin):
        self._writer = marked_writer(path, storage_plugin)
        self._writer.open()
        self.log_ns = 0
        """The log time of the message being processed (the sink's senders write at it)."""
        self._held: list = []
        """(connection, log time, bytes) not yet written."""

    @property
    def held(self) -> int:
        """Return how many messages are put and not yet written."""
        return len(self._held)

    def add_connection(self, topic: str, msgtype: str, definition: str = '', qos: tuple = (),
                       type_hash: str = ''):
        """Add a topic; return the handle its messages are written with."""
        return add_connection(self._writer, topic, msgtype, definition, qos, type_hash)

    def put(self, connection, log_ns: int, data) -> None:
        """Hold a copy of `data` to write on `connection` at `log_ns`."""
        self._held.append((connection, log_ns, bytes(data)))

    def flush(self) -> None:
        """Write every held message, in order."""
        write = self._writer.write
        for connection, log_ns, data in self._held:
            write(connection, log_ns, data)
        self._held.clear()

    def close(self) -> None:
        """Write what is held and finish the bag; its files are closed even where that fails."""
        if self._writer is None:
            return
        writer, self._writer = self._writer, None
        try:
            write = writer.write
            for connection, log_ns, data in self._held:
                write(connection, log_ns, data)
            writer.close()
        except BaseException:
            with suppress(Exception):
                writer.abort()
            raise
        finally:
            self._held.clear()


SLAB_BYTES = 8 << 20
"""Bytes of one shared-memory slab: about two batches of held messages (4096 are ~4 MB)."""
SHARED_MEMORY = Path('/dev/shm')
SLABS = 3
"""Slabs in turn: the writer empties one while the pipeline fills the next."""
ENTRY = struct.Struct('4q')
"""A slab's message: connection index, log time, offset and size."""


class ProcessWriter:
    """
    A rosbags Writer in a child process, fed batches of held messages (LocalWriter's calls).

    Each message put is copied straight into a shared-memory slab and only (connection, log
    time, offset, size) go through the pipe, a slab at a time: pickling and piping every byte
    cost the pipeline a fifth of its time. The child says when it has written a slab, and the
    slab is filled again only then; a message larger than a slab goes through the pipe whole.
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
        self.log_ns = 0
        """The log time `put` writes at."""
        self._slab = self._free_slab()
        self._view = self._slabs[self._slab].buf
        self._at = 0
        """Bytes of the current slab filled."""
        self._entries = bytearray()
        """ENTRY of each message of the current slab, in a row: piped as one block of bytes,
        where a list of tuples took pickle calls for each."""

    @property
    def held(self) -> int:
        """Return how many messages are put and not yet sent to the child."""
        return len(self._entries) // ENTRY.size

    def add_connection(self, topic: str, msgtype: str, definition: str = '', qos: tuple = (),
                       type_hash: str = ''):
        """Add a topic in the child; return its index there."""
        self._send(('connection', topic, msgtype, definition, qos, type_hash))
        self._count += 1
        return self._count - 1

    def put(self, connection: int, log_ns: int, data) -> None:
        """Copy `data` into the slab (the next one if it is full), to write at `log_ns`."""
        size = len(data)
        if size > SLAB_BYTES:
            self.flush()
            self._send(('write', [(connection, log_ns, bytes(data))]))
            return
        if self._at + size > SLAB_BYTES:
            self.flush()
        self._view[self._at:self._at + size] = data
        self._entries += ENTRY.pack(connection, log_ns, self._at, size)
        self._at += size

    def flush(self) -> None:
        """Send the current slab's messages to the child, which writes them; take the next."""
        if not self._entries:
            return
        self._busy[self._slab] = True
        self._send(('slab', self._slab, self._entries))
        self._slab = self._free_slab()
        self._view = self._slabs[self._slab].buf
        self._at, self._entries = 0, bytearray()

    def _send(self, request: tuple) -> None:
        """Send a request to the child; where it has ended, raise the error it said."""
        try:
            self._pipe.send(request)
        except (BrokenPipeError, EOFError):
            raise OSError(*self._said_error()) from None

    def _said_error(self) -> tuple:
        """Return the error the ended child said, as OSError arguments."""
        while True:
            try:
                kind, value = self._pipe.recv()
            except (EOFError, OSError):
                return ('the writer process ended',)
            if kind == 'error':
                return value

    def _free_slab(self) -> int:
        """Return the next slab, once the child has written what it held."""
        slab = self._next
        while self._busy[slab]:
            try:
                kind, written = self._pipe.recv()
            except EOFError:
                raise OSError('the writer process ended') from None
            if kind == 'error':
                raise OSError(*written)
            self._busy[written] = False
        self._next = (slab + 1) % SLABS
        return slab

    def close(self) -> None:
        """Finish the bag in the child and wait for it; OSError with its reason if it failed."""
        if self._closed:
            return
        self._closed = True
        self._view = None
        try:
            if self._entries:
                self._pipe.send(('slab', self._slab, self._entries))
            self._pipe.send(('close',))
            error = None
            while True:
                kind, value = self._pipe.recv()
                if kind != 'written':
                    error = value
                    break
        except (EOFError, OSError):
            error = self._said_error()
        self._process.join()
        for slab in self._slabs:
            slab.close()
            slab.unlink()
        if error is not None:
            raise OSError(*error)


def _serve(pipe, path: Path, storage_plugin, slabs: list) -> None:
    """
    Run in the child: make the calls the parent sends, say each slab written, the close.

    A message is handed to rosbags as a view of its slab: both storages copy it at once (into
    the MCAP chunk; sqlite3 binds it transient), before the slab is said written.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    connections = []
    writer = marked_writer(path, storage_plugin)
    try:
        writer.open()
        write = writer.write
        while True:
            request = pipe.recv()
            if request[0] == 'connection':
                connections.append(add_connection(writer, *request[1:]))
            elif request[0] == 'slab':
                view = slabs[request[1]].buf
                for index, log_ns, at, size in ENTRY.iter_unpack(request[2]):
                    write(connections[index], log_ns, view[at:at + size])
                pipe.send(('written', request[1]))
            elif request[0] == 'write':
                for index, log_ns, data in request[1]:
                    write(connections[index], log_ns, data)
            else:
                break
        writer.close()
        pipe.send(('closed', None))
    except OSError as failure:
        pipe.send(('error', (failure.errno, failure.strerror) if failure.errno else (
            str(failure),)))
    except Exception as failure:  # noqa: B902 - the parent says it in one line
        pipe.send(('error', (f'{type(failure).__name__}: {failure}',)))


def marked_writer(path: Path, storage_plugin) -> BagWriter:
    """Return a BagWriter whose metadata marks the bag as wbk_bag's (what --overwrite removes)."""
    writer = BagWriter(path, version=BagWriter.VERSION_LATEST, storage_plugin=storage_plugin)
    writer.set_custom_data(OUTPUT_MARK, OUTPUT_MARK_VALUE)
    return writer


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
