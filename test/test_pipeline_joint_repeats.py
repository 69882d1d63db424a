# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Inputs laid out like their stream's last message, taken in one compiled call: same result."""
import logging

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from support.messages import joint_state, odometry
from support.recording_sink import RecordingSink
from support.robots import DEMO_URDF
from wbk_ros.core import RobotModel, RobotState, state as state_module
from wbk_ros.pipeline.config.parameters import config_from_values
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor
from wbk_ros.wire.inputs import JointStateReader

MODEL = RobotModel.from_file(DEMO_URDF)
LEGS = [n for n in MODEL.joint_names if n.startswith(('l_', 'r_'))]
UPPER = [n for n in MODEL.joint_names if n not in LEGS]
POSE = [0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]
KINDS = ('legs', 'upper', 'late', 'zero', 'nan', 'no velocity', 'frame', 'extra', 'renamed',
         'jump')
WEIGHTS = (0.4, 0.26, 0.05, 0.03, 0.04, 0.04, 0.05, 0.05, 0.04, 0.04)


class CountingMerge:
    """The compiled merge module, counting the messages its repeat call took."""

    def __init__(self, module):
        self.module, self.taken, self.tried, self.bases = module, 0, 0, 0

    def __getattr__(self, name):
        return getattr(self.module, name)

    def repeat(self, *args):
        taken = self.module.repeat(*args)
        self.tried += 1
        self.taken += taken is not None
        return taken

    def repeat_root(self, *args):
        taken = self.module.repeat_root(*args)
        self.bases += taken is not None
        return taken


def processor(repeats: bool) -> InputProcessor:
    p = InputProcessor(config_from_values({'contact_frames': ['l_sole', 'r_sole']}),
                       RecordingSink(), lambda: 7_000_000_000,
                       ThrottledLog(logging.getLogger('test')), timed=False)
    p.use_model(MODEL)
    if not repeats:
        p.state.repeat_taker = lambda names, layout: None
        p.state.base_taker = lambda layout: None
    return p


