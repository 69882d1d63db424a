# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: loopback-only DDS on a domain of this run's own, and the real robots."""

import os

import pytest
from support.robots import robot_urdf, SOLO12, TALOS

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(os.getpid() % 90 + 5)


def pytest_configure(config):
    config.addinivalue_line('markers', 'slow: a long DDS or subprocess test (deselect with '
                                       '-m "not slow" for the fast set)')


@pytest.fixture(scope='session')
def talos():
    from wbk_ros.core import RobotModel
    return RobotModel.from_file(robot_urdf(TALOS))


@pytest.fixture(scope='session')
def solo12():
    from wbk_ros.core import RobotModel
    return RobotModel.from_file(robot_urdf(SOLO12))
