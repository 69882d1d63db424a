# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_bag: the node's bytes for the same inputs, damaged bags, refusals, report and CSV."""
import csv
from pathlib import Path
import sqlite3
import struct
import subprocess
import sys

from geometry_msgs.msg import PointStamped, PoseArray
import numpy as np
import pytest
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64MultiArray
from support.bag_files import motion, read_bag, write_bag
from support.harness import Harness, LATCHED
from support.robots import robot_urdf, SOLO12, TALOS
from wbk_ros.bag.cli import main as wbk_bag
from wbk_ros.core import RobotModel
from wbk_ros.demo.gait import STEP_PERIOD
from wbk_ros.demo.motion import MotionOptions
from wbk_ros.demo.record import record
from wbk_ros.pipeline.encode import outputs

ROBOTS = {'talos': (TALOS, ['left_sole_link', 'right_sole_link']),
          'solo12': (SOLO12, ['FL_FOOT', 'FR_FOOT', 'HL_FOOT', 'HR_FOOT'])}
TASKS = {'talos': ['gripper_left_base_link'], 'solo12': ['base_link']}
OPT_IN = {'publish_leg_odometry': True, 'publish_drift': True, 'publish_momentum': True}
"""Every output that is per update (markers go by the clock: steady in the node, log in a bag)."""
UPDATES = 120
PARAMS = """/**:
  ros__parameters:
    contact_frames: {contacts}
    contact_model: surface
"""


def output_types(contacts, tasks=()) -> dict:
    """Map the node's output topics to their message types (opt-in ones with `tasks`)."""
    opened = [*outputs.FIXED_OUTPUTS, *outputs.COM_OUTPUTS,
              *map(outputs.contact_twist, contacts)]
    if tasks:
        opened += [outputs.LEG_ODOMETRY, outputs.TASK_JACOBIAN, outputs.CONTACT_DRIFT,
                   outputs.TASK_DRIFT, outputs.ANGULAR_MOMENTUM,
                   outputs.CENTROIDAL_MOMENTUM_MATRIX, *map(outputs.task_pose, tasks),
                   *map(outputs.task_twist, tasks)]
    return {f'/wbk/{output.topic[2:]}': output.msg_type for output in opened}


LATCHED_TOPICS = {f'/wbk/{output.topic[2:]}' for output in outputs.FIXED_OUTPUTS
                  if output.latched}


def node_outputs(urdf: Path, contacts, messages, parameters: dict, tasks=()) -> dict:
    """Feed the messages to wbk_node in process, in order; return {topic: [bytes, ...]}."""
    h = Harness({'urdf_path': str(urdf), 'contact_frames': contacts, **parameters})
    try:
        received = {}
        for topic, msg_type in output_types(contacts, tasks).items():
            received[topic] = []
            qos = LATCHED if topic in LATCHED_TOPICS else QoSProfile(depth=10000)
            h.tester.create_subscription(msg_type, topic, received[topic].append, qos, raw=True)
        assert h.connected()
        inputs = {'/odom': (h.pub_odom, 'base'), '/joint_states': (h.pub_joints, 'joints')}
        for _, topic, data in messages:
            h.deliver(*inputs[topic][:1], data, inputs[topic][1])
        expected = sum(topic == '/joint_states' for _, topic, _ in messages)
        assert h.spin_until(lambda: len(received['/wbk/link_poses']) >= expected, timeout=10)
        h.spin_for(0.2)
        return received
    finally:
        h.close()


