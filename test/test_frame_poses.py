# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The compiled pose conversion against Eigen's quaternions, and the mapped placement memory."""
from hypothesis import given, settings, strategies as st
import numpy as np
import pinocchio as pin
import pytest
from support.kinematics_reference import random_state
from wbk_ros.core import frame_poses
from wbk_ros.core.frame_poses import FramePoseReader

compiled = pytest.mark.skipif(
    frame_poses.to_poses is None,
    reason='the compiled helper is not built in this source tree (test_toolchain checks it is)')


def quaternions_of(rotations: list) -> np.ndarray:
    table = np.zeros((len(rotations), 12))
    for row, rotation in enumerate(rotations):
        table[row, :9] = rotation.ravel(order='F')
    out = np.empty((len(rotations), 7))
    frame_poses.to_poses(table, np.arange(len(rotations), dtype=np.intp), out)
    return out[:, 3:]


def eigen_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Eigen's quaternion of a rotation (via Pinocchio), sign chosen so that w >= 0."""
    q = pin.Quaternion(rotation).coeffs()
    return q if q[3] >= 0 else -q


def half_turns() -> list:
    """Rotations by pi and near pi about the axes and a diagonal, where w is (almost) zero."""
    axes = [np.eye(3)[i] for i in range(3)] + [np.ones(3) / np.sqrt(3)]
    return [pin.exp3(axis * angle) for axis in axes
            for angle in (np.pi, np.pi - 1e-9, -np.pi + 1e-7, np.pi / 2, 1e-12)]


@compiled
def test_half_turns_and_tiny_angles_match_eigen():
    rotations = half_turns() + [np.eye(3)]
    got = quaternions_of(rotations)
    for quaternion, rotation in zip(got, rotations):
        assert quaternion == pytest.approx(eigen_quaternion(rotation), abs=2e-16 * 4)
        assert quaternion[3] >= 0


@compiled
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


@compiled
def test_placements_are_read_from_pinocchio_memory(talos):
    data, ids = talos_placements(talos)
    table = frame_poses.placement_table(data)
    assert table is not None and not table.flags.writeable
    for i in range(talos.pin_model.nframes):
        assert table[i, :9] == pytest.approx(data.oMf[i].rotation.ravel(order='F'), abs=0)
        assert table[i, 9:] == pytest.approx(data.oMf[i].translation, abs=0)
    reader = FramePoseReader(data, ids)
    assert reader.compiled
    before = reader.read().copy()
    pin.framesForwardKinematics(talos.pin_model, data, pin.neutral(talos.pin_model))
    assert not np.allclose(reader.read(), before), 'the view follows new placements'


@compiled
@pytest.mark.parametrize('missing', ['placement_table', 'to_poses'])
def test_without_the_compiled_path_pinocchio_gives_the_same_poses(talos, monkeypatch, missing):
    data, ids = talos_placements(talos)
    compiled = FramePoseReader(data, ids).read().copy()
    monkeypatch.setattr(frame_poses, missing, (lambda data: None) if missing == 'placement_table'
                        else None)
    plain = FramePoseReader(data, ids)
    assert not plain.compiled
    out = np.empty_like(compiled)
    assert plain.read(out) is out
    np.testing.assert_allclose(out, compiled, rtol=0, atol=1e-15 * 8)
    assert (out[:, 6] >= 0).all()


@compiled
def test_translations_land_in_the_rows_the_ids_ask_for():
    table = np.arange(5 * 12, dtype=float).reshape(5, 12)
    table[:, :9] = np.eye(3).ravel()
    out = np.empty((3, 7))
    frame_poses.to_poses(table, np.array([4, 0, 4], dtype=np.intp), out)
    np.testing.assert_array_equal(out[:, :3], table[[4, 0, 4], 9:])
    np.testing.assert_array_equal(out[:, 3:], [[0, 0, 0, 1]] * 3)


def read_only(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


@compiled
@pytest.mark.parametrize('table, ids, out, error', [
    (np.zeros((2, 12)), np.array([2], dtype=np.intp), np.empty((1, 7)), IndexError),
    (np.zeros((2, 12)), np.array([-1], dtype=np.intp), np.empty((1, 7)), IndexError),
    (np.zeros((2, 12)), np.array([0], dtype=np.intp), np.empty((2, 7)), ValueError),
    (np.zeros((2, 11)), np.array([0], dtype=np.intp), np.empty((1, 7)), ValueError),
    (np.zeros((2, 12)), np.array([0], dtype=np.int32), np.empty((1, 7)), TypeError),
    (np.zeros((2, 12), dtype=np.float32), np.array([0], dtype=np.intp), np.empty((1, 7)),
     TypeError),
    (np.zeros((2, 12)), np.array([0], dtype=np.intp), np.empty((1, 7))[:, ::-1], ValueError),
    (np.zeros((2, 12)), np.array([0], dtype=np.intp), read_only(np.empty((1, 7))), ValueError),
])
def test_wrong_buffers_are_refused_not_read_past(table, ids, out, error):
    with pytest.raises(error):
        frame_poses.to_poses(table, ids, out)
