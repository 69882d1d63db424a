# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The contact-aided invariant EKF on its own, against closed forms and finite differences."""

import math

import numpy as np
import pinocchio as pin
import pytest
from support.lie_reference import expm, group, hat, integrate_imu, log
from wbk_ros.estimation import invariant_ekf
from wbk_ros.estimation.invariant_ekf import ContactInvariantEKF, GRAVITY
from wbk_ros.estimation.noise import FilterNoise, ImuNoise
from wbk_ros.estimation.so3 import gamma2, gravity_aligned, left_jacobian

RATE = np.array([0.3, -0.5, 0.8])
FORCE = np.array([0.4, -0.2, 9.9])


@pytest.fixture(params=['compiled', 'numpy'])
def both_ways(request, monkeypatch):
    """Run a test with the compiled helper, then with numpy alone."""
    assert invariant_ekf._invariant_ekf is not None, 'the compiled helper is not built'
    if request.param == 'numpy':
        monkeypatch.setattr(invariant_ekf, '_invariant_ekf', None)
    return request.param


def a_filter(contacts=2, seed=0) -> ContactInvariantEKF:
    """Return a filter away from the identity, with biases and standing contacts."""
    rng = np.random.default_rng(seed)
    ekf = ContactInvariantEKF()
    ekf.start(pin.exp3(rng.normal(size=3)), rng.normal(size=3), rng.normal(size=3))
    ekf.gyro_bias, ekf.accel_bias = rng.normal(scale=0.05, size=3), rng.normal(scale=0.1, size=3)
    for k in range(contacts):
        ekf.add_contact(k, (rng.normal(size=3), 1e-4 * np.eye(3)))
    a = rng.normal(size=(ekf.dimension, ekf.dimension))
    ekf.covariance = 1e-2 * a.dot(a.T) + 1e-3 * np.eye(ekf.dimension)
    return ekf


def arrays(measured: dict) -> tuple:
    """Return (contacts, positions, covariances) of {contact: (position, covariance)}."""
    return (tuple(measured), np.array([value[0] for value in measured.values()]),
            np.array([value[1] for value in measured.values()]))


def as_matrix(ekf: ContactInvariantEKF) -> np.ndarray:
    return group(ekf.rotation, ekf.velocity, ekf.position, *ekf.contacts.values())


def error_of(estimate: ContactInvariantEKF, truth: ContactInvariantEKF) -> np.ndarray:
    """[xi, zeta]: log(X_hat X^-1) beside b_hat - b."""
    xi = log(as_matrix(estimate).dot(np.linalg.inv(as_matrix(truth))))
    return np.concatenate([xi, estimate.gyro_bias - truth.gyro_bias,
                           estimate.accel_bias - truth.accel_bias])


def perturbed(estimate: ContactInvariantEKF, error: np.ndarray) -> ContactInvariantEKF:
    """Return the truth whose error the estimate has: X = exp(-xi) X_hat, b = b_hat - zeta."""
    truth = ContactInvariantEKF()
    n = estimate.dimension
    matrix = expm(-hat(error[:n - 6])).dot(as_matrix(estimate))
    truth.state = estimate.state.copy()
    truth.contact_ids = list(estimate.contact_ids)
    truth.rotation = matrix[:3, :3]
    truth.state[9:n] = matrix[:3, 3:].T.reshape(-1)
    truth.gyro_bias = estimate.gyro_bias - error[n - 6:n - 3]
    truth.accel_bias = estimate.accel_bias - error[n - 3:]
    truth.covariance = estimate.covariance.copy()
    return truth


def copy_of(ekf: ContactInvariantEKF) -> ContactInvariantEKF:
    other = perturbed(ekf, np.zeros(ekf.dimension))
    return other


