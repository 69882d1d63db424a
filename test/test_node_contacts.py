# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The walking demo through the node's topics: stance from sole wrenches, slips, leg odometry."""
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import UInt8MultiArray
from support.harness import Harness, LATCHED
from support.messages import stamp
from support.robots import DEMO_URDF
from wbk_ros.core import RobotModel
from wbk_ros.core.contacts import IN_CONTACT, NOT_IN_CONTACT
from wbk_ros.demo.gait import STEP_PERIOD, SteppingGait
from wbk_ros.demo.messages import fill_messages, fill_wrenches, sole_wrenches, WRENCH_TOPICS

MODEL = RobotModel.from_file(DEMO_URDF)
DT = 0.02


class Walk:
    """The demo gait sent to a node sample by sample: wrenches, odometry, then joints."""

    def __init__(self, detection: str, slip_step=None):
        self.h = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': ['l_sole', 'r_sole'],
                          'contact_model': 'surface', 'contact_detection': detection,
                          'publish_leg_odometry': True})
        self.gait = SteppingGait(MODEL, slip_step)
        self.wrench_publishers = {side: self.h.tester.create_publisher(WrenchStamped, topic, 10)
                                  for side, topic in WRENCH_TOPICS.items()
                                  if detection == 'wrench'}
        self.states = self.h.subscribe(UInt8MultiArray, 'wbk/contact_states', LATCHED)
        self.legs = self.h.subscribe(TwistWithCovarianceStamped, 'wbk/leg_odometry')
        self.odom, self.joints = Odometry(), JointState(name=list(self.gait.joint_names))
        self.odom.header.frame_id, self.odom.child_frame_id = 'odom', 'base_link'
        self.wrenches = sole_wrenches()
        assert self.h.connected()
        assert self.h.spin_until(lambda: all(
            p.get_subscription_count() > 0 for p in self.wrench_publishers.values()))

    def step(self, t: float):
        """Send the instant t; return the sample, the states and the leg odometry it gave."""
        sample = self.gait.sample(t)
        fill_messages(sample, stamp(1 + t), self.odom, self.joints)
        fill_wrenches(sample, stamp(1 + t), self.wrenches)
        taken = self.h.node.health.wrenches.total
        for side, publisher in self.wrench_publishers.items():
            publisher.publish(self.wrenches[side])
        assert self.h.spin_until(lambda: self.h.node.health.wrenches.total
                                 >= taken + len(self.wrench_publishers))
        legs, states = len(self.legs), len(self.states)
        self.h.send(self.odom, self.joints)
        assert self.h.spin_until(lambda: len(self.legs) == legs + 1
                                 and len(self.states) == states + 1)
        return sample, list(self.states[-1].data), self.legs[-1]


@pytest.fixture
def walk(request):
    walk = Walk(*request.param)
    yield walk
    walk.h.close()


def twist_of(msg):
    linear, angular = msg.twist.twist.linear, msg.twist.twist.angular
    return np.array([linear.x, linear.y, linear.z, angular.x, angular.y, angular.z])


@pytest.mark.parametrize('walk', [('wrench',), ('effort',)], indirect=True)
def test_walking_states_alternate_no_slip_warns_and_leg_odometry_is_the_base_twist(walk):
    worst = 0.0
    for t in np.arange(0.0, 2 * STEP_PERIOD, DT):
        sample, states, legs = walk.step(t)
        expected = [IN_CONTACT, NOT_IN_CONTACT] if sample.stance == 'l' else [
            NOT_IN_CONTACT, IN_CONTACT]
        assert states == expected, t
        worst = max(worst, np.abs(twist_of(legs) - sample.base_twist).max())
    assert worst < 1e-9
    contacts = walk.h.diagnostics()['contacts']
    assert contacts[0] == 0 and contacts[2]['slips since start'] == '0', contacts


@pytest.mark.parametrize('walk', [('wrench', 0)], indirect=True)
def test_a_sliding_stance_sole_warns_naming_it(walk):
    for t in np.arange(0.0, 0.5 * STEP_PERIOD, DT):
        walk.step(t)
    level, message, values = walk.h.diagnostics()['contacts']
    assert level == 1 and message == 'in contact and above slip_threshold: l_sole'
    assert values['slips since start'] == '1'
