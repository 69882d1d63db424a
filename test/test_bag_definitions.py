# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The message definitions wbk_bag writes, kept between runs: rosbags' own, and the same bytes."""

import json
import os
import subprocess
import sys

from rosbags.rosbag2 import Reader
from test_bag import talos_bag
from wbk_ros.bag.output.definitions import KeptDefinitions, typestore

WBK_BAG = [sys.executable, '-c', 'import sys; from wbk_ros.bag.cli import command; '
           'sys.argv[0] = "wbk_bag"; sys.exit(command())']
PROBE = ('import sys; from wbk_ros.bag.cli import main; code = main(sys.argv[1:]); '
         "print([m for m in sys.modules if m.startswith('rosbags.typesys.stores.ros2')]); "
         'sys.exit(code)')


def files(folder) -> dict:
    return {path.name: path.read_bytes() for path in sorted(folder.iterdir())}


def test_a_run_from_a_cold_and_a_warm_cache_writes_rosbags_definitions_and_the_same_bytes(
        tmp_path):
    bag = talos_bag(tmp_path, count=200)
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / 'cache'))
    command = [str(bag), '--quiet', '--copy-all', '-p',
               'contact_frames:=[left_sole_link, right_sole_link]']
    for run in ('cold', 'warm'):
        (tmp_path / run).mkdir()
        subprocess.run([*WBK_BAG, *command, '-o', str(tmp_path / run / 'out')], env=env,
                       check=True)
    assert files(tmp_path / 'cold' / 'out') == files(tmp_path / 'warm' / 'out')
    with Reader(tmp_path / 'warm' / 'out') as reader:
        connections = list(reader.connections)
    assert len(connections) >= 8
    for connection in connections:
        assert connection.msgdef.data == typestore().generate_msgdef(
            connection.msgtype, ros_version=2)[0], connection.msgtype
        assert connection.digest == typestore().hash_rihs01(connection.msgtype)
    kept = json.loads(next((tmp_path / 'cache' / 'wbk_ros').glob('*.json')).read_text())
    assert {c.msgtype for c in connections} <= set(kept)


def test_a_warm_cache_spares_building_the_typestore(tmp_path):
    bag = talos_bag(tmp_path, count=50)
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / 'cache'))
    loaded = []
    for out in ('cold', 'warm'):
        result = subprocess.run([sys.executable, '-c', PROBE, str(bag), '--quiet', '--jobs', '1',
                                 '-o', str(tmp_path / out)], env=env, check=True,
                                capture_output=True, text=True)
        loaded.append(result.stdout.strip())
    assert 'ros2_jazzy' in loaded[0]
    assert loaded[1] == '[]'


def test_a_damaged_cache_is_rebuilt_and_an_unknown_type_kept_as_unknown(tmp_path):
    path = tmp_path / 'kept.json'
    for damage in ('{"std_msgs/msg/String": [1, 2]', '[1, 2, 3]',
                   '{"std_msgs/msg/String": ["wrong", 7]}'):
        path.write_text(damage)
        kept = KeptDefinitions(path)
        expected = (typestore().generate_msgdef('std_msgs/msg/String', ros_version=2)[0],
                    typestore().hash_rihs01('std_msgs/msg/String'))
        assert kept.get('std_msgs/msg/String') == expected
        assert kept.get('my_robot_msgs/msg/Gait') is None
        assert json.loads(path.read_text()) == {'std_msgs/msg/String': list(expected),
                                                'my_robot_msgs/msg/Gait': None}
        assert KeptDefinitions(path).get('std_msgs/msg/String') == expected


def test_a_cache_that_cannot_be_written_is_passed_over(tmp_path):
    blocker = tmp_path / 'not_a_folder'
    blocker.write_text('')
    kept = KeptDefinitions(blocker / 'kept.json')
    assert kept.get('std_msgs/msg/String')[1] == typestore().hash_rihs01('std_msgs/msg/String')
    assert [path.name for path in tmp_path.iterdir()] == ['not_a_folder']
