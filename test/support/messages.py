# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Input messages built from plain numbers, for tests."""

import math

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


def joint_values(model, q, v) -> tuple:
    """(names, positions, velocities) of a model's independent joints at (q, v), by name."""
    from wbk_ros.core.model import JointKind
    names = list(model.joint_names)
    positions = [math.atan2(q[slot.idx_q + 1], q[slot.idx_q])
                 if slot.kind is JointKind.UNBOUNDED else q[slot.idx_q]
                 for slot in (model.joint_slots[name] for name in names)]
    return names, positions, [v[model.joint_slots[name].idx_v] for name in names]


def joint_state_of(model, q, v, at: float = 1.0) -> JointState:
    """Return the JointState that carries the joints of (q, v): continuous ones as angles."""
    return joint_state(*joint_values(model, q, v), at)
