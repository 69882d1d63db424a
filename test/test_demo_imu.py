# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The demo's IMU and its runs without odometry: the truth, the noise, the live drift line."""

import os
from pathlib import Path
import re
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from support.bag_files import read_bag
from support.robots import DEMO_URDF, robot_urdf, SOLO12
from wbk_ros.core import RobotModel, RobotState, WholeBodyKinematics
from wbk_ros.demo.gait import SteppingGait
from wbk_ros.demo.imu import GaitImuTruth, IMU_FRAME, SimulatedImu
from wbk_ros.demo.trot import FEET, TrotGait
from wbk_ros.estimation.noise import MEMS_IMU


def test_the_true_specific_force_is_the_second_difference_of_the_imu_position():
    model = RobotModel.from_file(DEMO_URDF)
    gait = SteppingGait(model, stride=0.15, turn=0.1, with_efforts=False)
    truth, h, t = GaitImuTruth(gait), 1e-3, 1.3
    base_M_imu = model.root_from_frame(IMU_FRAME)
    placements = [pin.XYZQUATToSE3(gait.sample(t + k * h).base_pose) * base_M_imu
                  for k in (-1, 0, 1)]
    acceleration = (placements[2].translation - 2 * placements[1].translation
                    + placements[0].translation) / h ** 2
    rate = pin.log3(placements[0].rotation.T.dot(placements[2].rotation)) / (2 * h)
    gyro, force = truth(t)
    rotation = placements[1].rotation
    assert np.allclose(force, rotation.T.dot(acceleration - (0, 0, -9.81)), atol=2e-3)
    assert np.allclose(gyro, rate, atol=1e-5)


def test_standing_the_imu_reads_gravity_up_and_its_noise_has_the_datasheet_density():
    rate = 400.0
    imu = SimulatedImu(lambda t: (np.zeros(3), np.array((0.0, 0.0, 9.81))), seed=3)
    samples = np.array([np.concatenate(imu.sample(k / rate)[:2]) for k in range(20000)])
    assert np.allclose(samples[:, 5].mean(), 9.81, atol=0.1)
    detrended = np.diff(samples, axis=0) / np.sqrt(2)
    assert np.allclose(detrended[:, :3].std(), MEMS_IMU.gyro * np.sqrt(rate), rtol=0.05)
    assert np.allclose(detrended[:, 3:].std(), MEMS_IMU.accel * np.sqrt(rate), rtol=0.05)


def test_the_trot_keeps_its_stance_feet_where_they_landed():
    model = RobotModel.from_file(robot_urdf(SOLO12))
    gait, state = TrotGait(model), RobotState(model)
    kinematics = WholeBodyKinematics(model, contact_frames=FEET)
    landed, moved = {}, 0.0
    for k in range(400):
        sample = gait.sample(k / 400.0)
        state.set_base(sample.base_pose[:3], sample.base_pose[3:], sample.base_twist[:3],
                       sample.base_twist[3:])
        state.set_joints(gait.joint_names, sample.joint_positions, sample.joint_velocities)
        now = kinematics.update(state.q, state.v)
        positions, residual = now.contact_positions(), now.contact_residual().reshape(4, 3)
        for i, standing in enumerate(sample.stance):
            if standing:
                landed.setdefault((i, k // 100), positions[i])
                assert np.linalg.norm(residual[i]) < 1e-9
                moved = max(moved, np.linalg.norm(positions[i] - landed[(i, k // 100)]))
    assert moved < 1e-9
    assert np.linalg.norm(sample.base_pose[:2]) > 0.25


def test_record_without_odometry_writes_the_imu_and_no_odom(tmp_path):
    demo = str(Path(sys.executable).parent / 'wbk_demo')
    result = subprocess.run([demo, '--record', str(tmp_path / 'demo'), '--duration', '0.2',
                             '--no-odom', '--no-joint-velocities'], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    topics = read_bag(tmp_path / 'demo')
    assert '/odom' not in topics and len(topics['/imu']) == len(topics['/joint_states']) == 100


@pytest.mark.slow
def test_the_demo_without_odometry_shows_the_estimates_drift():
    demo = str(Path(sys.executable).parent / 'wbk_demo')
    result = subprocess.run([demo, '--with-node', '--no-odom', '--no-joint-velocities',
                             '--rate', '200', '--duration', '14'], capture_output=True,
                            text=True, timeout=90, env=os.environ)
    assert result.returncode == 0, result.stderr[-2000:]
    lines = [line for line in result.stdout.splitlines() if 'drift' in line]
    assert lines, result.stdout[-500:]
    drift = re.search(r'drift ([0-9.]+) cm \(([0-9.]+) % of ([0-9.]+) m\)', lines[-1])
    assert drift and float(drift.group(3)) > 1.0, lines[-1]
    assert float(drift.group(2)) < 10.0, lines[-1]
