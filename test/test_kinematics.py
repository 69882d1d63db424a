# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Kinematics against closed forms and finite differences of forward kinematics."""
import math

import numpy as np
import pinocchio as pin
import pytest
from support.kinematics_reference import EPS, expected_twists, random_state
from support.robots import fixture_urdf
from wbk_ros.core import (
    FrameError,
    RobotModel,
    RobotState,
    StaleKinematicsError,
    VelocityUnknownError,
    WholeBodyKinematics,
)


def rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_y(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


class TestClosedForm:
    """closed_form.urdf: base yaw psi at p_b; j_rev about z, j_pri along x, j_cont about y."""

    psi, p_b = 0.3, np.array([0.5, -0.2, 0.1])
    th1, d, th3 = 0.4, 0.25, -0.7

    @pytest.fixture
    def kin(self):
        model = RobotModel.from_file(fixture_urdf('closed_form.urdf'))
        state = RobotState(model)
        state.set_base(self.p_b, [0, 0, math.sin(self.psi / 2), math.cos(self.psi / 2)],
                       [0, 0, 0], [0, 0, 0])
        state.set_joints(['j_rev', 'j_pri', 'j_cont'], [self.th1, self.d, self.th3], [0, 0, 0])
        wbk = WholeBodyKinematics(model, contact_frames=['tip'])
        return model, wbk.update(state.q, state.v)

    def hand(self):
        r1 = rot_z(self.psi + self.th1)
        p1 = self.p_b + np.array([0, 0, 1.0])
        p2 = p1 + r1 @ [1 + self.d, 0, 0]
        p3 = p2 + np.array([0, 0, 0.5])
        r3 = r1 @ rot_y(self.th3)
        tip = p3 + r3 @ [0.2, 0, 0]
        return r1, p1, p3, r3, tip

    def test_link_poses(self, kin):
        model, k = kin
        r1, p1, p3, r3, tip = self.hand()
        poses = k.link_poses()
        row = model.link_names.index('tip')
        assert poses[row, :3] == pytest.approx(tip, abs=1e-14)
        rotation = pin.Quaternion(poses[row, 6], *poses[row, 3:6]).toRotationMatrix()
        assert rotation == pytest.approx(r3, abs=1e-14)
        assert poses[model.link_names.index('link3'), :3] == pytest.approx(p3, abs=1e-14)

    def test_jacobian_columns_local_world_aligned(self, kin):
        model, k = kin
        r1, p1, p3, r3, tip = self.hand()
        r_b, z, y_axis = rot_z(self.psi), np.array([0, 0, 1.0]), r1 @ [0, 1.0, 0]
        columns = [np.concatenate([r_b[:, i], np.zeros(3)]) for i in range(3)]
        columns += [np.concatenate([np.cross(r_b[:, i], tip - self.p_b), r_b[:, i]])
                    for i in range(3)]
        columns += [np.concatenate([np.cross(z, tip - p1), z]),
                    np.concatenate([r1[:, 0], np.zeros(3)]),
                    np.concatenate([np.cross(y_axis, tip - p3), y_axis])]
        assert k.frame_jacobian('tip') == pytest.approx(np.array(columns).T, abs=1e-14)
        assert k.contact_jacobian() == pytest.approx(np.array(columns).T[:3], abs=1e-14)


@pytest.mark.parametrize('robot, contacts', [
    ('talos', ['left_sole_link', 'right_sole_link', 'gripper_left_fingertip_1_link']),
    ('solo12', ['FL_FOOT', 'FR_FOOT', 'HL_FOOT', 'HR_FOOT']),
])
def test_jacobians_and_residuals_match_finite_differences(robot, contacts, request):
    model = request.getfixturevalue(robot)
    rng = np.random.default_rng(7)
    for _ in range(2):
        q, v = random_state(model, rng)
        for frame_name in ('LOCAL', 'LOCAL_WORLD_ALIGNED', 'WORLD'):
            wbk = WholeBodyKinematics(model, contact_frames=contacts, contact_model='surface',
                                      reference_frame=frame_name)
            k = wbk.update(q, v)
            residual = k.contact_residual().reshape(len(contacts), 6)
            for c, contact in enumerate(contacts):
                jacobian = k.frame_jacobian(contact, frame_name)
                for column in range(model.nv):
                    direction = np.eye(model.nv)[column]
                    expected = expected_twists(model, q, direction, contact)[frame_name]
                    np.testing.assert_allclose(jacobian[:, column], expected, atol=1e-6)
                expected = expected_twists(model, q, v, contact)[frame_name]
                np.testing.assert_allclose(residual[c], expected, atol=1e-6)


def test_mimic_jacobian_matches_finite_differences():
    model = RobotModel.from_file(fixture_urdf('mimic_joint.urdf'))
    q, v = random_state(model, np.random.default_rng(3))
    k = WholeBodyKinematics(model).update(q, v)
    jacobian = k.frame_jacobian('finger_a', 'LOCAL')
    for column in range(model.nv):
        expected = expected_twists(model, q, np.eye(model.nv)[column], 'finger_a')['LOCAL']
        np.testing.assert_allclose(jacobian[:, column], expected, atol=1e-7)


class TestOdometryConvention:
    """The twist is in the base frame: a yaw rate with a lever arm gives omega x r."""

    @pytest.fixture
    def model(self):
        return RobotModel.from_file(fixture_urdf('closed_form.urdf'))

    def test_pure_yaw_rate_gives_omega_cross_r(self, model):
        psi, omega = 0.8, 0.5
        state = RobotState(model)
        state.set_base([1, 2, 0], [0, 0, math.sin(psi / 2), math.cos(psi / 2)], [0, 0, 0],
                       [0, 0, omega])
        state.set_joints(['j_rev', 'j_pri', 'j_cont'], [0, 0, 0], [0, 0, 0])
        k = WholeBodyKinematics(model, contact_frames=['tip']).update(state.q, state.v)
        lever = rot_z(psi) @ [1.2, 0, 1.5]
        assert k.contact_residual() == pytest.approx(np.cross([0, 0, omega], lever), abs=1e-15)

    def test_body_linear_velocity_is_rotated_into_the_world(self, model):
        psi = 0.8
        state = RobotState(model)
        state.set_base([0, 0, 0], [0, 0, math.sin(psi / 2), math.cos(psi / 2)], [1, 0, 0],
                       [0, 0, 0])
        state.set_joints(['j_rev', 'j_pri', 'j_cont'], [0, 0, 0], [0, 0, 0])
        k = WholeBodyKinematics(model, contact_frames=['tip']).update(state.q, state.v)
        assert k.contact_residual() == pytest.approx([math.cos(psi), math.sin(psi), 0])

    def test_twist_of_a_non_root_base_frame(self, model):
        state = RobotState(model, base_frame='imu')
        pose = pin.SE3(pin.rpy.rpyToMatrix(0.1, -0.2, 0.3), np.array([1.0, 2.0, 3.0]))
        twist = np.array([0.3, -0.1, 0.2, 0.05, 0.4, -0.3])
        xyzquat = pin.SE3ToXYZQUAT(pose)
        state.set_base(xyzquat[:3], xyzquat[3:], twist[:3], twist[3:])
        state.set_joints(['j_rev', 'j_pri', 'j_cont'], [0.2, 0.1, 0.3], [0.5, 0.5, 0.5])
        k = WholeBodyKinematics(model).update(state.q, state.v)
        assert k.frame_placement('imu').isApprox(pose, 1e-12)
        assert k.frame_jacobian('imu', 'LOCAL') @ state.v == pytest.approx(twist, abs=1e-12)


@pytest.mark.parametrize('first', [
    'nonlinear_effects', 'centroidal_momentum', 'centroidal_momentum_matrix', 'contact_drift',
    'contact_jacobian', 'com', 'link_poses', 'task_velocities',
])
def test_contact_twists_are_read_whatever_is_asked_first(talos, first):
    """The twists are read on request: a query run before them leaves them as they were."""
    contacts = ['left_sole_link', 'gripper_left_fingertip_1_link']
    wbk = WholeBodyKinematics(talos, contact_frames=contacts, task_frames=['arm_right_7_link'],
                              second_order=first == 'contact_drift')
    rng = np.random.default_rng(21)
    for _ in range(2):
        q, v = random_state(talos, rng)
        k = wbk.update(q, v)
        getattr(k, first)()
        for row, contact in zip(k.contact_velocities(), contacts):
            expected = expected_twists(talos, q, v, contact)['LOCAL_WORLD_ALIGNED']
            np.testing.assert_allclose(row, expected, atol=1e-6)
        np.testing.assert_array_equal(k.contact_residual(), k.contact_velocities()[:, :3].ravel())


def test_frame_placements_and_contact_positions_follow_every_update(talos):
    rng = np.random.default_rng(12)
    wbk = WholeBodyKinematics(talos, contact_frames=['left_sole_link', 'right_sole_link'])
    reference = talos.pin_model.createData()
    for _ in range(3):
        q, v = random_state(talos, rng)
        k = wbk.update(q, v)
        k.link_poses(), k.com()
        pin.framesForwardKinematics(talos.pin_model, reference, q)
        frame = talos.frame_id('arm_left_7_link')
        assert k.frame_placement('arm_left_7_link').isApprox(reference.oMf[frame], 1e-12)
        np.testing.assert_allclose(
            k.contact_positions(),
            [reference.oMf[talos.frame_id(name)].translation for name in wbk.contact_frames],
            rtol=0, atol=1e-12)


def test_no_velocity_means_no_residual_and_says_so(talos):
    wbk = WholeBodyKinematics(talos, contact_frames=['left_sole_link'])
    k = wbk.update(pin.neutral(talos.pin_model))
    assert not k.has_velocity
    with pytest.raises(VelocityUnknownError):
        k.contact_residual()
    with pytest.raises(VelocityUnknownError):
        k.com_velocity()
    assert k.contact_jacobian().shape == (3, talos.nv)


def mass_weighted_com(model, q):
    """Center of mass as the mass-weighted sum of the bodies' centers."""
    data = model.pin_model.createData()
    pin.forwardKinematics(model.pin_model, data, q)
    masses = [inertia.mass for inertia in model.pin_model.inertias]
    return sum(m * (data.oMi[i].act(model.pin_model.inertias[i].lever))
               for i, m in enumerate(masses)) / sum(masses)


def test_com_matches_a_mass_weighted_sum(talos):
    q, v = random_state(talos, np.random.default_rng(5))
    k = WholeBodyKinematics(talos).update(q, v)
    assert k.com() == pytest.approx(mass_weighted_com(talos, q), abs=1e-12)
    wbk = WholeBodyKinematics(talos)
    plus = wbk.update(pin.integrate(talos.pin_model, q, EPS * v)).com().copy()
    minus = wbk.update(pin.integrate(talos.pin_model, q, -EPS * v)).com()
    assert k.com_velocity() == pytest.approx((plus - minus) / (2 * EPS), abs=1e-6)


def test_com_follows_every_update_of_one_kinematics(talos):
    rng = np.random.default_rng(9)
    wbk = WholeBodyKinematics(talos)
    for _ in range(3):
        q, v = random_state(talos, rng)
        assert wbk.update(q, v).com() == pytest.approx(mass_weighted_com(talos, q), abs=1e-12)


def test_poses_are_read_for_each_update_into_either_buffer(talos):
    rng = np.random.default_rng(8)
    wbk = WholeBodyKinematics(talos)
    for _ in range(3):
        q, v = random_state(talos, rng)
        k = wbk.update(q, v)
        expected = WholeBodyKinematics(talos).update(q).link_poses()
        out = np.empty((len(talos.link_names), 7))
        assert k.write_link_poses(out) is out
        np.testing.assert_array_equal(out, expected)
        np.testing.assert_array_equal(k.link_poses(), expected)
        assert not k.link_poses().flags.writeable


def test_earlier_kinematics_go_stale(talos):
    wbk = WholeBodyKinematics(talos)
    first = wbk.update(pin.neutral(talos.pin_model))
    wbk.update(pin.neutral(talos.pin_model))
    with pytest.raises(StaleKinematicsError):
        first.link_poses()


def test_unknown_frames_are_named(talos):
    with pytest.raises(FrameError, match='contact frame "left_toe" not found'):
        WholeBodyKinematics(talos, contact_frames=['left_toe'])
    with pytest.raises(FrameError, match='link "nope"'):
        WholeBodyKinematics(talos, links=['nope'])
