# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Task frames, drift and centroidal momentum against finite differences and independent sums."""
import math
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
import pytest
from support.kinematics_reference import EPS, expected_twists, placement, random_state
from support.lesson_recursion import Tree
from support.robots import robot_urdf, SOLO12, TALOS
from wbk_ros.core import WholeBodyKinematics
from wbk_ros.core.support_polygon import signed_distance, support_polygon

TALOS_TASKS = ('gripper_left_base_link', 'gripper_right_base_link', 'left_sole_link')
FRAMES = ('LOCAL', 'LOCAL_WORLD_ALIGNED', 'WORLD')


@pytest.mark.parametrize('second_order', [False, True])
@pytest.mark.parametrize('frame', FRAMES)
def test_task_poses_twists_and_jacobian_match_finite_differences(talos, frame, second_order):
    q, v = random_state(talos, np.random.default_rng(4))
    k = WholeBodyKinematics(talos, reference_frame=frame, task_frames=TALOS_TASKS,
                            second_order=second_order).update(q, v)
    jacobian, twists, poses = k.task_jacobian(), k.task_velocities(), k.task_poses()
    assert jacobian.shape == (6 * len(TALOS_TASKS), talos.nv)
    worst = 0.0
    for i, task in enumerate(TALOS_TASKS):
        here = placement(talos, q, task)
        got = pin.XYZQUATToSE3(poses[i])
        assert np.allclose(got.homogeneous, here.homogeneous, atol=1e-12)
        expected = expected_twists(talos, q, v, task)[frame]
        worst = max(worst, np.abs(twists[i] - expected).max() / np.abs(expected).max())
        for column in range(0, talos.nv, 5):
            direction = np.zeros(talos.nv)
            direction[column] = 1.0
            expected = expected_twists(talos, q, direction, task)[frame]
            worst = max(worst, np.abs(jacobian[6 * i:6 * i + 6, column] - expected).max())
    assert worst < 1e-6


def test_a_hand_and_a_foot_stack_as_the_lessons_problem_4(talos):
    """J_stack = [J_hand; J_foot], each built by the lesson's recursion: 12 x (6 + n)."""
    tree = Tree(robot_urdf(TALOS).read_text())
    q, v = random_state(talos, np.random.default_rng(7))
    base = pin.XYZQUATToSE3(q[:7])
    angles = {name: q[slot.idx_q] for name, slot in talos.joint_slots.items()}
    column_of = {name: slot.idx_v for name, slot in talos.joint_slots.items()}
    pose = tree.world(base.rotation, base.translation, angles)
    hand, foot = 'gripper_left_base_link', 'left_sole_link'
    stack = np.vstack([tree.jacobian(link, pose, base.rotation, base.translation, column_of,
                                     talos.nv) for link in (hand, foot)])
    k = WholeBodyKinematics(talos, task_frames=(hand, foot)).update(q, v)
    assert stack.shape == k.task_jacobian().shape == (12, 6 + talos.nv - 6)
    assert np.abs(k.task_jacobian() - stack).max() < 1e-9
    assert np.allclose(k.task_velocities().reshape(-1), stack @ v, atol=1e-9)


def published_velocities(model, frame, contacts, tasks, q, v):
    k = WholeBodyKinematics(model, contact_frames=contacts, reference_frame=frame,
                            task_frames=tasks).update(q, v)
    return np.array(k.contact_residual()), np.array(k.task_velocities())


@pytest.mark.parametrize('robot, contacts, tasks', [
    ('talos', ('left_sole_link', 'right_sole_link'), TALOS_TASKS[:2]),
    ('solo12', ('FL_FOOT', 'HR_FOOT'), ('FR_FOOT', 'base_link'))])
@pytest.mark.parametrize('frame', FRAMES)
@pytest.mark.parametrize('second_order', [False, True])
def test_drift_is_the_time_derivative_of_what_is_published(robot, contacts, tasks, frame,
                                                           second_order, request):
    model = request.getfixturevalue(robot)
    q, v = random_state(model, np.random.default_rng(9))
    k = WholeBodyKinematics(model, contact_frames=contacts, reference_frame=frame,
                            task_frames=tasks, second_order=second_order).update(q, v)
    contact_drift, task_drift = np.array(k.contact_drift()), np.array(k.task_drift())
    h = 1e-6
    plus = published_velocities(model, frame, contacts, tasks, model.integrate(q, h * v), v)
    minus = published_velocities(model, frame, contacts, tasks, model.integrate(q, -h * v), v)
    for got, after, before in zip((contact_drift, task_drift), plus, minus):
        expected = (after - before) / (2 * h)
        assert np.abs(got - expected).max() <= 1e-6 * np.abs(expected).max()


