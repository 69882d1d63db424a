# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Markers and task topics through the node's topics, as RViz and a controller take them."""
from geometry_msgs.msg import PoseStamped, TwistStamped
import numpy as np
from std_msgs.msg import String, UInt8MultiArray
from support.harness import Harness, LATCHED
from support.messages import joint_state_of, odometry
from support.robots import DEMO_URDF
from visualization_msgs.msg import Marker, MarkerArray
from wbk_ros.core import RobotModel

DEMO = RobotModel.from_file(DEMO_URDF)


def test_markers_and_task_topics_reach_a_subscriber_and_a_new_model_deletes_all_first():
    h = Harness({'contact_frames': ['l_sole', 'r_sole'], 'task_frames': ['l_hand'],
                 'markers_rate': 0.5})
    try:
        markers = h.subscribe(MarkerArray, 'wbk/markers')
        poses = h.subscribe(PoseStamped, 'wbk/tasks/l_hand/pose')
        twists = h.subscribe(TwistStamped, 'wbk/tasks/l_hand/twist')
        h.pub_description.publish(String(data=DEMO_URDF.read_text()))
        assert h.spin_until(lambda: h.node.model is not None) and h.connected()
        q, v = DEMO.neutral(), np.zeros(DEMO.nv)
        q[2] = 0.9
        for i in range(3):
            at = 1.0 + 0.01 * i
            h.send(odometry(q[:7], v[:6], 'base_link', at), joint_state_of(DEMO, q, v, at))
        assert h.spin_until(lambda: markers and poses and twists)
        h.spin_for(0.1)
        assert len(markers) == 1, 'three updates within 1 / markers_rate make one array'
        first = markers[0].markers
        assert first[0].action == Marker.DELETEALL
        assert {m.header.frame_id for m in first[1:]} == {'odom'}
        assert {m.ns for m in first[1:]} == {'com', 'com_projection', 'support_polygon',
                                             'contact_velocity', 'task_axes'}
        assert poses[-1].header.frame_id == 'odom' and twists[-1].header.frame_id == 'odom'
        h.pub_description.publish(String(data=DEMO_URDF.read_text().replace(
            'wbk_demo_humanoid', 'renamed')))
        assert h.spin_until(lambda: h.node.model.name == 'renamed')
        h.spin_for(0.25)
        h.send(odometry(q[:7], v[:6], 'base_link', 2.0), joint_state_of(DEMO, q, v, 2.0))
        assert h.spin_until(lambda: len(markers) == 2)
        assert markers[1].markers[0].action == Marker.DELETEALL
        assert [(m.ns, m.id) for m in markers[1].markers[1:]] == [
            (m.ns, m.id) for m in first[1:]]
    finally:
        h.close()


def test_the_latched_contact_states_reach_a_late_subscriber():
    h = Harness({'urdf_path': str(DEMO_URDF), 'contact_frames': ['l_sole', 'r_sole']})
    try:
        states = h.subscribe(UInt8MultiArray, 'wbk/contact_states', LATCHED)
        assert h.spin_until(lambda: states)
        assert list(states[-1].data) == [1, 1]
        assert [(d.label, d.size) for d in states[-1].layout.dim] == [('contact', 2)]
    finally:
        h.close()
