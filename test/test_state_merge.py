# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The compiled merge of inputs into q and v (`_merge.c`) against numpy doing the same."""

import math
import struct

import numpy as np
import pytest

from support.robots import fixture_urdf, robot_urdf, TALOS
from wbk_ros.core import RobotModel, RobotState, StateError
from wbk_ros.core import state as state_module


def both_states(model: RobotModel, base_frame: str = None) -> tuple:
    return RobotState(model, base_frame), RobotState(model, base_frame)


def apply(state: RobotState, compiled: bool, method: str, *args):
    """Call `method` with or without the compiled helper; return the error class raised."""
    helper = state_module._merge
    state_module._merge = helper if compiled else None
    try:
        getattr(state, method)(*args)
        return None
    except StateError as error:
        return type(error)
    finally:
        state_module._merge = helper


def unaligned_view(values) -> memoryview:
    """Return float64 values as a reader gives them: a view of message bytes, 4 bytes in."""
    data = bytes(4) + struct.pack(f'<{len(values)}d', *values)
    return memoryview(data)[4:].cast('d') if len(values) else ()


def random_messages(names: tuple, rng, count: int) -> list:
    """Partial, reordered name lists; velocities sometimes absent; some values refused."""
    messages = []
    for i in range(count):
        chosen = list(rng.permutation(names)[:rng.integers(1, len(names) + 1)])
        positions = rng.uniform(-4.0, 4.0, len(chosen))
        velocities = rng.uniform(-2.0, 2.0, len(chosen)) if i % 3 else np.zeros(0)
        if i % 7 == 3:
            positions[rng.integers(len(chosen))] = (math.nan, math.inf, 2e12)[i % 3]
        if i % 11 == 5 and len(velocities):
            velocities[rng.integers(len(chosen))] = -math.inf
        kind = (np.asarray, lambda a: tuple(a.tolist()), unaligned_view)[i % 3]
        messages.append((tuple(chosen), kind(positions), kind(velocities)))
    return messages


@pytest.mark.parametrize('urdf', [fixture_urdf('closed_form.urdf'),
                                  fixture_urdf('continuous_mimics_revolute.urdf'),
                                  robot_urdf(TALOS)], ids=lambda path: path.stem)
def test_joint_messages_merge_alike_compiled_and_in_numpy(urdf):
    model = RobotModel.from_file(urdf)
    compiled, numpy_state = both_states(model)
    rng = np.random.default_rng(3)
    names = model.joint_names + tuple(model.mimic_joint_names) + ('not_a_joint',)
    refused = 0
    for names_, positions, velocities in random_messages(names, rng, 300):
        errors = [apply(state, flag, 'set_joints', names_, positions, velocities)
                  for state, flag in ((compiled, True), (numpy_state, False))]
        assert errors[0] == errors[1]
        refused += errors[0] is not None
        np.testing.assert_allclose(compiled.q, numpy_state.q, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(compiled.v, numpy_state.v)
        assert compiled.joints_complete == numpy_state.joints_complete
        assert compiled.joint_velocities_complete == numpy_state.joint_velocities_complete
    assert refused > 20


def test_a_refused_joint_message_changes_nothing():
    model = RobotModel.from_file(fixture_urdf('closed_form.urdf'))
    state = RobotState(model)
    state.set_joints(('j_rev', 'j_cont'), (0.3, 0.5), (1.0, 2.0))
    q, v = state.q.copy(), state.v.copy()
    with pytest.raises(StateError, match='velocity'):
        state.set_joints(('j_rev', 'j_cont'), (0.1, 0.2), (1.0, math.nan))
    np.testing.assert_array_equal(state.q, q)
    np.testing.assert_array_equal(state.v, v)
    cos_at = model.joint_slots['j_cont'].idx_q
    assert state.q[cos_at:cos_at + 2] == pytest.approx((math.cos(0.5), math.sin(0.5)), abs=1e-15)


@pytest.mark.parametrize('base_frame', [None, 'imu'])
def test_odometry_merges_alike_compiled_and_in_numpy(base_frame):
    model = RobotModel.from_file(fixture_urdf('closed_form.urdf'))
    compiled, numpy_state = both_states(model, base_frame)
    rng = np.random.default_rng(5)
    for i in range(200):
        quaternion = rng.normal(size=4)
        scale = (1.0, 1.0 + 5e-4, 1.0 + 2e-3, 1e-7)[i % 4]
        quaternion *= scale / np.linalg.norm(quaternion)
        pose = rng.uniform(-3, 3, 3).tolist()
        twist = rng.uniform(-1, 1, 6).tolist()
        if i % 9 == 4:
            twist[2] = math.nan
        if i % 2:
            method, args = 'set_base', (pose, quaternion.tolist(), twist[:3], twist[3:])
        else:
            method, args = 'set_base_values', (unaligned_view([*pose, *quaternion, *twist]),)
        errors = [apply(state, flag, method, *args)
                  for state, flag in ((compiled, True), (numpy_state, False))]
        assert errors[0] == errors[1]
        np.testing.assert_allclose(compiled.q, numpy_state.q, rtol=0, atol=1e-15)
        np.testing.assert_allclose(compiled.v, numpy_state.v, rtol=0, atol=1e-15)
