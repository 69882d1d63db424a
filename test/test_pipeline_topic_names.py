# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Frame names become valid topic tokens the documented way."""
import pytest
from rclpy.validate_topic_name import validate_topic_name
from wbk_ros.pipeline.encode.outputs import contact_twist
from wbk_ros.pipeline.encode.topic_names import topic_token


@pytest.mark.parametrize('frame, token', [
    ('l_sole', 'l_sole'),
    ('foot.left-1', 'foot_left_1'),
    ('3d/cam', '_3d_cam'),
    ('a__b', 'a_b'),
    ('', '_'),
])
def test_tokens(frame, token):
    assert topic_token(frame) == token


@pytest.mark.parametrize('frame', ['l_sole', 'foot.left-1', '3d/cam', 'ü-frame', '__x__'])
def test_contact_topics_are_valid_ros_names(frame):
    assert validate_topic_name(contact_twist(frame).topic.replace('~', '/node'))
