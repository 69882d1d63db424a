# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The contact-aided invariant EKF (Hartley et al., IJRR 2020), right-invariant, with IMU biases.

State X in SE_{2+K}(3): the IMU frame's orientation R (world <- imu), its velocity v and
position p in the world, and the world positions d_k of the K stance contacts. Beside X the
gyro and accelerometer biases b_g, b_a, whose error is Euclidean (the "imperfect" InEKF: biases
break the group symmetry). The error is right-invariant, `X_hat X^-1 = exp(xi)`, ordered
`[xi_R, xi_v, xi_p, xi_d1 .. xi_dK, zeta_g, zeta_a]` with `zeta = b_hat - b`. Without biases its
dynamics do not depend on the estimate (log-linear): a wrong estimate does not corrupt the
covariance that corrects it.

The IMU drives the propagation; each stance contact's position measured in the IMU frame by
the legs' forward kinematics, `y_k = R^T (d_k - p)`, corrects it. A contact enters the state
when it starts standing (its point where the legs put it) and leaves when it lifts.
"""

from typing import Dict, Iterable, Optional, Tuple

import numpy as np
import pinocchio as pin

from wbk_ros.estimation.noise import FilterNoise
from wbk_ros.estimation.so3 import gamma2, left_jacobian, skew

GRAVITY = np.array((0.0, 0.0, -9.81))
"""World gravity [m/s^2]; world z points up."""
ROTATION, VELOCITY, POSITION = slice(0, 3), slice(3, 6), slice(6, 9)
"""Error-state rows of the orientation, velocity and position."""
UNSEEN = 1e-12
"""Variance standing for 'known by definition' (the start's yaw and position) in P."""

Measurement = Tuple[np.ndarray, np.ndarray]
"""A contact's position [m] in the IMU frame and its 3 x 3 covariance [m^2]."""


class ContactInvariantEKF:
    """The filter: `propagate` with each IMU sample, `correct` with each stance's kinematics."""

    def __init__(self, noise: FilterNoise = FilterNoise(), gravity: np.ndarray = GRAVITY):
        self.noise = noise
        self.gravity = np.asarray(gravity, dtype=float)
        self._gravity_cross = skew(self.gravity)
        self.rotation = np.eye(3)
        """R: orientation world <- IMU."""
        self.velocity = np.zeros(3)
        """v: IMU velocity [m/s] in the world."""
        self.position = np.zeros(3)
        """p: IMU position [m] in the world."""
        self.gyro_bias = np.zeros(3)
        self.accel_bias = np.zeros(3)
        self.contacts: Dict[object, np.ndarray] = {}
        """Stance contact id -> world position d_k [m], in the error state's order."""
        self.covariance = np.eye(15)
        """P of the right-invariant error (15 + 3K square)."""

    def start(self, rotation: np.ndarray, position: np.ndarray,
              velocity: Optional[np.ndarray] = None, yaw_known: bool = False) -> None:
        """
        Start from an orientation and a position: no contacts, biases zero, the start's P.

        The start fixes the world: its yaw and position are the reference (variance UNSEEN);
        roll and pitch carry `initial_tilt` unless `yaw_known` says the whole orientation was
        measured (then each axis does).
        """
        noise = self.noise
        self.rotation = np.array(rotation, dtype=float)
        self.position = np.array(position, dtype=float)
        self.velocity = np.zeros(3) if velocity is None else np.array(velocity, dtype=float)
        self.gyro_bias, self.accel_bias = np.zeros(3), np.zeros(3)
        self.contacts = {}
        tilt = noise.initial_tilt ** 2
        variances = [tilt, tilt, tilt if yaw_known else UNSEEN,
                     *[noise.initial_velocity ** 2] * 3, *[UNSEEN] * 3,
                     *[noise.initial_gyro_bias ** 2] * 3, *[noise.initial_accel_bias ** 2] * 3]
        self.covariance = np.diag(variances)

    @property
    def dimension(self) -> int:
        """Size of the error state: 15 + 3 per stance contact."""
        return 15 + 3 * len(self.contacts)

    @property
    def bias_rows(self) -> slice:
        """Error-state rows of the gyro then accelerometer bias."""
        start = 9 + 3 * len(self.contacts)
        return slice(start, start + 6)

    def contact_rows(self, contact: object) -> slice:
        """Error-state rows of a stance contact's position."""
        start = 9 + 3 * list(self.contacts).index(contact)
        return slice(start, start + 3)

    def propagate(self, gyro: np.ndarray, accel: np.ndarray, dt: float) -> None:
        """
        Integrate one IMU sample held for dt [s]: rate [rad/s], specific force [m/s^2].

        The mean by the closed form of constant rates over the step (exact for them); the
        covariance by `Phi (P + Q dt) Phi^T`, Phi the exact transition of the linear error
        dynamics over dt at the step's start.
        """
        rate = np.asarray(gyro, dtype=float) - self.gyro_bias
        force = np.asarray(accel, dtype=float) - self.accel_bias
        transition = self.transition(dt)
        noise = self.process_noise()
        phi = rate * dt
        rotation, velocity = self.rotation, self.velocity
        gravity = self.gravity
        self.position = (self.position + velocity * dt + rotation.dot(gamma2(phi).dot(force))
                         * dt * dt + 0.5 * gravity * dt * dt)
        self.velocity = velocity + rotation.dot(left_jacobian(phi).dot(force)) * dt + gravity * dt
        self.rotation = rotation.dot(pin.exp3(phi))
        covariance = transition.dot(self.covariance + noise * dt).dot(transition.T)
        self.covariance = 0.5 * (covariance + covariance.T)

    def error_dynamics(self) -> np.ndarray:
        """Return A of `d xi / dt = A xi + noise` at the estimate (bias columns depend on it)."""
        n, biases = self.dimension, self.bias_rows
        matrix = np.zeros((n, n))
        matrix[VELOCITY, ROTATION] = self._gravity_cross
        matrix[POSITION, VELOCITY] = np.eye(3)
        gyro = biases.start
        rotation = self.rotation
        matrix[ROTATION, gyro:gyro + 3] = -rotation
        for rows, point in self._points():
            matrix[rows, gyro:gyro + 3] = -skew(point).dot(rotation)
        matrix[VELOCITY, gyro + 3:gyro + 6] = -rotation
        return matrix

    def transition(self, dt: float) -> np.ndarray:
        """Phi = expm(A dt), in closed form: A is nilpotent (A^4 = 0)."""
        n, gyro = self.dimension, self.bias_rows.start
        accel = gyro + 3
        matrix = np.eye(n)
        g_cross = self._gravity_cross
        rotation = self.rotation
        matrix[VELOCITY, ROTATION] = g_cross * dt
        matrix[POSITION, ROTATION] = 0.5 * dt * dt * g_cross
        matrix[POSITION, VELOCITY] = np.eye(3) * dt
        g_rotation = g_cross.dot(rotation)
        v_rotation = skew(self.velocity).dot(rotation)
        matrix[ROTATION, gyro:accel] = -rotation * dt
        matrix[VELOCITY, gyro:accel] = -v_rotation * dt - 0.5 * dt * dt * g_rotation
        matrix[POSITION, gyro:accel] = (-skew(self.position).dot(rotation) * dt
                                        - 0.5 * dt * dt * v_rotation
                                        - dt ** 3 / 6.0 * g_rotation)
        for rows, point in self._contact_points():
            matrix[rows, gyro:accel] = -skew(point).dot(rotation) * dt
        matrix[VELOCITY, accel:accel + 3] = -rotation * dt
        matrix[POSITION, accel:accel + 3] = -0.5 * dt * dt * rotation
        return matrix

    def process_noise(self) -> np.ndarray:
        """
        Continuous-time covariance of the error's noise, `Ad_X Q Ad_X^T` beside the biases'.

        The gyro's noise enters every group row through the adjoint (`[x]_x R w_g` for
        x = v, p, d_k); R R^T = I makes the isotropic densities' terms frame-free.
        """
        imu, n = self.noise.imu, self.dimension
        spread = np.zeros((n, 3))
        spread[ROTATION] = np.eye(3)
        for rows, point in self._points():
            spread[rows] = skew(point)
        noise = imu.gyro ** 2 * spread.dot(spread.T)
        noise[VELOCITY, VELOCITY] += imu.accel ** 2 * np.eye(3)
        for rows, _ in self._contact_points():
            noise[rows, rows] += self.noise.contact_walk ** 2 * np.eye(3)
        biases = self.bias_rows
        gyro = biases.start
        noise[gyro:gyro + 3, gyro:gyro + 3] = imu.gyro_bias_walk ** 2 * np.eye(3)
        noise[gyro + 3:gyro + 6, gyro + 3:gyro + 6] = imu.accel_bias_walk ** 2 * np.eye(3)
        return noise

    def correct(self, measurements: Dict[object, Measurement]) -> None:
        """
        Correct with the stance contacts' measured positions: those the state holds.

        Residual `r_k = R y_k + p - d_k = xi_p - xi_dk + R n_k` (H: +I on p, -I on d_k, noise
        `R C_k R^T`); the gain's estimate of xi is undone on the group, `X = exp(-K r) X_hat`,
        and subtracted from the biases.
        """
        known = [(contact, value) for contact, value in measurements.items()
                 if contact in self.contacts]
        if not known:
            return
        rotation, position = self.rotation, self.position
        count = len(known)
        residual = np.empty(3 * count)
        noise = np.zeros((3 * count, 3 * count))
        p_rows = np.tile(np.arange(6, 9), count)
        d_rows = np.empty(3 * count, dtype=np.intp)
        for i, (contact, (measured, covariance)) in enumerate(known):
            block = slice(3 * i, 3 * i + 3)
            residual[block] = rotation.dot(measured) + position - self.contacts[contact]
            noise[block, block] = rotation.dot(covariance).dot(rotation.T)
            rows = self.contact_rows(contact)
            d_rows[block] = np.arange(rows.start, rows.stop)
        covariance = self.covariance
        p_h = covariance[:, p_rows] - covariance[:, d_rows]
        innovation = p_h[p_rows] - p_h[d_rows] + noise
        gain = np.linalg.solve(innovation, p_h.T).T
        self._undo(gain.dot(residual))
        updated = covariance - gain.dot(p_h.T)
        self.covariance = 0.5 * (updated + updated.T)

    def _undo(self, error: np.ndarray) -> None:
        """Take an estimate of the error away: X <- exp(-xi) X, b <- b - zeta."""
        step = -error[ROTATION]
        turn, jacobian = pin.exp3(step), left_jacobian(step)
        self.rotation = turn.dot(self.rotation)
        self.velocity = turn.dot(self.velocity) - jacobian.dot(error[VELOCITY])
        self.position = turn.dot(self.position) - jacobian.dot(error[POSITION])
        for rows, contact in zip(self._contact_slices(), list(self.contacts)):
            self.contacts[contact] = turn.dot(self.contacts[contact]) - jacobian.dot(error[rows])
        biases = self.bias_rows
        self.gyro_bias = self.gyro_bias - error[biases.start:biases.start + 3]
        self.accel_bias = self.accel_bias - error[biases.start + 3:biases.stop]

    def add_contact(self, contact: object, measurement: Measurement) -> None:
        """
        Put a contact that starts standing into the state, where its measurement puts it.

        `d = p + R y`: its error is the position's (`xi_d = xi_p + R n`), so P grows by a copy
        of the position's rows and columns, plus the measurement's noise.
        """
        measured, noise = measurement
        n = self.dimension
        insert = 9 + 3 * len(self.contacts)
        grow = np.zeros((n + 3, n))
        grow[:insert, :insert] = np.eye(insert)
        grow[insert:insert + 3, POSITION] = np.eye(3)
        grow[insert + 3:, insert:] = np.eye(n - insert)
        covariance = grow.dot(self.covariance).dot(grow.T)
        rotation = self.rotation
        covariance[insert:insert + 3, insert:insert + 3] += rotation.dot(noise).dot(rotation.T)
        self.covariance = covariance
        self.contacts[contact] = self.position + rotation.dot(measured)

    def remove_contact(self, contact: object) -> None:
        """Take a contact that lifted out of the state (its rows and columns marginalised)."""
        rows = self.contact_rows(contact)
        keep = np.r_[0:rows.start, rows.stop:self.dimension]
        self.covariance = self.covariance[np.ix_(keep, keep)]
        del self.contacts[contact]

    def set_stance(self, measurements: Dict[object, Measurement]) -> None:
        """Correct with the contacts that stood and stand; drop the lifted, add the new."""
        for contact in [c for c in self.contacts if c not in measurements]:
            self.remove_contact(contact)
        self.correct(measurements)
        for contact, measurement in measurements.items():
            if contact not in self.contacts:
                self.add_contact(contact, measurement)

    def _contact_slices(self) -> Iterable[slice]:
        return (slice(9 + 3 * i, 12 + 3 * i) for i in range(len(self.contacts)))

    def _contact_points(self) -> Iterable[tuple]:
        """(rows, d_k) of each stance contact."""
        return zip(self._contact_slices(), self.contacts.values())

    def _points(self) -> Iterable[tuple]:
        """(rows, x) of the group's translations: velocity, position, each contact."""
        yield VELOCITY, self.velocity
        yield POSITION, self.position
        yield from self._contact_points()
