# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""A recorded message, and what stops reading a bag: not a bag at all, or damage."""

from dataclasses import dataclass
from typing import NamedTuple


class BagMessage(NamedTuple):
    """One recorded message: topic, type, log time [ns] and its CDR bytes."""

    topic: str
    msgtype: str
    log_ns: int
    data: bytes


class RecordedTopic(NamedTuple):
    """What a bag recorded of a topic beside its type: the QoS offered, the type's hash."""

    qos: tuple = ()
    """rosbags Qos profiles the publishers offered; () where the bag does not say."""
    type_hash: str = ''
    """RIHS01 hash of the message type; '' where the bag does not say."""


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


def raise_missing(missing: tuple) -> None:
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
