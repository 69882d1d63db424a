# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The lesson's recursion (support.lesson_recursion) against the core on Talos."""
import numpy as np
import pinocchio as pin
import pytest
from support.kinematics_reference import random_state
from support.lesson_recursion import Tree
from support.robots import robot_urdf, TALOS
from wbk_ros.core import RobotState, WholeBodyKinematics


@pytest.fixture(scope='module')
def tree():
    return Tree(robot_urdf(TALOS).read_text())


def test_poses_and_jacobians_agree_with_the_lesson_recursion(talos, tree):
    q, v = random_state(talos, np.random.default_rng(11))
    base = pin.XYZQUATToSE3(q[:7])
    angles = {name: q[slot.idx_q] for name, slot in talos.joint_slots.items()}
    column_of = {name: slot.idx_v for name, slot in talos.joint_slots.items()}
    state = RobotState(talos)
    state.set_base(q[:3], q[3:7], v[:3], v[3:6])
    state.set_joints(list(angles), list(angles.values()))
    np.testing.assert_allclose(state.q, q, atol=1e-15)
    k = WholeBodyKinematics(talos).update(state.q)
    pose = tree.world(base.rotation, base.translation, angles)
    poses = k.link_poses()
    worst_pose = worst_jacobian = 0.0
    for row, link in enumerate(talos.link_names):
        rotation, position = pose[link]
        mine = pin.XYZQUATToSE3(poses[row])
        worst_pose = max(worst_pose, np.abs(mine.translation - position).max(),
                         np.abs(mine.rotation - rotation).max())
        expected = tree.jacobian(link, pose, base.rotation, base.translation, column_of, talos.nv)
        got = k.frame_jacobian(link, 'LOCAL_WORLD_ALIGNED')
        worst_jacobian = max(worst_jacobian, np.abs(got - expected).max())
    assert worst_pose < 1e-9
    assert worst_jacobian < 1e-9
    assert not np.allclose(k.frame_jacobian('left_sole_link')[:, :6], np.eye(6))
