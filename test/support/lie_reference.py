# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Independent references for the filter: SE_K(3) as matrices, a matrix exponential, RK4."""

import numpy as np


def expm(matrix: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring a 30-term Taylor series."""
    norm = np.abs(matrix).sum(axis=1).max()
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0 else 0
    scaled = matrix / 2.0 ** squarings
    term, total = np.eye(len(matrix)), np.eye(len(matrix))
    for n in range(1, 30):
        term = term.dot(scaled) / n
        total = total + term
    for _ in range(squarings):
        total = total.dot(total)
    return total


def hat(xi: np.ndarray) -> np.ndarray:
    """Return the se_K(3) matrix of xi = [phi, t_1, ..., t_K]: [[phi]_x, t_1 .. t_K; 0]."""
    k = len(xi) // 3 - 1
    matrix = np.zeros((3 + k, 3 + k))
    x, y, z = xi[:3]
    matrix[:3, :3] = ((0, -z, y), (z, 0, -x), (-y, x, 0))
    for i in range(k):
        matrix[:3, 3 + i] = xi[3 + 3 * i:6 + 3 * i]
    return matrix


def group(rotation: np.ndarray, *translations: np.ndarray) -> np.ndarray:
    """Return the SE_K(3) matrix [[R, x_1 .. x_K]; [0, I]]."""
    k = len(translations)
    matrix = np.eye(3 + k)
    matrix[:3, :3] = rotation
    for i, translation in enumerate(translations):
        matrix[:3, 3 + i] = translation
    return matrix


def log(matrix: np.ndarray) -> np.ndarray:
    """Return the xi of an SE_K(3) matrix near the identity, by the matrix logarithm's series."""
    difference = matrix - np.eye(len(matrix))
    total, power = np.zeros_like(matrix), np.eye(len(matrix))
    for n in range(1, 40):
        power = power.dot(difference)
        total = total + (-1) ** (n + 1) * power / n
    k = len(matrix) - 3
    xi = [total[2, 1], total[0, 2], total[1, 0]]
    for i in range(k):
        xi.extend(total[:3, 3 + i])
    return np.array(xi)


def integrate_imu(rotation, velocity, position, rate, force, gravity, duration, steps=4000):
    """RK4 of R' = R [w]_x, v' = R f + g, p' = v for body rate w, body specific force f."""
    def derivative(state):
        r = state[:9].reshape(3, 3)
        w = np.array(((0, -rate[2], rate[1]), (rate[2], 0, -rate[0]), (-rate[1], rate[0], 0)))
        return np.concatenate([r.dot(w).reshape(-1), r.dot(force) + gravity, state[9:12]])

    state = np.concatenate([np.asarray(rotation).reshape(-1), velocity, position])
    h = duration / steps
    for _ in range(steps):
        k1 = derivative(state)
        k2 = derivative(state + 0.5 * h * k1)
        k3 = derivative(state + 0.5 * h * k2)
        k4 = derivative(state + h * k3)
        state = state + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return state[:9].reshape(3, 3), state[9:12], state[12:15]
