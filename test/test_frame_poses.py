# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The compiled poses, twists and CoM against Eigen and Pinocchio, and the mapped memory."""
from hypothesis import given, settings, strategies as st
import numpy as np
import pinocchio as pin
import pytest
from support.kinematics_reference import random_state
from wbk_ros.core import center_of_mass, frame_poses, frame_velocities
from wbk_ros.core.center_of_mass import CenterOfMassReader
from wbk_ros.core.frame_poses import FramePoseReader
from wbk_ros.core.frame_velocities import FrameVelocityReader

IDENTITY = np.concatenate((np.eye(3).ravel(), np.zeros(3)))


def quaternions_of(rotations: list) -> np.ndarray:
    table = np.zeros((len(rotations), 12))
    for row, rotation in enumerate(rotations):
        table[row, :9] = rotation.ravel(order='F')
    out = np.empty((len(rotations), 7))
    frame_poses.compose_poses(table, np.arange(len(rotations), dtype=np.intp),
                              np.tile(IDENTITY, (len(rotations), 1)), out)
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
    q, v = random_state(talos, np.random.default_rng(3))
    pin.forwardKinematics(talos.pin_model, data, q, v)
    return data, [talos.frame_id(name) for name in talos.link_names]


def test_joint_placements_and_velocities_are_read_from_pinocchio_memory(talos):
    data, ids = talos_placements(talos)
    table, motions = frame_poses.placement_table(data.oMi), frame_poses.motion_table(data.v)
    assert not table.flags.writeable and not motions.flags.writeable
    for i in range(talos.pin_model.njoints):
        assert table[i, :9] == pytest.approx(data.oMi[i].rotation.ravel(order='F'), abs=0)
        assert table[i, 9:] == pytest.approx(data.oMi[i].translation, abs=0)
        assert motions[i] == pytest.approx(data.v[i].vector, abs=0)
    reader = FramePoseReader(talos.pin_model, data, ids)
    assert reader.compiled and CenterOfMassReader(talos.pin_model, data).compiled
    before = reader.read().copy()
    pin.forwardKinematics(talos.pin_model, data, pin.neutral(talos.pin_model))
    assert not np.allclose(reader.read(), before), 'the view follows new placements'


def test_items_not_back_to_back_in_memory_are_not_aliased():
    apart = [pin.Motion.Random(), np.zeros(64), pin.Motion.Random()]
    assert frame_poses.motion_table(apart[::2]) is None
    assert frame_poses.placement_table([pin.SE3.Random(), pin.SE3.Random()]) is None


def test_poses_are_the_frames_placements_pinocchio_computes(talos):
    data, ids = talos_placements(talos)
    pin.updateFramePlacements(talos.pin_model, data)
    poses = FramePoseReader(talos.pin_model, data, ids).read()
    for pose, frame_id in zip(poses, ids):
        expected = data.oMf[frame_id]
        assert pose[:3] == pytest.approx(expected.translation, abs=1e-15 * 8)
        assert pose[3:] == pytest.approx(eigen_quaternion(expected.rotation), abs=1e-15 * 8)


def test_com_and_its_velocity_are_pinocchios(talos):
    data, _ = talos_placements(talos)
    out = np.empty((2, 3))
    CenterOfMassReader(talos.pin_model, data).read(True, out)
    reference = talos.pin_model.createData()
    q, v = random_state(talos, np.random.default_rng(3))
    expected = pin.centerOfMass(talos.pin_model, reference, q, v)
    np.testing.assert_allclose(out, [expected, reference.vcom[0]], rtol=0, atol=1e-14)
    CenterOfMassReader(talos.pin_model, data).read(False, out)
    np.testing.assert_allclose(out, [expected, np.zeros(3)], rtol=0, atol=1e-14)


@pytest.mark.parametrize('missing', ['placement_table', 'compose_poses'])
def test_without_the_compiled_path_pinocchio_gives_the_same_poses(talos, monkeypatch, missing):
    data, ids = talos_placements(talos)
    compiled = FramePoseReader(talos.pin_model, data, ids).read().copy()
    monkeypatch.setattr(frame_poses, missing, (lambda data: None) if missing == 'placement_table'
                        else None)
    plain = FramePoseReader(talos.pin_model, data, ids)
    assert not plain.compiled
    out = np.empty_like(compiled)
    assert plain.read(out) is out
    np.testing.assert_allclose(out, compiled, rtol=0, atol=1e-15 * 8)
    assert (out[:, 6] >= 0).all()


@pytest.mark.parametrize('with_velocity', [True, False])
def test_without_the_compiled_path_pinocchio_gives_the_same_com(talos, monkeypatch,
                                                                with_velocity):
    data, _ = talos_placements(talos)
    compiled, plain = np.empty((2, 3)), np.empty((2, 3))
    CenterOfMassReader(talos.pin_model, data).read(with_velocity, compiled)
    monkeypatch.setattr(center_of_mass, 'center_of_mass', None)
    reader = CenterOfMassReader(talos.pin_model, data)
    assert not reader.compiled
    reader.read(with_velocity, plain)
    np.testing.assert_allclose(plain, compiled, rtol=0, atol=1e-14)


