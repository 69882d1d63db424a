# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Vectorized pose reading against Eigen's quaternion of each rotation, and the mapped memory."""

from hypothesis import given, settings, strategies as st
import numpy as np
import pinocchio as pin
import pytest
from test_kinematics import random_state
from wbk_ros.core import frame_poses
from wbk_ros.core.frame_poses import FramePoseReader, rotations_to_quaternions


def quaternions_of(rotations: list) -> np.ndarray:
    gathered = np.zeros((len(rotations), 12))
    for row, rotation in enumerate(rotations):
        gathered[row, :9] = rotation.ravel(order='F')
    out = np.empty((len(rotations), 4))
    rotations_to_quaternions(gathered, np.empty((len(rotations), 16)),
                             np.arange(len(rotations)) * 4, out)
    return out


def eigen_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Eigen's quaternion of a rotation (via Pinocchio), sign chosen so that w >= 0."""
    q = pin.Quaternion(rotation).coeffs()
    return q if q[3] >= 0 else -q


def half_turns() -> list:
    """Rotations by pi and near pi about the axes and a diagonal, where w is (almost) zero."""
    axes = [np.eye(3)[i] for i in range(3)] + [np.ones(3) / np.sqrt(3)]
    return [pin.exp3(axis * angle) for axis in axes
            for angle in (np.pi, np.pi - 1e-9, -np.pi + 1e-7, np.pi / 2, 1e-12)]


def test_half_turns_and_tiny_angles_match_eigen():
    rotations = half_turns() + [np.eye(3)]
    got = quaternions_of(rotations)
    for quaternion, rotation in zip(got, rotations):
        assert quaternion == pytest.approx(eigen_quaternion(rotation), abs=2e-16 * 4)
        assert quaternion[3] >= 0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-4.0, 4.0)] * 3), min_size=1, max_size=40))
def test_random_rotations_are_unit_and_rebuild_the_matrix(rotation_vectors):
    rotations = [pin.exp3(np.array(w)) for w in rotation_vectors]
    got = quaternions_of(rotations)
    assert np.abs(np.linalg.norm(got, axis=1) - 1).max() < 1e-15 * 4
    for quaternion, rotation in zip(got, rotations):
        rebuilt = pin.Quaternion(quaternion[3], *quaternion[:3]).toRotationMatrix()
        assert np.abs(rebuilt - rotation).max() < 1e-15 * 8
        assert quaternion == pytest.approx(eigen_quaternion(rotation), abs=1e-15 * 8)


def talos_placements(talos):
    data = talos.pin_model.createData()
    q, _ = random_state(talos, np.random.default_rng(3))
    pin.framesForwardKinematics(talos.pin_model, data, q)
    return data, [talos.frame_id(name) for name in talos.link_names]


def test_placements_are_read_from_pinocchio_memory(talos):
    data, ids = talos_placements(talos)
    table = frame_poses.placement_table(data)
    assert table is not None and not table.flags.writeable
    for i in range(talos.pin_model.nframes):
        assert table[i, :9] == pytest.approx(data.oMf[i].rotation.ravel(order='F'), abs=0)
        assert table[i, 9:] == pytest.approx(data.oMf[i].translation, abs=0)
    reader = FramePoseReader(data, ids)
    assert reader.mapped
    before = reader.read().copy()
    pin.framesForwardKinematics(talos.pin_model, data, pin.neutral(talos.pin_model))
    assert not np.allclose(reader.read(), before), 'the view follows new placements'


def test_without_mapped_memory_the_same_poses_are_read(talos, monkeypatch):
    data, ids = talos_placements(talos)
    mapped = FramePoseReader(data, ids).read().copy()
    monkeypatch.setattr(frame_poses, 'placement_table', lambda data: None)
    copied = FramePoseReader(data, ids)
    assert not copied.mapped
    np.testing.assert_array_equal(copied.read(), mapped)
    for row, frame_id in enumerate(ids):
        expected = pin.SE3ToXYZQUAT(data.oMf[frame_id])
        expected[3:] *= np.sign(expected[6]) or 1.0
        assert mapped[row] == pytest.approx(expected, abs=1e-15 * 8)
