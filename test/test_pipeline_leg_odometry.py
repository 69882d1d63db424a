# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Leg odometry's covariance bounds its error: a borrowed angular velocity, the joints' noise."""
from geometry_msgs.msg import TwistWithCovarianceStamped
import numpy as np
import pinocchio as pin
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from support.demo_feed import (
    CHI_SQUARE_3_99,
    demo_processor,
    feed,
    stamp_seconds,
    walking_motion,
)
from support.kinematics_reference import random_state
from support.messages import joint_values, odometry, stamp
from test_pipeline_contacts import leg_odometry, processor, still_feet_velocity, twist_of
from wbk_ros.core.contacts import UNMEASURED_VARIANCE

CHI_SQUARE_99 = {1: 6.635, 2: 9.210, 3: 11.345, 6: 16.812}
"""The 99 % quantile of the chi-square distribution by degrees of freedom."""
DECOYS = 300


def send(p, model, q, v, decoy, covariance, at):
    """Odometry with the decoy twist and its covariance, then the true joint state."""
    msg = odometry(q[:7], decoy, 'base_link', at)
    full = np.zeros((6, 6))
    full[3:, 3:] = covariance
    msg.twist.covariance = full.reshape(-1).tolist()
    p.on_odometry(serialize_message(msg))
    names, positions, velocities = joint_values(model, q, v)
    joints = JointState(name=names, position=positions, velocity=velocities)
    joints.header.stamp = stamp(at)
    p.on_joint_state(serialize_message(joints))


def coverage(solo12, feet, seed):
    """Fraction of decoys whose error lies within the 99 % ellipsoid of the covariance."""
    p, sink = processor(solo12, contact_frames=list(feet), publish_leg_odometry=True)
    rng = np.random.default_rng(seed)
    inside, distances = 0, []
    for trial in range(DECOYS):
        q, _ = random_state(solo12, rng)
        v = still_feet_velocity(solo12, q, feet, 3, rng)
        root = rng.standard_normal((3, 3)) * 0.2
        sigma = root @ root.T + 1e-4 * np.eye(3)
        decoy = v[:6].copy()
        decoy[3:] += np.linalg.cholesky(sigma) @ rng.standard_normal(3)
        send(p, solo12, q, v, decoy, sigma, 1.0 + 0.01 * trial)
        msg = leg_odometry(sink)
        error = twist_of(msg) - v[:6]
        covariance = np.array(msg.twist.covariance).reshape(6, 6)
        rank = np.linalg.matrix_rank(covariance, tol=1e-9)
        distance = error @ np.linalg.pinv(covariance, rcond=1e-12) @ error
        distances.append(distance)
        inside += distance <= CHI_SQUARE_99[rank]
    return inside / DECOYS, distances


@pytest.mark.parametrize('feet', [['FL_FOOT'], ['FL_FOOT', 'HR_FOOT']])
def test_the_covariance_bounds_the_error_of_a_borrowed_angular_velocity(solo12, feet):
    share, distances = coverage(solo12, feet, seed=len(feet))
    assert share == 1.0, (share, sorted(distances)[-10:])


def test_with_two_point_feet_only_the_rotation_about_their_line_is_borrowed(solo12):
    feet = ['FL_FOOT', 'HR_FOOT']
    p, sink = processor(solo12, contact_frames=feet, publish_leg_odometry=True)
    rng = np.random.default_rng(3)
    q, _ = random_state(solo12, rng)
    v = still_feet_velocity(solo12, q, feet, 3, rng)
    decoy = v[:6].copy()
    decoy[3:] += (0.5, -0.4, 0.3)
    send(p, solo12, q, v, decoy, np.eye(3) * 0.01, 1.0)
    twist = twist_of(leg_odometry(sink))
    data = solo12.pin_model.createData()
    pin.framesForwardKinematics(solo12.pin_model, data, q)
    root = data.oMi[1]
    ends = [root.actInv(data.oMf[solo12.frame_id(foot)]).translation for foot in feet]
    line = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
    across = np.eye(3) - np.outer(line, line)
    assert np.allclose(across @ twist[3:], across @ v[3:6], atol=1e-9)
    assert line @ twist[3:] == pytest.approx(line @ decoy[3:], abs=1e-9)


def test_odometry_without_a_covariance_leaves_the_borrowed_part_unknown(solo12):
    p, sink = processor(solo12, contact_frames=['FL_FOOT'], publish_leg_odometry=True)
    rng = np.random.default_rng(8)
    q, _ = random_state(solo12, rng)
    v = still_feet_velocity(solo12, q, ['FL_FOOT'], 3, rng)
    send(p, solo12, q, v, v[:6], np.zeros((3, 3)), 1.0)
    msg = leg_odometry(sink)
    assert np.allclose(twist_of(msg), v[:6], atol=1e-9)
    covariance = np.array(msg.twist.covariance).reshape(6, 6)
    assert np.allclose(np.diag(covariance)[3:], UNMEASURED_VARIANCE)
    assert np.all(np.diag(covariance)[:3] > 1e3), 'the lever arm carries the unknown rotation'


def walking_coverage(joint_velocity_noise=None, **parameters):
    """Share of leg odometry updates, walking, whose linear error lies in the 99 % ellipsoid."""
    rng = np.random.default_rng(4)

    def noisy(topic, msg, t):
        if topic == 'joint_states' and joint_velocity_noise is not None:
            msg.velocity = (np.array(msg.velocity) + rng.normal(
                scale=joint_velocity_noise, size=len(msg.velocity))).tolist()
        return serialize_message(msg)

    p, sink = demo_processor(publish_leg_odometry=True, contact_model='surface', **parameters)
    motion = walking_motion(odometry=True, imu=False,
                            joint_velocities=joint_velocity_noise is not None)
    truth = feed(p, motion, 0.0, 4.0, 400.0, change=noisy)
    inside = []
    for data in sink.payloads('~/leg_odometry')[40:]:
        msg = deserialize_message(data, TwistWithCovarianceStamped)
        linear = msg.twist.twist.linear
        error = (np.array((linear.x, linear.y, linear.z))
                 - truth[stamp_seconds(msg)].base_twist[:3])
        covariance = np.array(msg.twist.covariance).reshape(6, 6)[:3, :3]
        inside.append(error.dot(np.linalg.solve(covariance, error)) <= CHI_SQUARE_3_99)
    return np.mean(inside), len(inside)


def test_the_99_percent_ellipsoid_holds_differenced_noisy_positions_95_percent_of_the_time():
    share, count = walking_coverage()
    assert count > 1500
    assert share >= 0.95, share


def test_the_99_percent_ellipsoid_holds_noisy_measured_velocities_95_percent_of_the_time():
    share, count = walking_coverage(joint_velocity_noise=0.05)
    assert count > 1500
    assert share >= 0.95, share
