# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The processor's events, in order, and wbk_bag taking its updates and damage from them."""
import logging
import sqlite3

from rclpy.serialization import serialize_message
from support.bag_files import motion, read_bag, write_bag
from support.messages import joint_state, odometry
from support.recording_sink import RecordingSink
from support.robots import DEMO_URDF, robot_urdf, TALOS
from wbk_ros.bag.cli import parse_args
from wbk_ros.bag.run.driver import BagRun
from wbk_ros.bag.run.events import RunEvents
from wbk_ros.core import RobotModel
from wbk_ros.pipeline.config.parameters import config_from_values
from wbk_ros.pipeline.ingest.events import ProcessorListener
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor

MODEL = RobotModel.from_file(DEMO_URDF)
POSE = [0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]


class Recorder(ProcessorListener):
    """Keeps every event as a tuple: kind, then what identifies it."""

    def __init__(self):
        self.events = []

    def on_model(self, model):
        self.events.append(('model', model.name))

    def on_base(self, stamp_ns):
        self.events.append(('base', stamp_ns))

    def on_joints(self, stamp_ns):
        self.events.append(('joints', stamp_ns))

    def on_update(self, result):
        self.events.append(('update', result.stamp, result.contact_states))

    def on_rejection(self, reason, text):
        self.events.append(('rejection', reason))

    def on_time_jump(self, stamp_ns):
        self.events.append(('time_jump', stamp_ns))


def joints(at: float, positions=None) -> bytes:
    names = MODEL.joint_names
    return serialize_message(joint_state(names, positions or [0.1] * len(names),
                                         [0.0] * len(names), at))


def test_a_short_input_sequence_tells_its_events_in_order():
    sink, recorder = RecordingSink(), Recorder()
    p = InputProcessor(config_from_values({'contact_frames': ['l_sole', 'r_sole']}), sink,
                       lambda: 0, ThrottledLog(logging.getLogger('test')))
    p.add_listener(recorder)
    p.on_description(DEMO_URDF.read_text())
    p.on_odometry(serialize_message(odometry(POSE, [0.0] * 6, 'base_link', 2.0)), 0)
    p.on_joint_state(joints(2.0), 0)
    p.on_joint_state(joints(2.001, [float('nan')] * len(MODEL.joint_names)), 0)
    p.on_joint_state(joints(1.0), 0)
    p.on_description(DEMO_URDF.read_text().replace('name="wbk_demo_humanoid"', 'name="twin"', 1))
    assert recorder.events == [
        ('model', 'wbk_demo_humanoid'),
        ('base', 2_000_000_000),
        ('joints', 2_000_000_000),
        ('update', (2, 0), (1, 1)),
        ('rejection', 'non_finite'),
        ('time_jump', 1_000_000_000),
        ('joints', 1_000_000_000),
        ('model', 'twin'),
    ]
    assert len(sink.payloads('~/link_poses')) == 1


def test_wbk_bag_counts_updates_and_stops_at_damage_from_the_events(tmp_path):
    model = RobotModel.from_file(robot_urdf(TALOS))
    bag = write_bag(tmp_path / 'in', motion(model, 50), 'sqlite3',
                    urdf=robot_urdf(TALOS).read_text())
    with sqlite3.connect(next(bag.glob('*.db3'))) as connection:
        rows = connection.execute(
            'SELECT m.id FROM messages m JOIN topics t ON m.topic_id = t.id '
            "WHERE t.name = '/joint_states' ORDER BY m.timestamp").fetchall()
        connection.execute("UPDATE messages SET data = X'000100' WHERE id = ?", rows[30])
    run = BagRun.prepare(parse_args([str(bag), '-o', str(tmp_path / 'out'), '--quiet']))
    assert run.events in run.processor.listeners
    damage = run.process()
    run.finish()
    assert damage is not None and 'not whole CDR' in damage.reason
    assert run.events.updates == 30 == len(read_bag(tmp_path / 'out')['/wbk/link_poses'])


def test_only_a_malformed_message_is_damage_to_a_bag():
    events = RunEvents(None, 3)
    events.on_rejection('non_finite', 'joint state refused: NaN')
    assert not events.damaged
    events.on_rejection('malformed', 'joint state refused: message ends at byte 3')
    assert events.damaged
