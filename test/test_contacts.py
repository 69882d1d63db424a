# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The stance-contact solvers: the compiled helper against Eigen, and against closed forms."""
import numpy as np
import pinocchio as pin
import pytest
from support.kinematics_reference import random_state
from wbk_ros.core import contacts, WholeBodyKinematics
from wbk_ros.core.contacts import (
    add_joint_velocity_covariance,
    default_thresholds,
    forces_from_efforts,
    leg_odometry,
    stack_rows,
    UNMEASURED_VARIANCE,
)


@pytest.fixture
def without_helper(monkeypatch):
    monkeypatch.setattr(contacts, '_stance', None)


def talos_stack(talos, rows, seed=0):
    q, v = random_state(talos, np.random.default_rng(seed))
    k = WholeBodyKinematics(talos, contact_frames=['left_sole_link', 'right_sole_link']).update(
        q, v)
    return stack_rows(k.aligned_contact_jacobians(), rows), q, v


def solved_both_ways(monkeypatch, solve):
    """Return solve() with the compiled helper, then with Eigen's fallback."""
    with_helper = solve()
    monkeypatch.setattr(contacts, '_stance', None)
    return with_helper, solve()


@pytest.mark.parametrize('rows', [3, 6])
def test_forces_by_the_helper_equal_eigens_least_squares(talos, rows, monkeypatch):
    stacked, _, _ = talos_stack(talos, rows)
    rng = np.random.default_rng(1)
    effects, efforts = rng.standard_normal(talos.nv), rng.standard_normal(talos.nv)
    helper, eigen = solved_both_ways(
        monkeypatch, lambda: forces_from_efforts(stacked, rows, effects, efforts))
    assert helper.shape == (2, rows) and np.allclose(helper, eigen, rtol=1e-9, atol=1e-9)
    lstsq = np.linalg.lstsq(stacked[:, 6:].T, (effects - efforts)[6:], rcond=None)[0]
    assert np.allclose(helper.reshape(-1), lstsq, rtol=1e-9, atol=1e-9)


def test_leg_odometry_by_the_helper_equals_eigens(talos, monkeypatch):
    stacked, _, v = talos_stack(talos, 6, seed=2)
    helper, eigen = solved_both_ways(monkeypatch, lambda: leg_odometry(stacked, 6, v))
    assert helper.angular_from_contacts and eigen.angular_from_contacts
    assert np.allclose(helper.twist, eigen.twist, rtol=1e-9, atol=1e-12)
    assert np.allclose(helper.covariance, eigen.covariance, rtol=1e-9, atol=1e-15)


def test_two_point_contacts_borrow_the_rotation_about_their_line_only(talos):
    stacked, _, v = talos_stack(talos, 3, seed=2)
    angular = np.array([0.1, -0.2, 0.3])
    leg = leg_odometry(stacked, 3, v, angular)
    assert not leg.angular_from_contacts
    vt = np.linalg.svd(stacked[:, :6])[2]
    free = vt[-1]
    fixed = np.linalg.lstsq(stacked[:, :6], -stacked[:, 6:] @ v[6:], rcond=None)[0]
    assert np.allclose(leg.twist - fixed, free * ((leg.twist - fixed) @ free), atol=1e-9)
    axis = free[3:] / np.linalg.norm(free[3:])
    assert leg.twist[3:] @ axis == pytest.approx(angular @ axis, abs=1e-9)
    assert leg.covariance[3:, 3:] @ axis @ axis == pytest.approx(UNMEASURED_VARIANCE, rel=1e-6)


def test_the_fit_is_the_least_squares_of_the_stance_rows(talos, without_helper):
    stacked, _, v = talos_stack(talos, 6, seed=4)
    leg = leg_odometry(stacked, 6, v)
    expected = np.linalg.lstsq(stacked[:, :6], -stacked[:, 6:] @ v[6:], rcond=None)[0]
    assert np.allclose(leg.twist, expected, rtol=1e-9, atol=1e-12)
    residual = stacked[:, :6] @ expected + stacked[:, 6:] @ v[6:]
    variance = residual @ residual / (len(stacked) - 6)
    inverse = np.linalg.inv(stacked[:, :6].T @ stacked[:, :6])
    assert np.allclose(leg.covariance, variance * inverse, rtol=1e-9)


@pytest.mark.parametrize('rows', [3, 6])
def test_the_joint_noise_is_the_fits_own_map_of_each_joint_velocity(talos, rows, monkeypatch):
    """Against finite differences of the fit: each joint velocity's column of the twist's map."""
    stacked, _, v = talos_stack(talos, rows, seed=5)
    variance = np.random.default_rng(3).uniform(1e-4, 1e-2, talos.nv - 6)
    angular = np.array([0.1, -0.2, 0.3])
    step, columns = 1e-3, []
    for c in range(6, talos.nv):
        moved = v.copy()
        moved[c] += step
        columns.append((leg_odometry(stacked, rows, moved, angular).twist
                        - leg_odometry(stacked, rows, v, angular).twist) / step)
    mapping = np.array(columns).T
    expected = (mapping * variance).dot(mapping.T)

    def added():
        covariance = np.eye(6)
        add_joint_velocity_covariance(stacked, variance, covariance)
        return covariance - np.eye(6)

    helper, eigen = solved_both_ways(monkeypatch, added)
    scale = np.abs(expected).max()
    assert scale > 0
    assert np.allclose(helper, expected, rtol=1e-6, atol=1e-9 * scale)
    assert np.allclose(eigen, expected, rtol=1e-6, atol=1e-9 * scale)


def test_the_helper_refuses_wrong_shapes_and_non_float_arrays():
    helper = contacts._stance
    with pytest.raises(ValueError):
        helper.forces(np.zeros((6, 10)), np.zeros(12), np.zeros(12), 3, np.zeros(6), np.zeros(2))
    with pytest.raises(TypeError):
        helper.base_twist(np.zeros((6, 10), dtype=np.float32), np.zeros(10), None, 1e-6, 1e6,
                          np.zeros(6), np.zeros(36))
    assert helper.base_twist(np.zeros((6, 10)), np.zeros(10), None, 1e-6, 1e6, np.zeros(6),
                             np.zeros(36)) is False
    with pytest.raises(ValueError):
        helper.joint_noise(np.zeros((5, 10)), np.zeros(4), np.zeros(36))
    untouched = np.zeros(36)
    assert helper.joint_noise(np.zeros((6, 10)), np.ones(4), untouched) is False
    assert not untouched.any()


@pytest.mark.parametrize('rows', [3, 6])
def test_contacts_above_speed_by_the_helper_and_by_python_agree_with_norms(rows, monkeypatch):
    rng = np.random.default_rng(rows)
    for _ in range(20):
        residual = rng.standard_normal(4 * rows) * 0.05
        expected = sum(1 << i for i, block in enumerate(residual.reshape(4, rows))
                       if block @ block > 0.05 ** 2)
        helper, python = solved_both_ways(
            monkeypatch, lambda: contacts.contacts_above_speed(residual, rows, 0.05 ** 2))
        monkeypatch.undo()
        assert helper == python == expected


def test_default_thresholds_are_shares_of_the_weight(talos):
    mass = pin.computeTotalMass(talos.pin_model)
    on, off = default_thresholds(mass, 2)
    assert (on, off) == pytest.approx((mass * 9.81 / 4, mass * 9.81 / 8))
