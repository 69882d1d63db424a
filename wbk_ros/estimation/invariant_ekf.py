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

The state is one array in the error's order (R row-major, v, p, d_1 .. d_K, b_g, b_a): the
compiled helper (`_invariant_ekf.c`) runs each step in one call; numpy does the same where it
is not built.
"""

from typing import Dict, Iterable, Optional, Sequence, Tuple

import numpy as np
import pinocchio as pin

from wbk_ros.estimation.noise import FilterNoise
from wbk_ros.estimation.so3 import gamma2, left_jacobian, skew

try:
    from wbk_ros.estimation import _invariant_ekf
except ImportError:
    _invariant_ekf = None

GRAVITY = np.array((0.0, 0.0, -9.81))
"""World gravity [m/s^2]; world z points up."""
ROTATION, VELOCITY, POSITION = slice(0, 3), slice(3, 6), slice(6, 9)
"""Error-state rows of the orientation, velocity and position."""
UNSEEN = 1e-12
"""Variance standing for 'known by definition' (the start's yaw and position) in P."""
MAX_CONTACTS = 16
"""Stance contacts the state holds at most (the compiled helper's bound)."""

Measurement = Tuple[np.ndarray, np.ndarray]
"""A contact's position [m] in the IMU frame and its 3 x 3 covariance [m^2]."""


class ContactInvariantEKF:
    """The filter: `propagate` with each IMU sample, `set_stance` with each stance's kinematics."""

    def __init__(self, noise: FilterNoise = FilterNoise(), gravity: np.ndarray = GRAVITY):
        self.noise = noise
        self.gravity = np.asarray(gravity, dtype=float)
        self._gravity_cross = skew(self.gravity)
        imu = noise.imu
        self._noise = np.array((imu.gyro, imu.accel, imu.gyro_bias_walk, imu.accel_bias_walk,
                                noise.contact_walk, *self.gravity))
        """What the compiled propagation takes: the densities, then gravity."""
        self.contact_ids: list = []
        """Stance contact ids in the error state's order."""
        self._slots = np.arange(MAX_CONTACTS, dtype=np.int64)
        self.state = np.zeros(21)
        self.state[0:9] = np.eye(3).reshape(-1)
        self.covariance = np.eye(15)
        """P of the right-invariant error (15 + 3K square)."""

    @property
    def rotation(self) -> np.ndarray:
        """R: orientation world <- IMU (a view into the state)."""
        return self.state[0:9].reshape(3, 3)

    @rotation.setter
    def rotation(self, value: np.ndarray) -> None:
        self.state[0:9] = np.asarray(value, dtype=float).reshape(-1)

    @property
    def velocity(self) -> np.ndarray:
        """v: IMU velocity [m/s] in the world."""
        return self.state[9:12]

    @velocity.setter
    def velocity(self, value: np.ndarray) -> None:
        self.state[9:12] = value

    @property
    def position(self) -> np.ndarray:
        """p: IMU position [m] in the world."""
        return self.state[12:15]

    @position.setter
    def position(self, value: np.ndarray) -> None:
        self.state[12:15] = value

    @property
    def gyro_bias(self) -> np.ndarray:
        """b_g [rad/s]."""
        return self.state[-6:-3]

    @gyro_bias.setter
    def gyro_bias(self, value: np.ndarray) -> None:
        self.state[-6:-3] = value

    @property
    def accel_bias(self) -> np.ndarray:
        """b_a [m/s^2]."""
        return self.state[-3:]

    @accel_bias.setter
    def accel_bias(self, value: np.ndarray) -> None:
        self.state[-3:] = value

    @property
    def contacts(self) -> Dict[object, np.ndarray]:
        """Stance contact id -> world position d_k [m] (views into the state)."""
        return {contact: self.state[15 + 3 * i:18 + 3 * i]
                for i, contact in enumerate(self.contact_ids)}

    def start(self, rotation: np.ndarray, position: np.ndarray,
              velocity: Optional[np.ndarray] = None, yaw_known: bool = False) -> None:
        """
        Start from an orientation and a position: no contacts, biases zero, the start's P.

        The start fixes the world: its yaw and position are the reference (variance UNSEEN);
        roll and pitch carry `initial_tilt` unless `yaw_known` says the whole orientation was
        measured (then each axis does). These are variances of the Euclidean errors; the
        invariant error holds them as `xi_v = e_v + [v]_x e_R`, `xi_p = e_p + [p]_x e_R`, so a
        tilt corrected later turns the estimate about its position, not about the world origin.
        """
        noise = self.noise
        self.contact_ids = []
        self.state = np.zeros(21)
        self.rotation, self.position = rotation, position
        if velocity is not None:
            self.velocity = velocity
        tilt = noise.initial_tilt ** 2
        variances = [tilt, tilt, tilt if yaw_known else UNSEEN,
                     *[noise.initial_velocity ** 2] * 3, *[UNSEEN] * 3,
                     *[noise.initial_gyro_bias ** 2] * 3, *[noise.initial_accel_bias ** 2] * 3]
        to_invariant = np.eye(15)
        to_invariant[VELOCITY, ROTATION] = skew(self.velocity)
        to_invariant[POSITION, ROTATION] = skew(self.position)
        self.covariance = (to_invariant * variances).dot(to_invariant.T)

    @property
    def dimension(self) -> int:
        """Size of the error state: 15 + 3 per stance contact."""
        return 15 + 3 * len(self.contact_ids)

    @property
    def bias_rows(self) -> slice:
        """Error-state rows of the gyro then accelerometer bias."""
        start = 9 + 3 * len(self.contact_ids)
        return slice(start, start + 6)

    def contact_rows(self, contact: object) -> slice:
        """Error-state rows of a stance contact's position."""
        start = 9 + 3 * self.contact_ids.index(contact)
        return slice(start, start + 3)

    def propagate(self, gyro: np.ndarray, accel: np.ndarray, dt: float) -> None:
        """
        Integrate one IMU sample held for dt [s]: rate [rad/s], specific force [m/s^2].

        The mean by the closed form of constant rates over the step (exact for them); the
        covariance by `Phi (P + Q dt) Phi^T`, Phi the exact transition of the linear error
        dynamics over dt at the step's start.
        """
        if _invariant_ekf is not None:
            _invariant_ekf.propagate(self.state, self.covariance,
                                     np.concatenate((gyro, accel)), self._noise, dt)
            return
        rate = np.asarray(gyro, dtype=float) - self.gyro_bias
        force = np.asarray(accel, dtype=float) - self.accel_bias
        transition = self.transition(dt)
        noise = self.process_noise()
        phi = rate * dt
        rotation, velocity = self.rotation.copy(), self.velocity.copy()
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
        gyro = self.bias_rows.start
        noise[gyro:gyro + 3, gyro:gyro + 3] = imu.gyro_bias_walk ** 2 * np.eye(3)
        noise[gyro + 3:gyro + 6, gyro + 3:gyro + 6] = imu.accel_bias_walk ** 2 * np.eye(3)
        return noise

    def correct(self, contacts: Sequence, positions: np.ndarray, covariances: np.ndarray
                ) -> None:
        """
        Correct with stance contacts' positions measured in the IMU frame: those it holds.

        `positions` (m, 3) [m] and `covariances` (m, 3, 3) [m^2] are those of `contacts`.
        Residual `r_k = R y_k + p - d_k = xi_p - xi_dk + R n_k` (H: +I on p, -I on d_k, noise
        `R C_k R^T`); the gain's estimate of xi is undone on the group, `X = exp(-K r) X_hat`,
        and subtracted from the biases.
        """
        ids = self.contact_ids
        if tuple(contacts) == tuple(ids):
            rows, slots = slice(None), self._slots[:len(ids)]
        else:
            rows = [i for i, contact in enumerate(contacts) if contact in ids]
            slots = np.array([ids.index(contacts[i]) for i in rows], dtype=np.int64)
        if not len(slots):
            return
        positions, covariances = positions[rows], covariances[rows]
        if _invariant_ekf is not None:
            _invariant_ekf.correct(self.state, self.covariance,
                                   np.ascontiguousarray(positions, dtype=float),
                                   np.ascontiguousarray(covariances, dtype=float), slots)
            return
        self._correct_by_numpy(list(zip(slots.tolist(), zip(positions, covariances))))

    def _correct_by_numpy(self, known: list) -> None:
        rotation, position = self.rotation, self.position
        count = len(known)
        residual = np.empty(3 * count)
        noise = np.zeros((3 * count, 3 * count))
        p_rows = np.tile(np.arange(6, 9), count)
        d_rows = np.empty(3 * count, dtype=np.intp)
        for i, (slot, (measured, covariance)) in enumerate(known):
            block = slice(3 * i, 3 * i + 3)
            residual[block] = (rotation.dot(measured) + position
                               - self.state[15 + 3 * slot:18 + 3 * slot])
            noise[block, block] = rotation.dot(covariance).dot(rotation.T)
            d_rows[block] = np.arange(9 + 3 * slot, 12 + 3 * slot)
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
        points = self.state[9:9 + 3 * (2 + len(self.contact_ids))].reshape(-1, 3)
        points[:] = points.dot(turn.T) - error[3:9 + 3 * len(self.contact_ids)].reshape(
            -1, 3).dot(jacobian.T)
        self.state[-6:] -= error[-6:]

    def add_contact(self, contact: object, measurement: Measurement) -> None:
        """
        Put a contact that starts standing into the state, where its measurement puts it.

        `d = p + R y`: its error is the position's (`xi_d = xi_p + R n`), so P grows by a copy
        of the position's rows and columns, plus the measurement's noise.
        """
        if len(self.contact_ids) >= MAX_CONTACTS:
            return
        measured, noise = measurement
        n = self.dimension
        insert = 9 + 3 * len(self.contact_ids)
        grow = np.zeros((n + 3, n))
        grow[:insert, :insert] = np.eye(insert)
        grow[insert:insert + 3, POSITION] = np.eye(3)
        grow[insert + 3:, insert:] = np.eye(n - insert)
        covariance = grow.dot(self.covariance).dot(grow.T)
        rotation = self.rotation
        covariance[insert:insert + 3, insert:insert + 3] += rotation.dot(noise).dot(rotation.T)
        point = self.position + rotation.dot(measured)
        self.state = np.concatenate((self.state[:insert + 6], point, self.state[insert + 6:]))
        self.covariance = covariance
        self.contact_ids.append(contact)

    def remove_contact(self, contact: object) -> None:
        """Take a contact that lifted out of the state (its rows and columns marginalised)."""
        rows = self.contact_rows(contact)
        keep = np.r_[0:rows.start, rows.stop:self.dimension]
        self.covariance = self.covariance[np.ix_(keep, keep)]
        self.state = np.concatenate((self.state[:rows.start + 6], self.state[rows.stop + 6:]))
        self.contact_ids.remove(contact)

    def set_stance(self, contacts: Sequence, positions: np.ndarray,
                   covariances: np.ndarray) -> None:
        """Correct with the contacts that stood and stand; drop the lifted, add the new."""
        if tuple(contacts) != tuple(self.contact_ids):
            for contact in [c for c in self.contact_ids if c not in contacts]:
                self.remove_contact(contact)
        self.correct(contacts, positions, covariances)
        for i, contact in enumerate(contacts):
            if contact not in self.contact_ids:
                self.add_contact(contact, (positions[i], covariances[i]))

    def _contact_points(self) -> Iterable[tuple]:
        """(rows, d_k) of each stance contact."""
        return ((slice(9 + 3 * i, 12 + 3 * i), self.state[15 + 3 * i:18 + 3 * i])
                for i in range(len(self.contact_ids)))

    def _points(self) -> Iterable[tuple]:
        """(rows, x) of the group's translations: velocity, position, each contact."""
        yield VELOCITY, self.velocity
        yield POSITION, self.position
        yield from self._contact_points()