def test_translations_land_in_the_rows_the_parents_ask_for():
    table = np.arange(5 * 12, dtype=float).reshape(5, 12)
    table[:, :9] = np.eye(3).ravel()
    out = np.empty((3, 7))
    frame_poses.compose_poses(table, np.array([4, 0, 4], dtype=np.intp),
                              np.tile(IDENTITY, (3, 1)), out)
    np.testing.assert_array_equal(out[:, :3], table[[4, 0, 4], 9:])
    np.testing.assert_array_equal(out[:, 3:], [[0, 0, 0, 1]] * 3)


def test_a_frame_placement_is_composed_after_its_joint_placement():
    joints, local = pin.SE3.Random(), pin.SE3.Random()
    out = np.empty((1, 7))
    frame_poses.compose_poses(frame_poses.placement_row(joints)[None], np.zeros(1, np.intp),
                              frame_poses.placement_row(local)[None], out)
    expected = joints * local
    assert out[0, :3] == pytest.approx(expected.translation, abs=1e-15 * 8)
    assert out[0, 3:] == pytest.approx(eigen_quaternion(expected.rotation), abs=1e-15 * 8)


def read_only(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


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
        frame_poses.compose_poses(table, ids, np.tile(IDENTITY, (len(ids), 1)), out)


@pytest.mark.parametrize('arguments, error', [
    ((np.zeros((3, 12)), None, np.ones(2), np.zeros((3, 3)), np.empty((2, 3))), ValueError),
    ((np.zeros((3, 12)), np.zeros((2, 6)), np.ones(3), np.zeros((3, 3)), np.empty((2, 3))),
     ValueError),
    ((np.zeros((3, 12)), None, np.ones(3), np.zeros((3, 2)), np.empty((2, 3))), ValueError),
    ((np.zeros((3, 12)), None, np.ones(3), np.zeros((3, 3)), np.empty((1, 3))), ValueError),
    ((np.zeros((3, 12)), None, np.ones(3), np.zeros((3, 3)), read_only(np.empty((2, 3)))),
     ValueError),
    ((np.zeros((3, 12)), None, np.ones(3, np.float32), np.zeros((3, 3)), np.empty((2, 3))),
     TypeError),
])
def test_wrong_com_buffers_are_refused_not_read_past(arguments, error):
    with pytest.raises(error):
        center_of_mass.center_of_mass(*arguments)


FRAMES = [pin.ReferenceFrame.LOCAL, pin.ReferenceFrame.WORLD,
          pin.ReferenceFrame.LOCAL_WORLD_ALIGNED]


@pytest.mark.parametrize('reference_frame', FRAMES)
def test_frame_twists_are_pinocchios(talos, reference_frame):
    data, _ = talos_placements(talos)
    ids = [talos.frame_id(name) for name in ('left_sole_link', 'right_sole_link', 'imu_link',
                                             'gripper_left_fingertip_1_link')]
    reader = FrameVelocityReader(talos.pin_model, data, ids, reference_frame)
    assert reader.compiled
    out = np.empty((len(ids), 6))
    reader.read(out)
    expected = [pin.getFrameVelocity(talos.pin_model, data, i, reference_frame).vector
                for i in ids]
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-13)


def test_without_the_compiled_path_pinocchio_gives_the_same_twists(talos, monkeypatch):
    data, _ = talos_placements(talos)
    ids = [talos.frame_id('left_sole_link')]
    compiled, plain = np.empty((1, 6)), np.empty((1, 6))
    FrameVelocityReader(talos.pin_model, data, ids, FRAMES[0]).read(compiled)
    monkeypatch.setattr(frame_velocities, 'frame_twists', None)
    reader = FrameVelocityReader(talos.pin_model, data, ids, FRAMES[0])
    assert not reader.compiled
    reader.read(plain)
    np.testing.assert_allclose(plain, compiled, rtol=0, atol=1e-13)


def twist_arguments(velocities=(3, 6), parents=(0,), out=(1, 6), frame=1,
                    parent_type=np.intp) -> tuple:
    """Arguments of frame_twists on a 3-joint table, one of them changed."""
    return (np.zeros((3, 12)), np.zeros(velocities), np.array(parents, parent_type),
            np.zeros((1, 12)), np.empty(out), frame)


@pytest.mark.parametrize('arguments, error', [
    (twist_arguments(parents=(3,)), IndexError),
    (twist_arguments(velocities=(2, 6)), ValueError),
    (twist_arguments(frame=3), ValueError),
    (twist_arguments(out=(2, 6)), ValueError),
    (twist_arguments(parent_type=np.int32), TypeError),
    (twist_arguments(frame='x'), TypeError),
])
def test_wrong_twist_buffers_are_refused_not_read_past(arguments, error):
    with pytest.raises(error):
        frame_velocities.frame_twists(*arguments)
