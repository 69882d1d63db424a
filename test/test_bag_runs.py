# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""What a wbk_bag run tells its user: the summary, silent failures, diagnostics, detection."""
import math
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from support.bag_files import motion, read_bag, write_bag
from support.messages import joint_state
from support.robots import DEMO_URDF, robot_urdf, TALOS
from test_bag import talos_bag
from wbk_ros.bag.cli import main as wbk_bag
from wbk_ros.core import RobotModel
from wbk_ros.demo.record import record

TALOS_MODEL = RobotModel.from_file(robot_urdf(TALOS))


def wbk(*args) -> int:
    return wbk_bag([str(arg) for arg in args])


def lines(capsys) -> list:
    return [line for line in capsys.readouterr().err.splitlines() if line.strip()]


def test_every_run_ends_with_a_summary_of_updates_and_rejections(tmp_path, capsys):
    messages = motion(TALOS_MODEL, 50)
    names = list(TALOS_MODEL.joint_names)
    broken = serialize_message(joint_state(names, [math.nan] * len(names), [], 100.0001))
    messages.insert(10, (messages[9][0], '/joint_states', broken))
    bag = write_bag(tmp_path / 'in', messages, urdf=robot_urdf(TALOS).read_text())
    assert wbk(bag, '-o', tmp_path / 'out') == 0
    summary = lines(capsys)[-1]
    assert summary == 'wbk_bag: 50 updates written of 51 joint states read; refused: non_finite 1'
    assert wbk(bag, '-o', tmp_path / 'quiet', '--quiet') == 0
    assert lines(capsys) == []


def test_zero_updates_from_a_non_empty_bag_is_exit_1_with_the_dominant_reason(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=30)
    assert wbk(bag, '-o', tmp_path / 'out', '--urdf', DEMO_URDF, '--quiet') == 1
    line = lines(capsys)[-1]
    assert line.startswith('wbk_bag: no update written of 30 joint states read: ') and (
        'no_known_joints' in line), line
    assert (tmp_path / 'out').exists()


def test_diagnostics_go_into_the_output_at_1_hz_of_log_time(tmp_path):
    bag = talos_bag(tmp_path, count=3500)
    assert wbk(bag, '-o', tmp_path / 'out', '--quiet') == 0
    reports = read_bag(tmp_path / 'out')['/diagnostics']
    times = [log_ns for log_ns, _ in reports]
    assert len(reports) == 3 and all(b - a == 1_000_000_000 for a, b in zip(times, times[1:]))
    statuses = {status.name: status for status in deserialize_message(
        reports[-1][1], DiagnosticArray).status}
    assert set(statuses) == {'/wbk: model', '/wbk: inputs', '/wbk: contacts', '/wbk: compute'}
    assert statuses['/wbk: inputs'].message == 'inputs flowing'


def test_with_publish_rate_the_report_follows_the_updates_written(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=200)
    csv = tmp_path / 'numbers.csv'
    assert wbk(bag, '-o', tmp_path / 'out', '-p', 'publish_rate:=100', '-p',
               'contact_frames:=[left_sole_link]', '--csv', csv, '--quiet') == 0
    rows = csv.read_text().splitlines()[1:]
    assert len(rows) == len(read_bag(tmp_path / 'out')['/wbk/link_poses']) == 19


@pytest.fixture(scope='module')
def walking_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('walk') / 'demo_bag'
    record(path, 2.0, 200.0)
    return path


def test_wrench_detection_is_taken_when_every_contact_has_a_wrench_topic(tmp_path, capsys,
                                                                         walking_bag):
    assert wbk(walking_bag, '-o', tmp_path / 'out', '-p', 'contact_frames:=[l_sole, r_sole]',
               '--csv', tmp_path / 'walk.csv') == 0
    out = capsys.readouterr()
    assert 'contact_detection: wrench (every contact frame has a wrench topic in the bag)' in (
        out.err)
    assert '0 slip events' in out.out and 'slip events: ' not in out.out, out.out
    assert wbk(walking_bag, '-o', tmp_path / 'fixed', '-p', 'contact_frames:=[l_sole, r_sole]',
               '-p', 'contact_detection:=fixed', '--quiet') == 0