def test_gamma_series_sum_to_their_definitions():
    phi = np.array([0.4, -1.1, 0.7])
    cross = hat(np.concatenate([phi, np.zeros(3)]))[:3, :3]
    series = [sum(np.linalg.matrix_power(cross, n) / math.factorial(n + m) for n in range(30))
              for m in (1, 2)]
    assert np.allclose(left_jacobian(phi), series[0], atol=1e-12)
    assert np.allclose(gamma2(phi), series[1], atol=1e-12)
    assert np.allclose(gamma2(1e-7 * phi), 0.5 * np.eye(3), atol=1e-7)


@pytest.mark.parametrize('duration', [0.002, 0.5])
def test_propagation_matches_the_integrated_constant_rates(duration, both_ways):
    ekf = ContactInvariantEKF()
    start = pin.exp3(np.array([0.2, 0.1, -0.4]))
    ekf.start(start, np.array([1.0, 2.0, 0.5]), np.array([0.3, -0.1, 0.2]))
    ekf.propagate(RATE, FORCE, duration)
    rotation, velocity, position = integrate_imu(start, np.array([0.3, -0.1, 0.2]),
                                                 np.array([1.0, 2.0, 0.5]), RATE, FORCE,
                                                 GRAVITY, duration)
    assert np.allclose(ekf.rotation, rotation, atol=1e-10)
    assert np.allclose(ekf.velocity, velocity, atol=1e-9)
    assert np.allclose(ekf.position, position, atol=1e-9)


def test_steps_compose_one_long_step_of_the_same_rates(both_ways):
    one, many = ContactInvariantEKF(), ContactInvariantEKF()
    for ekf in (one, many):
        ekf.start(np.eye(3), np.zeros(3), np.array([0.5, 0.0, 0.0]))
    one.propagate(RATE, FORCE, 0.4)
    for _ in range(400):
        many.propagate(RATE, FORCE, 0.001)
    assert np.allclose(one.rotation, many.rotation, atol=1e-12)
    assert np.allclose(one.position, many.position, atol=1e-10)


def test_error_dynamics_match_finite_differences_of_the_propagated_error(both_ways):
    estimate = a_filter()
    n, h, eps = estimate.dimension, 1e-5, 1e-6
    numeric = np.zeros((n, n))
    for j in range(n):
        columns = []
        for sign in (1, -1):
            error = np.zeros(n)
            error[j] = sign * eps
            truth = perturbed(estimate, error)
            moved, truth_moved = copy_of(estimate), copy_of(truth)
            truth_moved.gyro_bias, truth_moved.accel_bias = truth.gyro_bias, truth.accel_bias
            moved.propagate(RATE, FORCE, h)
            truth_moved.propagate(RATE, FORCE, h)
            columns.append(error_of(moved, truth_moved))
        numeric[:, j] = (columns[0] - columns[1]) / (2 * eps)
    derivative = (numeric - np.eye(n)) / h
    assert np.allclose(derivative, estimate.error_dynamics(), atol=2e-3)


def test_transition_is_the_exponential_of_the_error_dynamics():
    ekf = a_filter(contacts=3)
    assert np.allclose(ekf.transition(0.01), expm(ekf.error_dynamics() * 0.01), atol=1e-13)


def test_one_correction_equals_the_direct_ekf_update(both_ways):
    rng = np.random.default_rng(3)
    estimate = a_filter(contacts=1, seed=3)
    n = estimate.dimension
    measured, noise = rng.normal(size=3), np.diag([1e-4, 2e-4, 3e-4])
    rotation, position = estimate.rotation, estimate.position
    h = np.zeros((3, n))
    h[:, 6:9], h[:, 9:12] = np.eye(3), -np.eye(3)
    residual = rotation.dot(measured) + position - estimate.contacts[0]
    p = estimate.covariance
    s = h.dot(p).dot(h.T) + rotation.dot(noise).dot(rotation.T)
    gain = p.dot(h.T).dot(np.linalg.inv(s))
    error = gain.dot(residual)
    expected_matrix = expm(-hat(error[:n - 6])).dot(as_matrix(estimate))
    expected_covariance = (np.eye(n) - gain.dot(h)).dot(p)
    bias = estimate.gyro_bias - error[n - 6:n - 3]
    estimate.correct(*arrays({0: (measured, noise)}))
    assert np.allclose(as_matrix(estimate), expected_matrix, atol=1e-12)
    assert np.allclose(estimate.covariance, expected_covariance, atol=1e-12)
    assert np.allclose(estimate.gyro_bias, bias, atol=1e-12)


