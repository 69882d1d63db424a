# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Where the input bag is read: here, or ahead of the pipeline in a process of its own.

Decompressing chunks and parsing their messages is Python work of its own. With the cores for
it (`--jobs` 3 and more, or 2 beside the pipeline and the writer) a child process reads the
bag and puts it in order, and sends the messages in batches through a pipe widened to hold a
batch or two (PIPE_BYTES): the child writes a whole batch without waiting for the parent to
read, yet runs only a little ahead, and memory stays flat. The parent yields
the same messages in the same order, logs what the reading logged, and raises the damage the
child met where the child met it, after every message read before it.
"""

import fcntl
import logging
import multiprocessing
import signal
from typing import Callable, Iterator

from wbk_ros.bag.input.messages import BagDamage, BagMessage

BATCH = 512
"""Bag messages per pipe message: large enough that pickling costs little per bag message."""
LOGGER = 'wbk_bag'
PIPE_BYTES = 1 << 20
"""The pipe's capacity asked for (Linux's default limit for a user): two batches of a humanoid's
messages. With the default 64 KiB a batch crossed in pieces, and the parent waited for the child
to be scheduled between them: a tenth of a 60 s bag's run, on two cores shared with the
writer."""


class _PipeHandler(logging.Handler):
    """Sends the child's log records to the parent, which logs them in its stream's place."""

    def __init__(self, pipe):
        super().__init__()
        self._pipe = pipe

    def emit(self, record: logging.LogRecord) -> None:
        self._pipe.send(('log', (record.levelno, record.getMessage())))


def read_ahead(messages: Callable[[], Iterator[BagMessage]]) -> Iterator[BagMessage]:
    """Yield what `messages()` yields, run in a child process; BagDamage where it stopped."""
    context = multiprocessing.get_context('fork')
    pipe, child = context.Pipe(duplex=False)
    _widen(pipe)
    process = context.Process(target=_serve, args=(child, messages), daemon=True)
    process.start()
    child.close()
    make = BagMessage._make
    try:
        while True:
            kind, payload = pipe.recv()
            if kind == 'messages':
                yield from map(make, payload)
            elif kind == 'log':
                logging.getLogger(LOGGER).log(*payload)
            elif kind == 'damage':
                raise BagDamage(*payload)
            elif kind == 'error':
                raise RuntimeError(f'reading the bag failed: {payload}')
            else:
                return
    finally:
        pipe.close()
        if process.is_alive():
            process.terminate()
        process.join()


def _widen(pipe) -> None:
    """Ask for a pipe of PIPE_BYTES; where the system allows less, keep what it has."""
    try:
        fcntl.fcntl(pipe.fileno(), fcntl.F_SETPIPE_SZ, PIPE_BYTES)
    except (AttributeError, OSError):
        pass


def _serve(pipe, messages: Callable[[], Iterator[BagMessage]]) -> None:
    """Run in the child: read, batch and send; then say how reading ended."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    logger = logging.getLogger(LOGGER)
    for handler in list(logger.handlers):
        logger.removeHandler(handler)
    logger.addHandler(_PipeHandler(pipe))
    batch: list = []
    try:
        try:
            for message in messages():
                batch.append(tuple(message))
                if len(batch) == BATCH:
                    pipe.send(('messages', batch))
                    batch = []
            pipe.send(('messages', batch))
            pipe.send(('end', None))
        except BagDamage as damage:
            pipe.send(('messages', batch))
            pipe.send(('damage', (damage.where, damage.reason, damage.line)))
        except Exception as failure:  # noqa: B902 - the parent says it in one line
            pipe.send(('messages', batch))
            pipe.send(('error', f'{type(failure).__name__}: {failure}'))
    except (BrokenPipeError, OSError):
        pass