def message(kind: str, t: float, rng: np.random.Generator) -> bytes:
    """Return a joint state of one of the two streams at about `t`, as `kind` says."""
    names = list(UPPER if kind in ('upper', 'no velocity') else LEGS)
    positions = rng.uniform(-1, 1, len(names))
    velocities = rng.uniform(-2, 2, len(names))
    at = {'upper': t - 0.002, 'late': t - 0.0105, 'zero': 0.0}.get(kind, t)
    if kind == 'nan':
        positions[len(names) // 2] = np.nan
    if kind == 'renamed':
        which = int(rng.choice([0, -1]))
        names[which] = names[which][:-1] + '_'
    if kind == 'extra':
        names.append('gripper_not_in_the_urdf')
        positions, velocities = np.append(positions, 0.3), np.append(velocities, 0.0)
    msg = joint_state(names, positions, () if kind == 'no velocity' else velocities, at)
    if kind == 'frame':
        msg.header.frame_id = 'f' * int(rng.integers(1, 9))
    return serialize_message(msg)


ODOMETRY_KINDS = ('steady', 'zero', 'nan', 'child', 'frame', 'non-unit')
ODOMETRY_WEIGHTS = (0.75, 0.05, 0.05, 0.05, 0.05, 0.05)


def base_odometry(kind: str, t: float, rng: np.random.Generator) -> bytes:
    """Return odometry of the base at `t`, as `kind` says."""
    pose, twist = list(POSE), list(rng.uniform(-1, 1, 6))
    pose[0] = float(rng.uniform(-1, 1))
    if kind == 'nan':
        twist[2] = float('nan')
    if kind == 'non-unit':
        pose[6] = 1.5
    msg = odometry(pose, twist, 'torso' if kind == 'child' else 'base_link',
                   0.0 if kind == 'zero' else t, 'map' if kind == 'frame' else 'odom')
    return serialize_message(msg)


@pytest.fixture
def counting(monkeypatch):
    merge = CountingMerge(state_module._merge)
    monkeypatch.setattr(state_module, '_merge', merge)
    return merge


def test_repeats_give_the_outputs_state_and_counts_of_the_long_way(counting):
    taking, reference = processor(repeats=True), processor(repeats=False)
    rng = np.random.default_rng(7)
    t = 1000.0
    for step in range(800):
        t += 0.001
        kind = str(rng.choice(KINDS, p=WEIGHTS))
        if kind == 'jump':
            t -= 10.0
        data = message(kind, t, rng)
        both = (taking, reference)
        if step % 2 == 0:
            odom = base_odometry(str(rng.choice(ODOMETRY_KINDS, p=ODOMETRY_WEIGHTS)), t, rng)
            for p in both:
                p.on_odometry(odom, step)
            assert taking.odom_stamp_ns == reference.odom_stamp_ns, step
            assert taking.state.base_known == reference.state.base_known, step
        for p in both:
            p.on_joint_state(data, step)
        assert np.array_equal(taking.state.q, reference.state.q, equal_nan=True), (step, kind)
        assert np.array_equal(taking.state.v, reference.state.v, equal_nan=True), (step, kind)
    assert taking.sink.sent == reference.sink.sent
    assert taking.health.rejected == reference.health.rejected
    assert taking.health.events == reference.health.events
    assert taking.health.unknown_names == reference.health.unknown_names
    assert taking.state.missing_joints == reference.state.missing_joints == ()
    for reason in ('out_of_order', 'zero_stamp', 'time_jump_back'):
        assert taking.health.events[reason] > 0, reason
    assert {'non_finite', 'non_unit_quaternion', 'wrong_child_frame'} <= set(
        taking.health.rejected)
    assert taking.odom_frame == reference.odom_frame
    assert counting.taken > 300, "most messages repeat their stream's layout"
    assert counting.tried > counting.taken
    assert counting.bases > 200, 'most odometry repeats the last layout'


def test_a_message_without_velocities_stops_the_repeats_until_the_velocities_are_known(
        counting):
    p, reference = processor(repeats=True), processor(repeats=False)
    for each in (p, reference):
        each.on_odometry(serialize_message(odometry(POSE, [0] * 6, 'base_link', 1.0)), 0)
    rng = np.random.default_rng(1)
    kinds = ['legs', 'upper', 'legs', 'upper', 'legs', 'no velocity', 'legs', 'upper', 'legs',
             'upper']
    taken_while_unknown = 0
    for i, kind in enumerate(kinds):
        data, before = message(kind, 1.0 + 0.01 * i, rng), counting.taken
        unknown = not p.state.joint_velocities_complete
        p.on_joint_state(data, 0)
        reference.on_joint_state(data, 0)
        if unknown:
            taken_while_unknown += counting.taken - before
        assert p.state.has_velocity == reference.state.has_velocity, i
        assert np.array_equal(p.state.q, reference.state.q), i
        assert np.array_equal(p.state.v, reference.state.v), i
        assert p.sink.sent == reference.sink.sent, i
    assert taken_while_unknown == 0, 'a message was taken while a joint velocity was unknown'
    assert counting.taken > 0, 'the repeats resume once every velocity is known'


def test_the_state_offers_a_taker_once_every_joint_is_known_and_it_merges_as_set_joints():
    state, reference, reader = RobotState(MODEL), RobotState(MODEL), JointStateReader()
    rng = np.random.default_rng(3)

    def take_long_way(target, data):
        msg = reader.read(data)
        target.set_joints(msg.names, msg.positions, msg.velocities)
        return msg.names

    legs = take_long_way(state, message('legs', 1.0, rng))
    assert state.repeat_taker(legs, reader.repeat_layout()) is None, 'upper joints unknown'
    take_long_way(state, message('upper', 1.0, rng))
    legs = take_long_way(state, message('legs', 1.001, rng))
    take = state.repeat_taker(legs, reader.repeat_layout())
    reference.q[:], reference.v[:] = state.q, state.v
    data = message('legs', 1.002, rng)
    assert take(data, 1_002_000_001) is None and np.array_equal(state.q, reference.q)
    assert take(data, 1_002_000_000) == ((1, 2_000_000), 1_002_000_000)
    take_long_way(reference, data)
    assert np.array_equal(state.q, reference.q) and np.array_equal(state.v, reference.v)
    assert take(message('upper', 1.003, rng), 0) is None
    assert take(message('frame', 1.003, rng), 0) is None
