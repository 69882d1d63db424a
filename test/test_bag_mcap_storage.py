# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The MCAP storage that writes a message record in one call: rosbags' own bytes."""
import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from wbk_ros.bag.mcap_storage import BagWriter
from wbk_ros.bag.sink import TYPESTORE


def write(kind: type, path, messages: list) -> dict:
    """Write (topic, log time, data) with a rosbags-like writer class; return its files."""
    with kind(path, version=kind.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {}
        for topic, log_ns, data in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, 'std_msgs/msg/String',
                                                           typestore=TYPESTORE)
            writer.write(connections[topic], log_ns, data)
    return {file.name: file.read_bytes() for file in sorted(path.iterdir())}


def test_the_files_are_rosbags_own_byte_for_byte(tmp_path):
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
    ours = write(BagWriter, tmp_path / 'ours' / 'bag', messages)
    theirs = write(Writer, tmp_path / 'theirs' / 'bag', messages)
    assert list(ours) == list(theirs) == ['bag.mcap', 'metadata.yaml']
    assert ours == theirs
    assert len(theirs['bag.mcap']) > 3 << 20, 'several chunks were closed'