def test_a_new_contact_copies_the_position_error_and_lifting_removes_it():
    ekf = a_filter(contacts=1)
    before = ekf.covariance.copy()
    noise = 1e-3 * np.eye(3)
    ekf.add_contact('new', (np.array([0.1, 0.2, -0.5]), noise))
    rows = ekf.contact_rows('new')
    assert np.allclose(ekf.contacts['new'],
                       ekf.position + ekf.rotation.dot([0.1, 0.2, -0.5]))
    assert np.allclose(ekf.covariance[rows, 6:9], before[6:9, 6:9])
    assert np.allclose(ekf.covariance[rows, rows] - before[6:9, 6:9],
                       ekf.rotation.dot(noise).dot(ekf.rotation.T))
    ekf.remove_contact('new')
    assert np.allclose(ekf.covariance, before)


def standing(seconds, gyro_bias, accel_bias, seed=0, rate=400.0):
    """Run a robot standing on four feet: the filter fed a noisy IMU and noisy leg kinematics."""
    rng = np.random.default_rng(seed)
    imu = ImuNoise()
    ekf = ContactInvariantEKF(FilterNoise(imu=imu))
    tilt = pin.exp3(np.array([0.05, -0.03, 0.0]))
    ekf.start(gravity_aligned(tilt.T.dot([0, 0, 9.81])), np.zeros(3))
    feet = np.array([[0.3, 0.2, -0.4], [0.3, -0.2, -0.4], [-0.3, 0.2, -0.4],
                     [-0.3, -0.2, -0.4]])
    dt = 1.0 / rate
    yaw_variances = []
    for step in range(int(seconds * rate)):
        gyro = gyro_bias + rng.normal(scale=imu.gyro / np.sqrt(dt), size=3)
        accel = (tilt.T.dot([0, 0, 9.81]) + accel_bias
                 + rng.normal(scale=imu.accel / np.sqrt(dt), size=3))
        ekf.propagate(gyro, accel, dt)
        measured = {k: (tilt.T.dot(foot) + rng.normal(scale=1e-3, size=3), 1e-6 * np.eye(3))
                    for k, foot in enumerate(feet)}
        ekf.set_stance(*arrays(measured))
        yaw_variances.append(ekf.covariance[2, 2])
    return ekf, np.array(yaw_variances)


def test_gyro_and_vertical_accelerometer_biases_converge_while_standing(both_ways):
    gyro_bias, accel_bias = np.array([0.01, -0.02, 0.008]), np.array([0.05, -0.04, 0.08])
    ekf, _ = standing(20.0, gyro_bias, accel_bias)
    assert np.allclose(ekf.gyro_bias, gyro_bias, atol=1e-3)
    assert abs(ekf.accel_bias[2] - accel_bias[2]) < 0.01
    assert np.linalg.norm(ekf.velocity) < 0.01


