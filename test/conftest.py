# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: loopback-only DDS on a domain of this run's own, and the real robots."""

import os
import zlib

import pytest
from support.robots import DEMO_URDF, robot_urdf, SOLO12, TALOS

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def own_domain() -> int:
    """
    Return a DDS domain of this run's own, and under pytest-xdist of this worker's own.

    Workers of one run (`gw0`, `gw1`, ...) take neighbouring domains, so their nodes, all named
    `wbk` on the same topics, never meet.
    """
    worker = os.environ.get('PYTEST_XDIST_WORKER')
    if worker is None:
        return os.getpid() % 90 + 5
    workers = int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1'))
    run = zlib.crc32(os.environ.get('PYTEST_XDIST_TESTRUNUID', '').encode())
    return 5 + run % (90 // workers) * workers + int(worker[2:]) % workers


os.environ['ROS_DOMAIN_ID'] = str(own_domain())


def pytest_configure(config):
    config.addinivalue_line('markers', 'slow: a long DDS or subprocess test (deselect with '
                                       '-m "not slow" for the fast set)')


@pytest.fixture(scope='session', autouse=True)
def own_cache(tmp_path_factory):
    """Keep wbk_bag's message definitions in this run's own cache, not the user's."""
    os.environ['XDG_CACHE_HOME'] = str(tmp_path_factory.mktemp('cache'))


@pytest.fixture(scope='session')
def talos():
    from wbk_ros.core import RobotModel
    return RobotModel.from_file(robot_urdf(TALOS))


@pytest.fixture(scope='session')
def solo12():
    from wbk_ros.core import RobotModel
    return RobotModel.from_file(robot_urdf(SOLO12))


@pytest.fixture
def demo():
    """Yield a wbk node on the demo humanoid (both soles as contacts) beside a tester node."""
    from support.harness import Harness
    h = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': ['l_sole', 'r_sole']})
    assert h.connected()
    yield h
    h.close()
