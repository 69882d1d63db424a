# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Input messages built from plain numbers, for tests."""

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState


def stamp(seconds: float) -> Time:
    sec = int(seconds)
    return Time(sec=sec, nanosec=int(round((seconds - sec) * 1e9)))


def joint_state(names, positions, velocities=(), at: float = 1.0) -> JointState:
    msg = JointState(name=list(names), position=[float(x) for x in positions],
                     velocity=[float(x) for x in velocities])
    msg.header.stamp = stamp(at)
    return msg


def odometry(pose7, twist6, child: str, at: float = 1.0, frame: str = 'odom') -> Odometry:
    msg = Odometry()
    msg.header.stamp = stamp(at)
    msg.header.frame_id = frame
    msg.child_frame_id = child
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z = (float(x) for x in pose7[:3])
    o.x, o.y, o.z, o.w = (float(x) for x in pose7[3:7])
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    lin.x, lin.y, lin.z = (float(x) for x in twist6[:3])
    ang.x, ang.y, ang.z = (float(x) for x in twist6[3:6])
    return msg
