# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Robot description files: the tiny test URDFs, the demo robot, and example-robot-data."""

import os
from pathlib import Path
import site
from typing import Iterator

SUPPORT_DIR = Path(__file__).resolve().parent
TEST_DIR = SUPPORT_DIR.parent
PACKAGE_DIR = TEST_DIR.parent
DEMO_URDF = PACKAGE_DIR / 'config' / 'demo_humanoid.urdf'
TALOS = 'talos_data/robots/talos_full_v2.urdf'
SOLO12 = 'solo_description/robots/solo12.urdf'
ROBOTS_SHARE = Path('share') / 'example-robot-data' / 'robots'
"""Where an install prefix keeps example-robot-data's robots."""


def fixture_urdf(name: str) -> Path:
    """Path of a tiny test URDF in test/urdf."""
    return TEST_DIR / 'urdf' / name


def robot_data_dirs() -> Iterator[Path]:
    """
    Yield every folder that may hold example-robot-data's robots, most specific first.

    pip puts the data wheel under `<site-packages>/cmeel.prefix`; a ROS install (apt or a
    colcon workspace) under one of the prefixes of AMENT_PREFIX_PATH or CMAKE_PREFIX_PATH.
    """
    for root in site.getsitepackages():
        yield Path(root) / 'cmeel.prefix' / ROBOTS_SHARE
    for variable in ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH'):
        for prefix in os.environ.get(variable, '').split(os.pathsep):
            if prefix:
                yield Path(prefix) / ROBOTS_SHARE
    yield Path('/opt/ros/jazzy') / ROBOTS_SHARE


def robot_urdf(relative: str) -> Path:
    """Path of a URDF from example-robot-data, wherever it is installed."""
    for folder in robot_data_dirs():
        path = folder / relative
        if path.is_file():
            return path
    raise FileNotFoundError(f'example-robot-data URDF {relative} is not installed (looked in '
                            f'the cmeel prefix of site-packages and the ROS prefixes)')


def robots_dir() -> Path:
    """Return the installed example-robot-data robots folder."""
    for folder in robot_data_dirs():
        if folder.is_dir():
            return folder
    raise FileNotFoundError('example-robot-data is not installed')
