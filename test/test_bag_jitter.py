# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Recorder jitter: joint states logged a little out of their stamps' order lose nothing."""
import numpy as np
from support.bag_files import motion, read_bag, write_bag
from support.robots import robot_urdf, TALOS
from test_bag import run
from test_pipeline_processor import joints, odom, poses, processor
from wbk_ros.core import RobotModel

MODEL = RobotModel.from_file(robot_urdf(TALOS))


def test_joint_states_logged_with_2_ms_jitter_give_every_update(tmp_path):
    messages = motion(MODEL, 1000)
    rng = np.random.default_rng(0)
    jittered = [(log_ns + (int(rng.integers(-2_000_000, 2_000_001))
                           if topic == '/joint_states' else 0), topic, data)
                for log_ns, topic, data in messages]
    jittered.sort(key=lambda message: message[0])
    urdf = robot_urdf(TALOS).read_text()
    assert run(write_bag(tmp_path / 'steady', messages, urdf=urdf), '-o', tmp_path / 'a') == 0
    assert run(write_bag(tmp_path / 'jitter', jittered, urdf=urdf), '-o', tmp_path / 'b') == 0
    steady = len(read_bag(tmp_path / 'a')['/wbk/link_poses'])
    taken = len(read_bag(tmp_path / 'b')['/wbk/link_poses'])
    assert steady == taken == 1000, taken


def test_live_a_slightly_late_joint_state_is_skipped_and_counted_not_a_time_jump():
    p, sink = processor(odom_timeout=0.1)
    p.on_odometry(odom(1.0), 0)
    p.on_joint_state(joints(p.model.joint_names, 1.002), 0)
    p.on_joint_state(joints(p.model.joint_names, 1.001), 0)
    assert p.health.events['out_of_order'] == 1 and p.health.events['time_jump_back'] == 0
    assert p.state.base_known and len(poses(sink)) == 1
    p.on_joint_state(joints(p.model.joint_names, 1.003), 0)
    assert len(poses(sink)) == 2
    p.on_joint_state(joints(p.model.joint_names, 0.5), 0)
    assert p.health.events['time_jump_back'] == 1


def test_two_publishers_stamped_apart_are_each_put_in_order_by_itself(tmp_path):
    from rclpy.serialization import serialize_message
    from support.messages import joint_state
    from support.recording_sink import RecordingSink
    from wbk_ros.pipeline.config.parameters import config_from_values
    from wbk_ros.pipeline.ingest.logs import ThrottledLog
    from wbk_ros.pipeline.ingest.processor import InputProcessor
    import logging
    model, rng = MODEL, np.random.default_rng(2)
    names = list(model.joint_names)
    legs, arms = names[:12], names[12:]
    messages = []
    for i in range(300):
        t = 100.0 + 0.01 * i
        log_ns = int(round(t * 1e9))
        if i % 2 == 0:
            messages.append((log_ns - 10, '/odom', odom(t - 0.0001)))
        values = rng.uniform(-0.3, 0.3, len(names))
        messages.append((log_ns, '/joint_states', serialize_message(joint_state(
            legs, values[:12], [0.0] * 12, t))))
        jitter = int(rng.integers(-500_000, 500_000))
        messages.append((log_ns + 1_000_000 + jitter, '/joint_states', serialize_message(
            joint_state(arms, values[12:], [0.0] * len(arms), t - 0.02))))
    messages.sort(key=lambda message: message[0])
    urdf = robot_urdf(TALOS).read_text()
    assert run(write_bag(tmp_path / 'in', messages, urdf=urdf), '-o', tmp_path / 'out',
               '--tf', '0') == 0
    out = [data for _, data in read_bag(tmp_path / 'out')['/wbk/link_poses']]
    sink = RecordingSink()
    live = InputProcessor(config_from_values({}), sink, lambda: 0,
                          ThrottledLog(logging.getLogger('test')), timed=False)
    live.use_model(model)
    for log_ns, topic, data in messages:
        sink.at(log_ns)
        (live.on_joint_state if topic == '/joint_states' else live.on_odometry)(data, log_ns)
    expected = sink.payloads('~/link_poses')
    assert live.health.events['out_of_order'] == 0
    assert len(out) == len(expected) == 599
    assert out == expected, 'processed as the node processes them, in recorded order'