def test_a_params_file_of_a_robot_stack_is_taken(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    params = tmp_path / 'robot.yaml'
    params.write_text('/**/wbk:\n  ros__parameters:\n    use_sim_time: true\n'
                      '    qos_overrides./joint_states.subscription.reliability: best_effort\n'
                      '    contact_frames: [left_sole_link]\n')
    assert wbk(bag, '-o', tmp_path / 'out', '--params-file', params) == 0
    err = capsys.readouterr().err
    assert err.count('no meaning offline') == 1, err
    topics = read_bag(tmp_path / 'out')
    assert '/wbk/contacts/left_sole_link/twist' in topics


def test_a_params_file_as_ros2_param_dump_writes_it_is_read_as_rclpy_reads_it(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    params = tmp_path / 'dump.yaml'
    params.write_text('/**:\n  ros__parameters:\n    qos_overrides:\n      /joint_states:\n'
                      '        subscription:\n          reliability: best_effort\n'
                      '    slip_threshold: 0.5\n'
                      '/other_node:\n  ros__parameters:\n    contact_frames: [nope]\n'
                      'wbk:\n  ros__parameters:\n    contact_frames: [left_sole_link]\n'
                      '    slip_threshold: 0.2\n')
    assert wbk(bag, '-o', tmp_path / 'out', '--params-file', params) == 0
    err = capsys.readouterr().err
    assert 'qos_overrides./joint_states.subscription.reliability: no meaning offline' in err, err
    assert '/wbk/contacts/left_sole_link/twist' in read_bag(tmp_path / 'out')
    broken = tmp_path / 'broken.yaml'
    broken.write_text('wbk:\n  parameters:\n    contact_frames: [left_sole_link]\n')
    assert wbk(bag, '-o', tmp_path / 'out2', '--params-file', broken) == 1
    assert lines(capsys) == [f'wbk_bag: params file {broken}: YAML file is not a valid ROS '
                             'parameter file for node wbk']


def test_a_namespace_without_its_slash_is_absolute(tmp_path):
    messages = [(log_ns, '/robot1' + topic, data) for log_ns, topic, data in
                motion(TALOS_MODEL, 10)]
    bag = write_bag(tmp_path / 'in', messages, urdf=robot_urdf(TALOS).read_text(),
                    namespace='/robot1')
    assert wbk(bag, '-o', tmp_path / 'out', '--namespace', 'robot1', '--quiet') == 0
    assert len(read_bag(tmp_path / 'out')['/robot1/wbk/link_poses']) == 10


def test_an_unknown_contact_frame_is_refused_in_exactly_one_line(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=20)
    assert wbk(bag, '-o', tmp_path / 'out', '-p', 'contact_frames:=[nope]') == 1
    assert len(lines(capsys)) == 1


def with_extra_topic(bag: Path, messages: list, topic: str, kind: str, data: bytes,
                     every: int) -> Path:
    """Write the motion's messages, and `data` on `topic` beside every `every`-th of them."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from wbk_ros.bag.output.definitions import typestore
    kinds = {'/odom': 'nav_msgs/msg/Odometry', '/joint_states': 'sensor_msgs/msg/JointState',
             topic: kind}
    with Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {name: writer.add_connection(name, msgtype, typestore=typestore())
                       for name, msgtype in kinds.items()}
        for n, (log_ns, name, payload) in enumerate(messages):
            writer.write(connections[name], log_ns, payload)
            if n % every == 0:
                writer.write(connections[topic], log_ns, data)
    return bag


def test_copy_all_puts_every_input_topic_into_the_output(tmp_path):
    from sensor_msgs.msg import Image
    messages = motion(TALOS_MODEL, 20)
    image = serialize_message(Image(height=2, width=3, encoding='mono8', step=3,
                                    data=bytes(range(6))))
    bag = with_extra_topic(tmp_path / 'in', messages, '/camera/image', 'sensor_msgs/msg/Image',
                           image, every=10)
    assert wbk(bag, '-o', tmp_path / 'plain', '--urdf', robot_urdf(TALOS), '--quiet') == 0
    assert '/camera/image' not in read_bag(tmp_path / 'plain')
    assert wbk(bag, '-o', tmp_path / 'out', '--urdf', robot_urdf(TALOS), '--copy-all',
               '--quiet') == 0
    out, source = read_bag(tmp_path / 'out'), read_bag(bag)
    assert out['/camera/image'] == source['/camera/image'] and len(out['/camera/image']) == 3
    assert out['/joint_states'] == source['/joint_states']
    assert len(out['/wbk/link_poses']) == 20


def test_a_bag_without_a_summary_gets_a_progress_bar_by_bytes(tmp_path, monkeypatch):
    import sys
    from support.mcap_files import write_mcap
    from wbk_ros.bag.run import driver as bag_run, progress
    from wbk_ros.bag.cli import parse_args
    bag = write_mcap(tmp_path / 'cut.mcap', motion(TALOS_MODEL, 100),
                     robot_urdf(TALOS).read_text(), summary=False)
    monkeypatch.setattr(sys.stderr, 'isatty', lambda: True, raising=False)
    monkeypatch.setattr(progress, 'PROGRESS_MIN_BYTES', bag.stat().st_size)
    run = bag_run.BagRun.prepare(parse_args([str(bag), '-o', str(tmp_path / 'out')]))
    bar = run._progress()
    assert isinstance(bar, progress.ByteProgress)
    assert bar.bar.total == bag.stat().st_size and bar.bar.unit == 'B'
    bar.close()
    run.abandon()


def test_copy_all_with_tf_writes_one_tf_tree_and_says_the_input_one_is_left_out(
        tmp_path, capsys):
    from wbk_ros.bag.output.definitions import typestore
    messages = motion(TALOS_MODEL, 100)
    types = typestore().types
    header = types['std_msgs/msg/Header'](types['builtin_interfaces/msg/Time'](1, 0), 'odom')
    theirs = types['geometry_msgs/msg/TransformStamped'](
        header, 'base_link', types['geometry_msgs/msg/Transform'](
            types['geometry_msgs/msg/Vector3'](0.0, 0.0, 0.0),
            types['geometry_msgs/msg/Quaternion'](0.0, 0.0, 0.0, 1.0)))
    recorded = bytes(typestore().serialize_cdr(types['tf2_msgs/msg/TFMessage']([theirs]),
                                               'tf2_msgs/msg/TFMessage'))
    bag = with_extra_topic(tmp_path / 'in', messages, '/tf', 'tf2_msgs/msg/TFMessage', recorded,
                           every=4)
    assert wbk(bag, '-o', tmp_path / 'computed', '--urdf', robot_urdf(TALOS), '--quiet') == 0
    capsys.readouterr()
    assert wbk(bag, '-o', tmp_path / 'out', '--urdf', robot_urdf(TALOS), '--copy-all') == 0
    err = capsys.readouterr().err
    assert ("wbk_bag: the input's /tf and /tf_static are not copied: --tf writes the tree "
            '(--tf 0 copies them)') in err, err
    out = read_bag(tmp_path / 'out')
    assert out['/tf'] == read_bag(tmp_path / 'computed')['/tf']
    assert recorded not in [data for _, data in out['/tf']]
    assert wbk(bag, '-o', tmp_path / 'copied', '--urdf', robot_urdf(TALOS), '--copy-all',
               '--tf', '0', '--quiet') == 0
    expected = [recorded] * len(range(0, len(messages), 4))
    assert [data for _, data in read_bag(tmp_path / 'copied')['/tf']] == expected


def prefixed(bag, out, prefix: str):
    """Copy a bag with its wrench topics moved from /contacts/... to PREFIX/..."""
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer
    writer = Writer(out, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
    with Reader(bag) as reader, writer:
        connections = {}
        for connection in reader.connections:
            topic = connection.topic.replace('/contacts', prefix, 1)
            connections[connection.id] = writer.add_connection(
                topic, connection.msgtype, msgdef=connection.msgdef.data,
                rihs01=connection.digest)
        for connection, log_ns, data in reader.messages():
            writer.write(connections[connection.id], log_ns, data)
    return out


def test_wrench_topics_under_a_prefix_are_found_with_wrench_prefix_and_a_fallback_is_said(
        tmp_path, capsys, walking_bag):
    bag = prefixed(walking_bag, tmp_path / 'moved', '/ft')
    contacts = ('-p', 'contact_frames:=[l_sole, r_sole]')
    assert wbk(bag, '-o', tmp_path / 'fixed', *contacts) == 0
    err = capsys.readouterr().err
    assert ('contact_detection: fixed, though the bag has WrenchStamped topics /ft/l_sole/wrench, '
            '/ft/r_sole/wrench (not /contacts/l_sole/wrench, /contacts/r_sole/wrench: '
            '--wrench-prefix names where they are)') in err, err
    assert wbk(bag, '-o', tmp_path / 'wrench', *contacts, '--wrench-prefix', '/ft') == 0
    err = capsys.readouterr().err
    assert 'contact_detection: wrench (every contact frame has a wrench topic in the bag)' in err
    assert wbk(walking_bag, '-o', tmp_path / 'reference', *contacts, '--quiet') == 0
    states = [data for _, data in read_bag(tmp_path / 'wrench')['/wbk/contact_states']]
    assert states == [data for _, data in read_bag(tmp_path / 'reference')[
        '/wbk/contact_states']] and len(set(states)) > 1, 'the wrenches found, stance changes'


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_copied_inputs_keep_their_recorded_qos_and_a_custom_type_its_hash(tmp_path, storage):
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.metadata import Qos, QosDurability, QosHistory, QosLiveliness
    from rosbags.rosbag2.metadata import QosReliability, QosTime
    from wbk_ros.bag.output.definitions import typestore
    never = QosTime(0x7FFFFFFF, 0xFFFFFFFF)
    best_effort = Qos(QosHistory.KEEP_LAST, 10, QosReliability.BEST_EFFORT,
                      QosDurability.VOLATILE, never, never, QosLiveliness.AUTOMATIC, never, False)
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg('float64 voltage\n', 'my_robot_msgs/msg/Battery'))
    custom_hash = store.hash_rihs01('my_robot_msgs/msg/Battery')
    bag = tmp_path / 'in'
    plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
    with Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=plugin) as writer:
        connections = {
            '/odom': writer.add_connection('/odom', 'nav_msgs/msg/Odometry',
                                           typestore=typestore()),
            '/joint_states': writer.add_connection(
                '/joint_states', 'sensor_msgs/msg/JointState', typestore=typestore(),
                offered_qos_profiles=[best_effort]),
            '/robot/battery': writer.add_connection(
                '/robot/battery', 'my_robot_msgs/msg/Battery', msgdef='float64 voltage\n',
                rihs01=custom_hash)}
        for n, (log_ns, topic, data) in enumerate(motion(TALOS_MODEL, 20)):
            writer.write(connections[topic], log_ns, data)
            if n % 5 == 0:
                writer.write(connections['/robot/battery'], log_ns,
                             b'\x00\x01\x00\x00' + bytes(8))
    assert wbk(bag, '-o', tmp_path / 'out', '--urdf', robot_urdf(TALOS), '--copy-all',
               '--storage', storage, '--quiet') == 0
    with AnyReader([tmp_path / 'out']) as reader:
        by_topic = {connection.topic: connection for connection in reader.connections}
        assert by_topic['/joint_states'].ext.offered_qos_profiles == [best_effort]
        assert by_topic['/robot/battery'].digest == custom_hash
        assert sum(1 for _ in reader.messages(connections=[by_topic['/robot/battery']])) == 6
