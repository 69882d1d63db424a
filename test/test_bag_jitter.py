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
