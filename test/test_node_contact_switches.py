# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Contact settings changed while the node runs, as `ros2 param set` changes them."""
from geometry_msgs.msg import WrenchStamped
import pytest
from rcl_interfaces.msg import ParameterType, ParameterValue
from std_msgs.msg import UInt8MultiArray
from support.harness import Harness, LATCHED
from support.messages import joint_state, odometry, stamp
from support.robots import DEMO_URDF
from test_node_parameters import set_remote
from wbk_ros.core import RobotModel

MODEL = RobotModel.from_file(DEMO_URDF)
POSE = [0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]
SOLES = ['l_sole', 'r_sole']


def text(value: str) -> ParameterValue:
    return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)


def names(values: list) -> ParameterValue:
    return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=values)


def number(value: float) -> ParameterValue:
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)


def wrench(frame: str, force_z: float, at: float) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.stamp, msg.header.frame_id = stamp(at), frame
    msg.wrench.force.z = force_z
    return msg


class Robot:
    """A node on the demo humanoid, its contact states, and sole wrench publishers."""

    def __init__(self, **parameters):
        self.h = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': SOLES, **parameters})
        self.states = self.h.subscribe(UInt8MultiArray, 'wbk/contact_states', LATCHED)
        self.wrenches = {}
        assert self.h.connected()

    def wrench_publisher(self, frame: str):
        if frame not in self.wrenches:
            self.wrenches[frame] = self.h.tester.create_publisher(
                WrenchStamped, f'contacts/{frame}/wrench', 10)
        return self.wrenches[frame]

    def step(self, at: float, forces: dict) -> list:
        """Send the soles' wrenches, odometry and a joint state at `at`; return the states."""
        for frame, force in forces.items():
            publisher = self.wrench_publisher(frame)
            assert self.h.spin_until(lambda: publisher.get_subscription_count() > 0)
            taken = self.h.node.health.wrenches.total
            publisher.publish(wrench(frame, force, at))
            assert self.h.spin_until(lambda: self.h.node.health.wrenches.total > taken)
        count = len(self.states)
        self.h.send(odometry(POSE, [0.0] * 6, 'base_link', at),
                    joint_state(MODEL.joint_names, [0.0] * len(MODEL.joint_names),
                                [0.0] * len(MODEL.joint_names), at))
        assert self.h.spin_until(lambda: len(self.states) > count)
        return list(self.states[-1].data)

    def close(self):
        self.h.close()


@pytest.mark.parametrize('started_under', ['fixed', 'effort'])
def test_switching_to_wrench_at_runtime_subscribes_the_wrenches_and_keeps_running(started_under):
    robot = Robot(contact_detection=started_under)
    try:
        result = set_remote(robot.h, 'contact_detection', text('wrench'))
        assert result.successful, result.reason
        assert robot.h.node.config.contact_detection.value == 'wrench'
        assert robot.step(1.0, {'l_sole': 700.0, 'r_sole': 5.0}) == [1, 0]
        assert robot.step(1.01, {'l_sole': 5.0, 'r_sole': 700.0}) == [0, 1]
        result = set_remote(robot.h, 'contact_frames', names([*SOLES, 'l_hand']))
        assert result.successful, result.reason
        states = robot.step(1.02, {'l_sole': 700.0, 'r_sole': 700.0, 'l_hand': 0.0})
        assert states == [1, 1, 0]
        assert robot.h.node.health.events['internal_error'] == 0
    finally:
        robot.close()


def test_a_threshold_change_keeps_each_contact_in_its_state():
    robot = Robot(contact_detection='wrench')
    try:
        assert robot.step(1.0, {'l_sole': 700.0, 'r_sole': 700.0}) == [1, 1]
        result = set_remote(robot.h, 'contact_force_on', number(800.0))
        assert result.successful, result.reason
        assert robot.step(1.01, {'l_sole': 700.0, 'r_sole': 700.0}) == [1, 1]
        assert robot.step(1.02, {'l_sole': 700.0, 'r_sole': 50.0}) == [1, 0]
        assert robot.step(1.03, {'l_sole': 700.0, 'r_sole': 700.0}) == [1, 0]
        assert robot.step(1.04, {'l_sole': 900.0, 'r_sole': 900.0}) == [1, 1]
    finally:
        robot.close()


def test_a_short_wrench_gap_leaves_stance_as_it_was():
    robot = Robot(contact_detection='wrench')
    try:
        assert robot.step(1.0, {'l_sole': 700.0, 'r_sole': 5.0}) == [1, 0]
        assert robot.step(1.15, {}) == [2, 2]
        forces = MODEL_DERIVED_ON - 1.0
        assert robot.step(1.16, {'l_sole': forces, 'r_sole': forces}) == [1, 0]
    finally:
        robot.close()


MODEL_DERIVED_ON = 144.0
"""The demo humanoid's derived contact_force_on with two soles [N] (m g / 4)."""


@pytest.mark.parametrize('name, value, derived', [
    ('contact_force_on', 70.0, 'contact_force_off'),
    ('contact_force_off', 500.0, 'contact_force_on')])
def test_a_threshold_pair_is_judged_with_its_derived_half(name, value, derived):
    robot = Robot(contact_detection='wrench')
    try:
        result = set_remote(robot.h, name, number(value))
        assert not result.successful
        assert 'contact_force_off' in result.reason and derived in result.reason
        assert getattr(robot.h.node.config, name) == 0.0
    finally:
        robot.close()
