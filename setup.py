# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Package set-up for wbk_ros (ament_python).

ROS 2 and Pinocchio are not listed in install_requires: in a ROS install they come from apt,
and in the virtual environment from requirements.txt.
"""

from glob import glob

from setuptools import Extension, find_packages, setup

PACKAGE = 'wbk_ros'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*')),
    ],
    ext_modules=[Extension(f'{PACKAGE}.{folder}.{name}', [f'wbk_ros/{folder}/{name}.c'],
                           depends=['wbk_ros/core/_buffers.h', 'wbk_ros/core/_cholesky.h'],
                           extra_compile_args=['-O2'])
                 for folder, name in (('core', '_merge'), ('core', '_placements'),
                                      ('core', '_stance'), ('estimation', '_invariant_ekf'))],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='wbk_ros developers',
    maintainer_email='wbk-ros@example.com',
    description='Whole-body kinematics of floating-base robots for ROS 2',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'wbk_node = wbk_ros.node.main:main',
            'wbk_demo = wbk_ros.demo.main:main',
            'wbk_bag = wbk_ros.bag.cli:command',
        ],
    },
)
