# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""State assembly: by name, partial merges, continuous and mimic joints, odometry, rejections."""
import array
import math

import numpy as np
import pinocchio as pin
import pytest
from support.robots import fixture_urdf
from wbk_ros.core import (
    ConfigError,
    LengthMismatchError,
    NonFiniteError,
    NonUnitQuaternionError,
    OutOfRangeError,
    RobotModel,
    RobotState,
    ZeroQuaternionError,
)


@pytest.fixture
def model():
    return RobotModel.from_file(fixture_urdf('closed_form.urdf'))


def test_joints_by_name_in_any_order_and_continuous_as_cos_sin(model):
    state = RobotState(model)
    state.set_joints(['j_cont', 'j_rev', 'j_pri'], [0.7, -0.4, 0.25], [3.0, 1.0, 2.0])
    assert state.q[7:].tolist() == pytest.approx([-0.4, 0.25, math.cos(0.7), math.sin(0.7)])
    assert state.v[6:].tolist() == [1.0, 2.0, 3.0]
    assert state.joints_complete


@pytest.mark.parametrize('container', [list, tuple, lambda x: array.array('d', x), np.array])
def test_joint_values_are_taken_from_any_flat_sequence(model, container):
    state = RobotState(model)
    state.set_joints(('j_pri', 'j_cont', 'j_rev'), container([0.25, 0.7, -0.4]),
                     container([2.0, 3.0, 1.0]))
    assert state.q[7:].tolist() == pytest.approx([-0.4, 0.25, math.cos(0.7), math.sin(0.7)])
    assert state.v[6:].tolist() == [1.0, 2.0, 3.0]


def test_values_each_within_the_bound_are_taken_whatever_their_sum(model):
    state = RobotState(model)
    state.set_joints(('j_rev', 'j_pri', 'j_cont'), (9e11, -9e11, 0.0), (9e11, 9e11, -9e11))
    assert state.q[7:9].tolist() == [9e11, -9e11]
    assert state.v[6:].tolist() == [9e11, 9e11, -9e11]
    state.set_base([9e11, 9e11, 0], [0, 0, 0, 1], [9e11, 0, 0], [0, 0, 0])
    assert state.q[:2].tolist() == [9e11, 9e11] and state.v[0] == 9e11


def test_partial_updates_merge_and_report_missing_joints(model):
    state = RobotState(model)
    state.set_joints(['j_rev'], [0.5])
    assert state.missing_joints == ('j_pri', 'j_cont')
    update = state.set_joints(['j_pri', 'gripper'], [0.1, 9.0])
    assert update.unknown == ('gripper',)
    assert state.missing_joints == ('j_cont',)
    assert state.q[7] == 0.5 and state.q[8] == 0.1


def test_velocity_known_only_while_the_latest_message_of_every_joint_had_one(model):
    state = RobotState(model)
    state.set_base([0, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0])
    state.set_joints(['j_rev', 'j_pri', 'j_cont'], [0, 0, 0], [1, 1, 1])
    assert state.has_velocity
    state.set_joints(['j_pri'], [0.2])
    assert not state.has_velocity
    state.set_joints(['j_pri'], velocities=[0.5])
    assert state.has_velocity and state.v[7] == 0.5


def test_mimic_values_are_ignored():
    model = RobotModel.from_file(fixture_urdf('mimic_joint.urdf'))
    state = RobotState(model)
    update = state.set_joints(['wrist', 'leader', 'a_follower'], [0.1, 0.2, 99.0])
    assert update.mimic == ('a_follower',) and update.unknown == ()
    assert state.q[7:].tolist() == [0.1, 0.2]


def test_base_pose_and_body_twist_go_to_the_free_flyer_unchanged(model):
    state = RobotState(model)
    state.set_base([1, 2, 3], [0, 0, math.sin(0.2), math.cos(0.2)], [0.1, 0.2, 0.3],
                   [0.4, 0.5, 0.6])
    assert state.q[:7].tolist() == pytest.approx([1, 2, 3, 0, 0, math.sin(0.2), math.cos(0.2)])
    assert state.v[:6].tolist() == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]


