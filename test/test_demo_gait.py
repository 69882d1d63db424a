# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo gait keeps its stance sole planted: pose fixed, and J_c v = 0 through the core."""
import numpy as np
import pinocchio as pin
from support.robots import DEMO_URDF
from wbk_ros.core import RobotModel, RobotState, WholeBodyKinematics
from wbk_ros.demo.gait import STEP_PERIOD, SteppingGait


def test_stance_sole_stays_put_and_the_swing_sole_moves():
    model = RobotModel.from_file(DEMO_URDF)
    gait = SteppingGait(model)
    state = RobotState(model)
    wbk = WholeBodyKinematics(model, contact_frames=['l_sole', 'r_sole'])
    sole_row = model.link_names.index('l_sole')
    start = None
    swing_peak = 0.0
    for t in np.linspace(0.0, STEP_PERIOD, 41, endpoint=False):
        sample = gait.sample(t)
        assert sample.stance == 'l'
        state.set_base(sample.base_pose[:3], sample.base_pose[3:], sample.base_twist[:3],
                       sample.base_twist[3:])
        state.set_joints(gait.joint_names, sample.joint_positions, sample.joint_velocities)
        k = wbk.update(state.q, state.v)
        left, right = k.contact_residual().reshape(2, 3)
        assert np.linalg.norm(left) < 1e-12
        swing_peak = max(swing_peak, np.linalg.norm(right))
        pose = k.link_poses()[sole_row].copy()
        start = pose if start is None else start
        assert np.abs(pose - start).max() < 1e-12
    assert swing_peak > 0.05


def test_base_twist_is_the_derivative_of_the_base_pose():
    gait = SteppingGait(RobotModel.from_file(DEMO_URDF))
    t, dt = 0.3, 1e-6
    before, after = gait.sample(t - dt), gait.sample(t + dt)
    motion = pin.log6(pin.XYZQUATToSE3(before.base_pose).inverse()
                      * pin.XYZQUATToSE3(after.base_pose)).vector / (2 * dt)
    np.testing.assert_allclose(motion, gait.sample(t).base_twist, atol=1e-6)
    assert np.linalg.norm(motion) > 0.01