def test_local_world_aligned_drift_is_the_classical_acceleration(solo12):
    q, v = random_state(solo12, np.random.default_rng(2))
    k = WholeBodyKinematics(solo12, contact_frames=['FL_FOOT']).update(q, v)
    data = solo12.pin_model.createData()
    pin.forwardKinematics(solo12.pin_model, data, q, v, np.zeros(solo12.nv))
    classical = pin.getFrameClassicalAcceleration(
        solo12.pin_model, data, solo12.frame_id('FL_FOOT'), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    assert np.allclose(k.contact_drift(), classical.linear, atol=1e-10)


def urdf_inertials(path):
    """Return each link's mass, centre of mass and inertia as its URDF <inertial> gives them."""
    inertials = {}
    for link in ElementTree.parse(path).getroot().iter('link'):
        inertial = link.find('inertial')
        if inertial is None:
            continue
        origin = inertial.find('origin')
        xyz = [float(x) for x in (origin.get('xyz', '0 0 0') if origin is not None
                                  else '0 0 0').split()]
        rpy = [float(x) for x in (origin.get('rpy', '0 0 0') if origin is not None
                                  else '0 0 0').split()]
        i = {key: float(value) for key, value in inertial.find('inertia').attrib.items()}
        tensor = np.array([[i['ixx'], i['ixy'], i['ixz']], [i['ixy'], i['iyy'], i['iyz']],
                           [i['ixz'], i['iyz'], i['izz']]])
        rotation = pin.rpy.rpyToMatrix(*rpy)
        inertials[link.get('name')] = (float(inertial.find('mass').get('value')),
                                       np.array(xyz), rotation @ tensor @ rotation.T)
    return inertials


def momentum_by_bodies(model, inertials, q, v):
    """Sum over bodies of m_i c_i' and I_i w_i + m_i (c_i - c) x c_i', by finite differences."""
    def body(link, qq):
        frame = placement(model, qq, link)
        mass, com, tensor = inertials[link]
        return frame, frame.translation + frame.rotation @ com
    total = sum(mass for mass, _, _ in inertials.values())
    parts = []
    for link, (mass, _, tensor) in inertials.items():
        here, c_here = body(link, q)
        after, c_after = body(link, model.integrate(q, EPS * v))
        before, c_before = body(link, model.integrate(q, -EPS * v))
        velocity = (c_after - c_before) / (2 * EPS)
        omega = here.rotation @ pin.log3(before.rotation.T @ after.rotation) / (2 * EPS)
        world_tensor = here.rotation @ tensor @ here.rotation.T
        parts.append((mass, c_here, velocity, world_tensor @ omega))
    c = sum(mass * position for mass, position, _, _ in parts) / total
    linear = sum(mass * velocity for mass, _, velocity, _ in parts)
    angular = sum(spin + mass * np.cross(position - c, velocity)
                  for mass, position, velocity, spin in parts)
    return linear, angular


@pytest.mark.parametrize('robot, path', [('talos', TALOS), ('solo12', SOLO12)])
def test_centroidal_momentum_equals_the_sum_over_bodies(robot, path, request):
    model = request.getfixturevalue(robot)
    q, v = random_state(model, np.random.default_rng(5))
    k = WholeBodyKinematics(model).update(q, v)
    linear, angular = momentum_by_bodies(model, urdf_inertials(robot_urdf(path)), q, v)
    momentum = k.centroidal_momentum()
    assert np.abs(momentum[3:] - angular).max() <= 1e-6 * np.abs(angular).max()
    assert np.abs(momentum[:3] - linear).max() <= 1e-6 * np.abs(linear).max()
    matrix = k.centroidal_momentum_matrix()
    assert matrix.shape == (6, model.nv)
    assert np.allclose(matrix @ v, momentum, rtol=1e-12, atol=1e-12)
    mass = pin.computeTotalMass(model.pin_model)
    assert np.allclose(momentum[:3], mass * k.com_velocity(), rtol=1e-12, atol=1e-12)
    after_drift = WholeBodyKinematics(model, contact_frames=[model.link_names[-1]]).update(q, v)
    after_drift.contact_drift()
    assert np.allclose(after_drift.centroidal_momentum(), momentum, rtol=1e-12, atol=1e-12)
    second = WholeBodyKinematics(model, second_order=True).update(q, v)
    assert np.allclose(second.centroidal_momentum(), momentum, rtol=1e-12, atol=1e-12)
    assert np.allclose(second.com(), k.com(), atol=1e-14)
    assert np.allclose(second.com_velocity(), k.com_velocity(), atol=1e-13)
    assert np.allclose(second.link_poses(), k.link_poses(), atol=1e-14)
    after_effects = WholeBodyKinematics(model).update(q, v)
    after_effects.nonlinear_effects()
    assert np.allclose(after_effects.com_velocity(), k.com_velocity(), atol=1e-13)
    assert np.allclose(after_effects.centroidal_momentum(), momentum, rtol=1e-12, atol=1e-12)


def test_the_support_polygon_is_the_convex_hull_and_the_distance_is_signed():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    inner = np.array([[0.5, 0.5], [0.2, 0.7]])
    hull = support_polygon(np.vstack([square[[2, 0, 3, 1]], inner]))
    assert len(hull) == 4 and {tuple(p) for p in hull} == {tuple(p) for p in square}
    area = 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(hull, np.roll(hull, -1, 0)))
    assert area == pytest.approx(1.0)
    assert signed_distance(np.array([0.5, 0.4]), hull) == pytest.approx(0.4)
    assert signed_distance(np.array([1.5, 0.5]), hull) == pytest.approx(-0.5)
    assert signed_distance(np.array([2.0, 2.0]), hull) == pytest.approx(-math.sqrt(2))
    segment = support_polygon(np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]]))
    assert len(segment) == 2
    assert signed_distance(np.array([1.0, 0.5]), segment) == pytest.approx(-0.5)
    assert signed_distance(np.array([3.0, 0.0]), support_polygon(np.array([[3.0, 4.0]]))
                           ) == pytest.approx(-4.0)
