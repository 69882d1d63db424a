# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The message definitions written with each connection, from rosbags' ROS 2 Jazzy typestore, kept.

Building the typestore creates some 200 message classes: a tenth of a second or more of every
start. A type's definition and RIHS01 hash are text, fixed for the distro and the rosbags
version, so once computed they are kept in the user's cache (`$XDG_CACHE_HOME`, else
`~/.cache`), `wbk_ros/message-definitions-<store>-rosbags-<version>.json`, and the typestore is
built only for a type not kept yet. A cache that cannot be read is rebuilt; one that cannot be
written is passed over.
"""

from contextlib import suppress
import functools
from importlib.metadata import version
import json
import os
from pathlib import Path
import tempfile
from typing import Optional

STORE = 'ros2_jazzy'


@functools.lru_cache(maxsize=None)
def typestore():
    """Return rosbags' ROS 2 Jazzy typestore, built on first use."""
    from rosbags.typesys import get_typestore, Stores
    return get_typestore(Stores(STORE))


def definition(msgtype: str) -> Optional[tuple]:
    """Return (msgdef, RIHS01 hash) of a type the typestore knows; None for one it does not."""
    return _kept().get(msgtype)


def cache_path() -> Path:
    """Return where the definitions are kept, for this rosbags version."""
    root = os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache'
    name = f'message-definitions-{STORE}-rosbags-{version("rosbags")}.json'
    return Path(root) / 'wbk_ros' / name


class KeptDefinitions:
    """Definitions read from a cache file, computed and written back for a type it lacks."""

    def __init__(self, path: Path):
        self.path = path
        self._known = _read(path)

    def get(self, msgtype: str) -> Optional[tuple]:
        """Return (msgdef, hash), or None where the typestore does not know the type."""
        if msgtype not in self._known:
            self._known[msgtype] = _from_typestore(msgtype)
            _write(self.path, self._known)
        entry = self._known[msgtype]
        return None if entry is None else tuple(entry)


@functools.lru_cache(maxsize=None)
def _kept() -> KeptDefinitions:
    return KeptDefinitions(cache_path())


def _from_typestore(msgtype: str) -> Optional[list]:
    from rosbags.typesys import TypesysError
    try:
        return [typestore().generate_msgdef(msgtype, ros_version=2)[0],
                typestore().hash_rihs01(msgtype)]
    except TypesysError:
        return None


def _read(path: Path) -> dict:
    """Return the kept {type: [msgdef, hash] or None}; {} for a missing or damaged file."""
    try:
        known = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(known, dict):
        return {}
    return {name: entry for name, entry in known.items() if entry is None or (
        isinstance(entry, list) and len(entry) == 2 and all(isinstance(e, str) for e in entry))}


def _write(path: Path, known: dict) -> None:
    """Write the file whole under a temporary name, then rename it; pass over any failure."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        descriptor, staged = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix='.part')
    except OSError:
        return
    try:
        with os.fdopen(descriptor, 'w') as stream:
            json.dump(known, stream)
        os.replace(staged, path)
    except OSError:
        with suppress(OSError):
            os.unlink(staged)
