# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag's progress bar on a terminal: by messages from a summary, else by bytes."""

import sys
from typing import Optional

from wbk_ros.bag.input.messages import BagMessage

PROGRESS_MIN_SECONDS = 5.0
"""Bags shorter than this [s of log time] get no progress bar."""
PROGRESS_MIN_BYTES = 8 << 20
"""Bags without a summary smaller than this get no progress bar."""


class MessageProgress:
    """A progress bar counting messages."""

    def __init__(self, bar):
        self.bar = bar

    def update(self, message: BagMessage) -> None:
        """Count one message."""
        self.bar.update(1)

    def close(self) -> None:
        """End the bar."""
        self.bar.close()


class ByteProgress(MessageProgress):
    """A progress bar counting the bytes of the messages handed over."""

    def update(self, message: BagMessage) -> None:
        """Count the message's bytes."""
        self.bar.update(len(message.data))

    def close(self) -> None:
        """Fill the bar (the files' framing and skipped topics count too), then end it."""
        self.bar.update(max(self.bar.total - self.bar.n, 0))
        self.bar.close()


def progress_bar(bag, topics: set) -> Optional[MessageProgress]:
    """
    Return a progress bar on a terminal: by messages from the summary, else by bytes.

    A bag without a summary (cut short) counts the bytes of the messages handed over
    against the size of its files. Short bags get none.
    """
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    total, seconds = bag.message_count(topics)
    if total is None:
        size = sum(file.stat().st_size for file in bag.files)
        if size < PROGRESS_MIN_BYTES:
            return None
        return ByteProgress(tqdm(total=size, unit='B', unit_scale=True, desc='wbk_bag',
                                 file=sys.stderr))
    if seconds < PROGRESS_MIN_SECONDS:
        return None
    return MessageProgress(tqdm(total=total, unit='msg', desc='wbk_bag', file=sys.stderr))
