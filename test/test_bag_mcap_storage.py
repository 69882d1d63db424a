# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The MCAP storage that writes a message record in one call: rosbags' own bytes."""
import numpy as np
import pytest
from rosbags.rosbag2 import (
    CompressionFormat,
    CompressionMode,
    StoragePlugin,
    Writer,
    WriterError,
)
from support.mcap_files import CHUNK, records
from wbk_ros.bag.output import mcap_storage
from wbk_ros.bag.output.definitions import typestore
from wbk_ros.bag.output.mcap_storage import BagWriter, rosbags_version, TESTED_ROSBAGS


def write(kind: type, path, messages: list, compressed: bool) -> dict:
    """Write (topic, log time, data) with a rosbags-like writer class; return its files."""
    writer = kind(path, version=kind.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
    if compressed:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        connections = {}
        for topic, log_ns, data in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, 'std_msgs/msg/String',
                                                           typestore=typestore())
            writer.write(connections[topic], log_ns, data)
    return {file.name: file.read_bytes() for file in sorted(path.iterdir())}


@pytest.mark.parametrize('compressed', [False, True], ids=['plain', 'zstd'])
def test_the_files_are_rosbags_own_byte_for_byte(tmp_path, compressed):
    rng = np.random.default_rng(6)
    slab = memoryview(bytearray(rng.integers(0, 256, 1 << 16, dtype=np.uint8).tobytes()))
    messages = []
    for i in range(3000):
        size = int(rng.integers(0, 2000))
        at = int(rng.integers(0, len(slab) - size))
        log_ns = 10**9 + 1000 * i + int(rng.integers(-5000, 5000))
        data = slab[at:at + size] if i % 2 else bytes(slab[at:at + size])
        messages.append((f'/topic_{i % 7}', log_ns, data))
    messages.append(('/topic_0', 5, b''))
    (tmp_path / 'ours').mkdir()
    (tmp_path / 'theirs').mkdir()
    ours = write(BagWriter, tmp_path / 'ours' / 'bag', messages, compressed)
    theirs = write(Writer, tmp_path / 'theirs' / 'bag', messages, compressed)
    assert list(ours) == list(theirs) == ['bag.mcap', 'metadata.yaml']
    assert ours == theirs
    chunks = [at for at, opcode, _ in records(theirs['bag.mcap']) if opcode == CHUNK]
    assert len(chunks) >= 3, 'several chunks were closed'


def test_a_connection_of_another_bag_is_refused(tmp_path):
    (tmp_path / 'a').mkdir()
    (tmp_path / 'b').mkdir()
    with BagWriter(tmp_path / 'a' / 'bag', version=BagWriter.VERSION_LATEST,
                   storage_plugin=StoragePlugin.MCAP) as one, \
            BagWriter(tmp_path / 'b' / 'bag', version=BagWriter.VERSION_LATEST,
                      storage_plugin=StoragePlugin.MCAP) as other:
        mine = one.add_connection('/a', 'std_msgs/msg/String', typestore=typestore())
        theirs = other.add_connection('/b', 'std_msgs/msg/String', typestore=typestore())
        one.write(mine, 1, b'\x00\x01\x00\x00\x01\x00\x00\x00\x00')
        with pytest.raises(WriterError, match='unknown connection'):
            one.write(theirs, 2, b'')


def storage_of(path) -> type:
    """Return the storage class a BagWriter writes an MCAP bag at `path` with."""
    path.parent.mkdir()
    with BagWriter(path, version=BagWriter.VERSION_LATEST,
                   storage_plugin=StoragePlugin.MCAP) as writer:
        return type(writer.storage)


def test_the_installed_rosbags_is_one_the_storage_was_checked_against(tmp_path):
    assert rosbags_version() in TESTED_ROSBAGS, (
        f'rosbags {rosbags_version()} is installed: run the byte-for-byte test above against it '
        'and add it to TESTED_ROSBAGS, or fix McapStorage for its McapWriter')
    assert storage_of(tmp_path / 'a' / 'bag') is mcap_storage.McapStorage


def test_another_rosbags_writes_through_rosbags_own_storage_and_says_so(
        tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(mcap_storage, 'rosbags_version', lambda: '99.0')
    monkeypatch.setattr(BagWriter, '_said', False)
    messages = [('/a', 10**9 + i, bytes([i]) * 40) for i in range(50)]
    (tmp_path / 'ours').mkdir()
    (tmp_path / 'theirs').mkdir()
    with caplog.at_level('WARNING', logger='wbk_bag'):
        ours = write(BagWriter, tmp_path / 'ours' / 'bag', messages, False)
        write(BagWriter, tmp_path / 'ours' / 'again', messages, False)
    assert ours == write(Writer, tmp_path / 'theirs' / 'bag', messages, False)
    assert not issubclass(storage_of(tmp_path / 'b' / 'bag'), mcap_storage.McapStorage)
    said = [r.getMessage() for r in caplog.records if 'rosbags 99.0' in r.getMessage()]
    assert len(said) == 1 and "rosbags' own storage" in said[0]
