# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""wbk_node switched to the IMU at run time, as `ros2 param set` does: subscribed, estimating."""

from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from support.demo_feed import stamp_of, START_S, walking_motion
from support.harness import Harness
from support.robots import DEMO_URDF


def test_base_source_set_to_imu_at_run_time_subscribes_the_imu_and_publishes_the_estimate():
    h = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': ['l_sole', 'r_sole'],
                 'markers_rate': 0.0})
    try:
        estimates = h.subscribe(Odometry, 'wbk/odometry')
        assert h.connected()
        assert h.pub_imu.get_subscription_count() == 0
        assert h.node.set_parameters([Parameter('base_source', value='imu')])[0].successful
        assert h.spin_until(lambda: h.pub_imu.get_subscription_count() > 0)
        motion = walking_motion()
        for k in range(40):
            for topic, msg in motion.messages(k / 200.0, stamp_of(START_S + k / 200.0)):
                if topic == 'imu':
                    h.deliver(h.pub_imu, msg, 'imu')
                elif topic == 'joint_states':
                    h.deliver(h.pub_joints, msg, 'joints')
        assert h.spin_until(lambda: len(estimates) >= 39)
        assert estimates[-1].child_frame_id == 'base_link'
        assert h.node.set_parameters([Parameter('base_source', value='odometry')])[0].successful
        assert h.spin_until(lambda: h.pub_imu.get_subscription_count() == 0)
    finally:
        h.close()