NODE_OUTPUTS: dict = {}
"""The node's outputs per robot: the same for either storage, so the node runs once."""


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
@pytest.mark.parametrize('robot', ['talos', 'solo12'])
def test_every_output_is_the_bytes_the_node_publishes(tmp_path, robot, storage):
    path, contacts = ROBOTS[robot]
    model = RobotModel.from_file(robot_urdf(path))
    messages = motion(model, UPDATES, seed=len(robot))
    bag = write_bag(tmp_path / 'in', messages, storage, urdf=robot_urdf(path).read_text())
    params = tmp_path / 'wbk.yaml'
    params.write_text(PARAMS.format(contacts='[' + ', '.join(contacts) + ']'))
    tasks = TASKS[robot]
    code = wbk_bag([str(bag), '-o', str(tmp_path / 'out'), '--params-file', str(params),
                    '-p', 'reference_frame:=LOCAL', '-p', 'publish_jacobians:=true',
                    '-p', f'task_frames:=[{tasks[0]}]',
                    *(arg for name in OPT_IN for arg in ('-p', f'{name}:=true')),
                    '--storage', storage, '--quiet'])
    assert code == 0
    out = read_bag(tmp_path / 'out')
    if robot not in NODE_OUTPUTS:
        NODE_OUTPUTS[robot] = node_outputs(robot_urdf(path), contacts, messages, {
            'contact_model': 'surface', 'reference_frame': 'LOCAL', 'publish_jacobians': True,
            'task_frames': tasks, **OPT_IN}, tasks)
    expected = NODE_OUTPUTS[robot]
    joint_log_times = [log_ns for log_ns, topic, _ in messages if topic == '/joint_states']
    for topic in output_types(contacts, tasks):
        assert [data for _, data in out[topic]] == expected[topic], topic
        if topic not in LATCHED_TOPICS:
            assert [log_ns for log_ns, _ in out[topic]] == joint_log_times, topic
    for topic in ('/joint_states', '/odom', '/robot_description'):
        copied = [(log_ns, data) for log_ns, t, data in messages if t == topic]
        assert topic in out and (topic == '/robot_description' or out[topic] == copied)


def talos_bag(tmp_path: Path, storage: str = 'mcap', count: int = 400, urdf: bool = True):
    model = RobotModel.from_file(robot_urdf(TALOS))
    return write_bag(tmp_path / f'in_{storage}', motion(model, count), storage,
                     urdf=robot_urdf(TALOS).read_text() if urdf else '')


def run(*args: str) -> int:
    return wbk_bag([*map(str, args), '--quiet'])


def test_no_copy_inputs_leaves_them_out(tmp_path):
    bag = talos_bag(tmp_path, count=20)
    assert run(bag, '-o', tmp_path / 'out', '--no-copy-inputs') == 0
    topics = read_bag(tmp_path / 'out')
    assert '/joint_states' not in topics and len(topics['/wbk/link_poses']) == 20


def test_truncated_mcap_exits_2_with_a_valid_partial_output(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=2000)  # several 1 MiB chunks: a cut loses the last one
    assert run(bag, '-o', tmp_path / 'full') == 0
    full = read_bag(tmp_path / 'full')['/wbk/link_poses']
    mcap = next(bag.glob('*.mcap'))
    data = mcap.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) * 6 // 10])
    assert run(cut, '-o', tmp_path / 'partial') == 2
    line = capsys.readouterr().err.strip()
    assert line.startswith('wbk_bag: stopped at cut.mcap after ') and '\n' not in line
    partial = read_bag(tmp_path / 'partial')['/wbk/link_poses']
    assert 0 < len(partial) < len(full)
    assert partial == full[:len(partial)]


def test_sqlite_bag_with_a_corrupted_row_exits_2_correct_up_to_it(tmp_path, capsys):
    bag = talos_bag(tmp_path, 'sqlite3', count=100)
    assert run(bag, '-o', tmp_path / 'full') == 0
    full = read_bag(tmp_path / 'full')['/wbk/link_poses']
    database = next(bag.glob('*.db3'))
    with sqlite3.connect(database) as connection:
        rows = connection.execute(
            'SELECT m.id FROM messages m JOIN topics t ON m.topic_id = t.id '
            "WHERE t.name = '/joint_states' ORDER BY m.timestamp").fetchall()
        connection.execute("UPDATE messages SET data = X'000100' WHERE id = ?", rows[60])
    assert run(bag, '-o', tmp_path / 'partial') == 2
    assert 'not whole CDR' in capsys.readouterr().err
    partial = read_bag(tmp_path / 'partial')['/wbk/link_poses']
    assert partial == full[:60]


