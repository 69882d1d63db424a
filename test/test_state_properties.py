# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Property-based: whatever a joint state or odometry holds, only rejection errors escape."""
from hypothesis import example, given, settings, strategies as st
import numpy as np
import pytest
from support.robots import fixture_urdf
from wbk_ros.core import RobotModel, RobotState, StateError, WholeBodyKinematics


MODEL = RobotModel.from_file(fixture_urdf('mimic_joint.urdf'))
CLOSED = RobotModel.from_file(fixture_urdf('closed_form.urdf'))
NAMES = st.sampled_from(list(CLOSED.joint_names) + ['imu_joint', 'unknown', ''])
FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
VECTOR = st.lists(FLOATS, min_size=0, max_size=6)


def assert_finite(state: RobotState) -> None:
    assert np.isfinite(state.q).all() and np.isfinite(state.v).all()
    assert np.linalg.norm(state.q[3:7]) == pytest.approx(1.0, abs=1e-12)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.lists(NAMES, max_size=5), VECTOR, VECTOR), max_size=6))
@example([(['j_rev', 'j_rev'], [], [0.0, 1.4980776123852633e+308])])
def test_joint_messages_only_raise_state_errors_and_keep_state_finite(messages):
    state = RobotState(CLOSED)
    kinematics = WholeBodyKinematics(CLOSED, contact_frames=['tip'])
    for names, positions, velocities in messages:
        try:
            state.set_joints(names, positions, velocities)
        except StateError:
            pass
        assert_finite(state)
        k = kinematics.update(state.q, state.v)
        assert np.isfinite(k.link_poses()).all() and np.isfinite(k.contact_residual()).all()


@settings(max_examples=300, deadline=None)
@given(st.lists(FLOATS, min_size=3, max_size=3), st.lists(FLOATS, min_size=4, max_size=4),
       st.lists(FLOATS, min_size=3, max_size=3), st.lists(FLOATS, min_size=3, max_size=3),
       st.sampled_from([None, 'imu']))
def test_odometry_only_raises_state_errors_and_keeps_state_finite(position, orientation, linear,
                                                                  angular, base_frame):
    state = RobotState(CLOSED, base_frame)
    try:
        state.set_base(position, orientation, linear, angular)
    except StateError:
        assert not state.base_known
    assert_finite(state)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from(['wrist', 'leader', 'a_follower', 'x']), max_size=4),
       st.lists(st.floats(-10, 10), max_size=4))
def test_mimic_models_take_anything_by_name(names, positions):
    state = RobotState(MODEL)
    try:
        state.set_joints(names, positions)
    except StateError:
        pass
    assert_finite(state)
