# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag on bags whose files are missing, damaged, or left without metadata by a crash."""
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from support.bag_files import motion, read_bag
from support.robots import robot_urdf, TALOS
from test_bag import run
from wbk_ros.bag.output.definitions import typestore
from wbk_ros.core import RobotModel
import yaml

MODEL = RobotModel.from_file(robot_urdf(TALOS))
TYPES = {'/odom': 'nav_msgs/msg/Odometry', '/joint_states': 'sensor_msgs/msg/JointState'}


def split_bag(path, storage: str, files: int = 3, per_file: int = 60):
    """
    Write a bag split into `files` files of `per_file` joint states each (`ros2 bag record -b`).

    Each file is written as a bag of its own, then moved in; metadata.yaml lists them all.
    """
    messages = motion(MODEL, files * per_file)
    plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
    suffix = {'mcap': '.mcap', 'sqlite3': '.db3'}[storage]
    path.mkdir()
    metadata = None
    for n in range(files):
        part = path.parent / f'part_{n}'
        with Writer(part, version=Writer.VERSION_LATEST, storage_plugin=plugin) as writer:
            connections = {topic: writer.add_connection(topic, kind, typestore=typestore())
                           for topic, kind in TYPES.items()}
            for log_ns, topic, data in messages[n * len(messages) // files:
                                                (n + 1) * len(messages) // files]:
                writer.write(connections[topic], log_ns, data)
        name = f'{path.name}_{n}{suffix}'
        (part / f'part_{n}{suffix}').rename(path / name)
        information = yaml.safe_load((part / 'metadata.yaml').read_text())[
            'rosbag2_bagfile_information']
        entry = information['files'][0]
        entry['path'] = name
        if metadata is None:
            metadata = information
            metadata['files'], metadata['relative_file_paths'] = [], []
        metadata['files'].append(entry)
        metadata['relative_file_paths'].append(name)
    (path / 'metadata.yaml').write_text(yaml.safe_dump({'rosbag2_bagfile_information': metadata}))
    return path


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert '\n' not in err, err
    return err


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_missing_split_file_is_named_with_its_log_times_and_the_rest_processed(
        tmp_path, capsys, storage):
    bag = split_bag(tmp_path / 'in', storage)
    files = sorted(p for p in bag.iterdir() if p.suffix in ('.mcap', '.db3'))
    assert len(files) == 3
    files[1].unlink()
    assert run(bag, '-o', tmp_path / 'out', '--urdf', robot_urdf(TALOS)) == 2
    line = one_line(capsys)
    assert files[1].name in line and 'log time' in line and 'missing' in line, line
    assert len(read_bag(tmp_path / 'out')['/wbk/link_poses']) == 120


def test_a_sqlite3_file_that_cannot_be_opened_is_damage(tmp_path, capsys):
    bag = split_bag(tmp_path / 'in', 'sqlite3', files=1)
    database = next(bag.glob('*.db3'))
    database.write_bytes(b'this is not a database' * 100)
    assert run(bag, '-o', tmp_path / 'out', '--urdf', robot_urdf(TALOS)) == 2
    assert database.name in one_line(capsys)


def test_a_sqlite3_bag_without_metadata_is_read_from_its_own_topics(tmp_path):
    bag = split_bag(tmp_path / 'in', 'sqlite3', files=1)
    (bag / 'metadata.yaml').unlink()
    assert run(bag, '-o', tmp_path / 'out', '--urdf', robot_urdf(TALOS)) == 0
    assert len(read_bag(tmp_path / 'out')['/wbk/link_poses']) == 60