def test_refusals_exit_1_in_one_line(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=10)
    cases = [
        ((bag, '-o', tmp_path / 'a', '--joint-states', '/nope'),
         'the bag has no joint_states topic "/nope"; it has: /joint_states '
         '(sensor_msgs/msg/JointState), /odom (nav_msgs/msg/Odometry), /robot_description'),
        ((talos_bag(tmp_path / 'b', count=10, urdf=False), '-o', tmp_path / 'b_out'),
         'no URDF: give --urdf'),
        ((bag, '-o', tmp_path / 'c', '--odom', '/joint_states'),
         'topic "/joint_states" holds sensor_msgs/msg/JointState, which wbk_bag cannot read as '
         'odom'),
        ((bag, '-o', tmp_path / 'd', '-p', 'publish_rate:=fast'),
         'parameter "publish_rate" must be a double, got str'),
        ((bag, '-o', tmp_path / 'e', '-p', 'contact_frames:=[nope]'),
         'parameter "contact_frames": contact frame "nope" not found'),
    ]
    for args, words in cases:
        assert run(*args) == 1, words
        err = capsys.readouterr().err.strip()
        assert words in err and '\n' not in err, err
    (tmp_path / 'exists').mkdir()
    assert run(bag, '-o', tmp_path / 'exists') == 1
    assert 'exists; pass --overwrite' in capsys.readouterr().err
    assert run(bag, '-o', tmp_path / 'exists', '--overwrite') == 0


def png_size(path: Path) -> tuple:
    header = path.read_bytes()[:24]
    assert header[:8] == b'\x89PNG\r\n\x1a\n'
    return struct.unpack('>II', header[16:24])