def test_yaw_covariance_grows_while_roll_and_pitch_settle(both_ways):
    ekf, yaw = standing(10.0, np.zeros(3), np.zeros(3))
    assert yaw[-1] > 10 * yaw[len(yaw) // 10] > 0
    assert np.all(np.diff(yaw[len(yaw) // 10:]) > -1e-15)
    assert ekf.covariance[0, 0] < FilterNoise().initial_tilt ** 2


def test_odometry_covariances_are_those_of_the_sampled_errors():
    """Monte Carlo: errors drawn from P map onto the frame's pose and twist as T P T^T says."""
    from wbk_ros.estimation.frame_odometry import frame_odometry
    estimate = a_filter(contacts=2, seed=5)
    estimate.covariance *= 1e-4
    imu_M_base = pin.SE3(pin.exp3(np.array([0.1, -0.2, 0.3])), np.array([0.05, -0.1, 0.2]))
    gyro = np.array([0.3, -0.2, 0.5])
    nominal = frame_odometry(estimate, gyro, imu_M_base, 0.0)
    rng = np.random.default_rng(0)
    samples = rng.multivariate_normal(np.zeros(estimate.dimension), estimate.covariance, 4000)
    pose_errors, twist_errors = [], []
    for error in samples:
        truth = perturbed(estimate, error)
        odometry = frame_odometry(truth, gyro, imu_M_base, 0.0)
        nominal_rotation = pin.Quaternion(*nominal.pose[[6, 3, 4, 5]]).matrix()
        true_rotation = pin.Quaternion(*odometry.pose[[6, 3, 4, 5]]).matrix()
        pose_errors.append(np.concatenate([nominal.pose[:3] - odometry.pose[:3],
                                           pin.log3(nominal_rotation.dot(true_rotation.T))]))
        twist_errors.append(nominal.twist - odometry.twist)
    assert np.allclose(np.cov(np.array(pose_errors).T), nominal.pose_covariance,
                       atol=0.1 * np.abs(nominal.pose_covariance).max())
    assert np.allclose(np.cov(np.array(twist_errors).T), nominal.twist_covariance,
                       atol=0.1 * np.abs(nominal.twist_covariance).max())


def test_the_compiled_steps_equal_numpys(monkeypatch):
    compiled, numpy_only = a_filter(contacts=3, seed=7), a_filter(contacts=3, seed=7)
    measured = {k: (np.array([0.1 * k, 0.2, -0.5]), 1e-4 * np.eye(3)) for k in (0, 2)}
    compiled.propagate(RATE, FORCE, 0.003)
    compiled.correct(*arrays(measured))
    monkeypatch.setattr(invariant_ekf, '_invariant_ekf', None)
    numpy_only.propagate(RATE, FORCE, 0.003)
    numpy_only.correct(*arrays(measured))
    assert np.allclose(compiled.state, numpy_only.state, atol=1e-12)
    assert np.allclose(compiled.covariance, numpy_only.covariance, atol=1e-12)


def test_the_compiled_odometry_equals_numpys():
    from wbk_ros.estimation import frame_odometry as module
    ekf = a_filter(contacts=2, seed=9)
    imu_M_base = pin.SE3(pin.exp3(np.array([0.3, -0.2, 2.5])), np.array([0.05, -0.1, 0.2]))
    gyro = np.array([0.3, -0.2, 0.5])
    compiled = module.odometry_values(ekf, gyro, module.placement_values(imu_M_base), 1e-3,
                                      np.zeros(85))
    reference = module.frame_odometry(ekf, gyro, imu_M_base, 1e-3)
    assert np.allclose(compiled[:7], reference.pose, atol=1e-12)
    assert np.allclose(compiled[7:43], reference.pose_covariance.reshape(-1), atol=1e-12)
    assert np.allclose(compiled[43:49], reference.twist, atol=1e-12)
    assert np.allclose(compiled[49:], reference.twist_covariance.reshape(-1), atol=1e-12)


def test_a_tilt_corrected_after_the_start_turns_the_estimate_about_itself(both_ways):
    """Standing 1 m up, started 0.15 rad off in roll: the tilt heals, the position stays put."""
    feet = np.array([[0.3, 0.2, -1.0], [0.3, -0.2, -1.0], [-0.3, 0.2, -1.0], [-0.3, -0.2, -1.0]])
    ekf = ContactInvariantEKF()
    ekf.start(pin.exp3(np.array([0.15, 0.0, 0.0])), np.array([0.0, 0.0, 1.0]))
    covariances = np.repeat(1e-6 * np.eye(3)[None], 4, axis=0)
    for _ in range(400):
        ekf.propagate(np.zeros(3), np.array([0.0, 0.0, 9.81]), 0.005)
        ekf.set_stance(tuple(range(4)), feet, covariances)
    assert np.linalg.norm(pin.log3(ekf.rotation)[:2]) < 0.01
    assert np.linalg.norm(ekf.position[:2]) < 0.01, ekf.position
