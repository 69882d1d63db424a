# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: loopback-only DDS on a domain of this run's own, robot files, models."""

import os
from pathlib import Path
import site

import pytest

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(os.getpid() % 90 + 5)

TEST_DIR = Path(__file__).parent
PACKAGE_DIR = TEST_DIR.parent
DEMO_URDF = PACKAGE_DIR / 'config' / 'demo_humanoid.urdf'


def fixture_urdf(name: str) -> Path:
    """Path of a tiny test URDF in test/urdf."""
    return TEST_DIR / 'urdf' / name


def robot_urdf(relative: str) -> Path:
    """Path of a URDF from the example-robot-data wheel."""
    for root in site.getsitepackages():
        path = Path(root) / 'cmeel.prefix' / 'share' / 'example-robot-data' / 'robots' / relative
        if path.is_file():
            return path
    raise FileNotFoundError(f'example-robot-data URDF {relative} not installed')


TALOS = 'talos_data/robots/talos_full_v2.urdf'
SOLO12 = 'solo_description/robots/solo12.urdf'


@pytest.fixture(scope='session')
def talos():
    from wbk_ros.core import RobotModel
    return RobotModel.from_file(robot_urdf(TALOS))


@pytest.fixture(scope='session')
def solo12():
    from wbk_ros.core import RobotModel
    return RobotModel.from_file(robot_urdf(SOLO12))