def test_report_png_has_a_panel_per_contact_and_csv_holds_the_bag_numbers(tmp_path, capsys):
    bag = talos_bag(tmp_path, count=200)
    contacts = ['left_sole_link', 'right_sole_link']
    assert wbk_bag([str(bag), '-o', str(tmp_path / 'out'), '-p',
                    'contact_frames:=[left_sole_link, right_sole_link]', '-p',
                    'slip_threshold:=0.2', '--report', str(tmp_path / 'r.png'),
                    '--csv', str(tmp_path / 'r.csv')]) == 0
    width, height = png_size(tmp_path / 'r.png')
    assert wbk_bag([str(bag), '-o', str(tmp_path / 'one'), '-p',
                    'contact_frames:=[left_sole_link]', '--report', str(tmp_path / 'one.png'),
                    '--quiet']) == 0
    one_width, one_height = png_size(tmp_path / 'one.png')
    panel = height - one_height
    assert width == one_width and panel > 0, 'a contact more is a panel more, as wide'
    assert height == (len(contacts) + 2) * panel, 'a panel per contact, CoM height and velocity'
    summary = capsys.readouterr().out.splitlines()
    assert [line.split(':')[0] for line in summary] == contacts
    out = read_bag(tmp_path / 'out')
    with open(tmp_path / 'r.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == len(out['/wbk/contact_residual']) == 200
    for row, (log_ns, residual), (_, com) in zip(rows, out['/wbk/contact_residual'],
                                                 out['/wbk/com']):
        values = deserialize_message(residual, Float64MultiArray).data.tolist()
        point = deserialize_message(com, PointStamped).point
        assert int(row['log_time_ns']) == log_ns
        assert [float(row[f'{c}.{a}']) for c in contacts for a in ('vx', 'vy', 'vz')] == values
        assert [float(row[f'com.{a}']) for a in 'xyz'] == [point.x, point.y, point.z]
    norms = np.linalg.norm(np.array([[float(row[f'{c}.{a}']) for a in ('vx', 'vy', 'vz')]
                                     for row in rows for c in contacts]), axis=1)
    assert summary[0].endswith('slip events') or 'slip events:' in summary[0]
    assert f'worst stance slip {norms.reshape(-1, 2)[:, 0].max():.3g} m/s' in summary[0]


def in_contact_s(summary: str) -> float:
    return float(summary.split('in contact ')[1].split(' s,')[0])


def test_the_walking_demo_slips_only_where_its_stance_sole_slides(tmp_path, capsys):
    bag = tmp_path / 'walk'
    record(bag, 3 * STEP_PERIOD, 200.0, MotionOptions(slip_step=2))
    summaries = {}
    for detection in ('fixed', 'wrench'):
        assert wbk_bag([str(bag), '-o', str(tmp_path / detection), '-p',
                        'contact_frames:=[l_sole, r_sole]', '-p',
                        f'contact_detection:={detection}', '--csv',
                        str(tmp_path / f'{detection}.csv')]) == 0
        summaries[detection] = capsys.readouterr().out.splitlines()
    fixed_left, fixed_right = summaries['fixed']
    left, right = summaries['wrench']
    assert ' 0 slip events' not in fixed_right
    assert in_contact_s(right) == pytest.approx(STEP_PERIOD, abs=0.01)
    assert in_contact_s(left) == pytest.approx(2 * STEP_PERIOD, abs=0.01)
    assert right.endswith(' 0 slip events') and ' 1 slip events: 1.6' in left
    with open(tmp_path / 'wrench.csv') as stream:
        rows = list(csv.DictReader(stream))
    seconds = (np.array([int(row['log_time_ns']) for row in rows]) - int(rows[0]['log_time_ns'])
               ) * 1e-9
    states = np.array([int(row['l_sole.state']) for row in rows])
    assert np.array_equal(states == 1, (seconds // STEP_PERIOD) % 2 == 0)
    out = read_bag(tmp_path / 'wrench')
    assert len(out['/wbk/contact_states']) == len(rows)


def test_help_documents_every_option():
    result = subprocess.run([str(Path(sys.executable).parent / 'wbk_bag'), '--help'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0
    for option in ('-o', '--params-file', '-p', '--urdf', '--joint-states', '--odom',
                   '--storage', '--report', '--csv', '--no-copy-inputs', '--overwrite',
                   '--quiet', '--namespace'):
        assert f' {option}' in result.stdout, option


def test_the_demo_records_a_bag_wbk_bag_reads(tmp_path):
    demo = str(Path(sys.executable).parent / 'wbk_demo')
    result = subprocess.run([demo, '--record', str(tmp_path / 'demo'), '--duration', '0.5'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert run(tmp_path / 'demo', '-o', tmp_path / 'out', '-p',
               'contact_frames:=[l_sole, r_sole]') == 0
    topics = read_bag(tmp_path / 'out')
    assert len(topics['/wbk/link_poses']) == len(topics['/joint_states']) == 250
    stance = [np.array(deserialize_message(data, Float64MultiArray).data) for _, data in
              topics['/wbk/contact_residual']]
    assert max(np.linalg.norm(row.reshape(2, 3), axis=1).min() for row in stance) < 1e-9


def test_publish_rate_ticks_in_log_time(tmp_path):
    bag = talos_bag(tmp_path, count=100)
    assert run(bag, '-o', tmp_path / 'out', '-p', 'publish_rate:=100') == 0
    topics = read_bag(tmp_path / 'out')
    ticks = [log_ns for log_ns, _ in topics['/wbk/link_poses']]
    first = topics['/robot_description'][0][0]  # ticks count from the bag's first record
    assert ticks == [first + 10_000_000 * i for i in range(1, len(ticks) + 1)]
    assert len(ticks) == 9
    for tick, (_, data) in zip(ticks, topics['/wbk/link_poses']):
        newest = max(log_ns for log_ns, _ in topics['/joint_states'] if log_ns <= tick)
        stamp = deserialize_message(data, PoseArray).header.stamp
        assert (stamp.sec, stamp.nanosec) == divmod(newest, 1_000_000_000)


def test_a_namespace_moves_inputs_and_outputs(tmp_path):
    model = RobotModel.from_file(robot_urdf(TALOS))
    messages = [(log_ns, '/robot1' + topic, data) for log_ns, topic, data in motion(model, 10)]
    bag = write_bag(tmp_path / 'in', messages, urdf=robot_urdf(TALOS).read_text(),
                    namespace='/robot1')
    assert run(bag, '-o', tmp_path / 'out', '--namespace', '/robot1') == 0
    topics = read_bag(tmp_path / 'out')
    assert len(topics['/robot1/wbk/link_poses']) == 10 and '/wbk/link_poses' not in topics