def test_slightly_off_unit_quaternion_is_normalized(model):
    state = RobotState(model)
    state.set_base([0, 0, 0], [0, 0, 0, 1.0005], [0, 0, 0], [0, 0, 0])
    assert state.q[6] == pytest.approx(1.0, abs=1e-15)


def test_base_frame_pose_converts_to_the_root(model):
    """The imu frame is at (0.1, 0.2, 0.3) in base_link, yawed by +90 degrees."""
    state = RobotState(model, base_frame='imu')
    state.set_base([5, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0])
    # world_R_root = Rz(-90 deg); root origin = imu origin - world_R_root @ (0.1, 0.2, 0.3)
    offset = np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]]) @ [0.1, 0.2, 0.3]
    assert state.q[:3] == pytest.approx(np.array([5, 0, 0]) - offset)
    assert pin.Quaternion(state.q[6], *state.q[3:6]).toRotationMatrix() == pytest.approx(
        np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]]), abs=1e-15)


DOCUMENTED_REASON = {LengthMismatchError: 'length_mismatch', NonFiniteError: 'non_finite',
                     OutOfRangeError: 'out_of_range', ZeroQuaternionError: 'zero_quaternion',
                     NonUnitQuaternionError: 'non_unit_quaternion'}
"""The rejection counters the README lists, by the error that counts in them."""


@pytest.mark.parametrize('call, error', [
    (lambda s: s.set_joints(['j_rev', 'j_pri'], [1.0]), LengthMismatchError),
    (lambda s: s.set_joints(['j_rev'], [0.0], [1.0, 2.0]), LengthMismatchError),
    (lambda s: s.set_joints(['j_rev'], [math.nan]), NonFiniteError),
    (lambda s: s.set_joints(['j_rev'], [0.0], [math.inf]), NonFiniteError),
    (lambda s: s.set_base([0, 0, math.nan], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0]), NonFiniteError),
    (lambda s: s.set_base([0, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, -math.inf, 0]), NonFiniteError),
    (lambda s: s.set_joints(['j_rev'], [0.0], [1.5e308]), OutOfRangeError),
    (lambda s: s.set_joints(['j_rev'], [-2e12]), OutOfRangeError),
    (lambda s: s.set_joints(['j_rev'], np.zeros((1, 1))), LengthMismatchError),
    (lambda s: s.set_joints(('j_rev', 'j_pri'), (0.0, math.nan)), NonFiniteError),
    (lambda s: s.set_joints(('j_rev', 'j_pri'), (1e308, 1e308)), OutOfRangeError),
    (lambda s: s.set_base([0, 0, 1e13], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0]), OutOfRangeError),
    (lambda s: s.set_base([0, 0, 0], [0, 0, 0, 0], [0, 0, 0], [0, 0, 0]), ZeroQuaternionError),
    (lambda s: s.set_base([0, 0, 0], [0, 0, 0, 2], [0, 0, 0], [0, 0, 0]), NonUnitQuaternionError),
])
def test_bad_inputs_raise_their_specific_error_and_change_nothing(model, call, error):
    state = RobotState(model)
    before_q, before_v = state.q.copy(), state.v.copy()
    with pytest.raises(error) as raised:
        call(state)
    assert type(raised.value) is error
    assert raised.value.reason == DOCUMENTED_REASON[error]
    assert str(raised.value) and '\n' not in str(raised.value)
    assert np.array_equal(state.q, before_q) and np.array_equal(state.v, before_v)
    assert not state.base_known


def test_fixed_base_takes_no_odometry(model):
    fixed = RobotModel.from_file(fixture_urdf('closed_form.urdf'), floating_base=False)
    with pytest.raises(ConfigError, match='fixed base'):
        RobotState(fixed).set_base([0, 0, 0], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0])
