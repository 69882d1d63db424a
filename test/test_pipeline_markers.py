# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Task, drift, momentum and marker outputs as the processor sends them, against references."""
import logging

from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped, WrenchStamped
import numpy as np
import pinocchio as pin
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from support.kinematics_reference import expected_twists, placement, random_state
from support.messages import joint_values, odometry, stamp
from support.recording_sink import RecordingSink
from support.robots import DEMO_URDF
from visualization_msgs.msg import Marker, MarkerArray
from wbk_ros.core import RobotModel
from wbk_ros.core.support_polygon import support_polygon
from wbk_ros.pipeline.config.parameters import config_from_values, config_values
from wbk_ros.pipeline.encode.markers import GREEN, GREY, RED
from wbk_ros.pipeline.health.diagnostics import take_snapshot
from wbk_ros.pipeline.ingest.logs import ThrottledLog
from wbk_ros.pipeline.ingest.processor import InputProcessor

DEMO = RobotModel.from_file(DEMO_URDF)
SOLES = ['l_sole', 'r_sole']
HANDS = ['l_hand', 'r_hand']
MS = 1_000_000


def processor(model, **parameters):
    sink = RecordingSink()
    p = InputProcessor(config_from_values(parameters), sink, lambda: 0,
                       ThrottledLog(logging.getLogger('test')))
    p.use_model(model)
    return p, sink


def feed(p, model, q, v, at=1.0, receipt_ns=0):
    p.on_odometry(serialize_message(odometry(q[:7], v[:6], model.root_link, at)))
    names, positions, velocities = joint_values(model, q, v)
    msg = JointState(name=names, position=positions, velocity=velocities)
    msg.header.stamp = stamp(at)
    p.on_joint_state(serialize_message(msg), receipt_ns)


def last(sink, topic, msg_type):
    return deserialize_message(sink.payloads(topic)[-1], msg_type)


def rgba(color):
    return tuple(round(value, 5) for value in (color.r, color.g, color.b, color.a))


def arrays(sink):
    return [deserialize_message(payload, MarkerArray) for payload in sink.payloads('~/markers')]


@pytest.mark.parametrize('frame', ['LOCAL', 'LOCAL_WORLD_ALIGNED', 'WORLD'])
def test_task_topics_carry_the_poses_twists_and_jacobian_of_the_task_frames(talos, frame):
    tasks = ['gripper_left_base_link', 'gripper_right_base_link', 'left_sole_link']
    p, sink = processor(talos, task_frames=tasks, reference_frame=frame,
                        publish_jacobians=True, markers_rate=0.0)
    q, v = random_state(talos, np.random.default_rng(3))
    feed(p, talos, q, v)
    jacobian = last(sink, '~/task_jacobian', Float64MultiArray)
    assert [(d.label, d.size) for d in jacobian.layout.dim] == [('row', 18), ('column', 38)]
    matrix = np.array(jacobian.data).reshape(18, talos.nv)
    for i, task in enumerate(tasks):
        pose = last(sink, f'~/tasks/{task}/pose', PoseStamped)
        assert pose.header.frame_id == 'odom' and pose.header.stamp == stamp(1.0)
        p_ = pose.pose
        got = pin.XYZQUATToSE3(np.array([p_.position.x, p_.position.y, p_.position.z,
                                         p_.orientation.x, p_.orientation.y, p_.orientation.z,
                                         p_.orientation.w]))
        assert np.allclose(got.homogeneous, placement(talos, q, task).homogeneous, atol=1e-12)
        twist = last(sink, f'~/tasks/{task}/twist', TwistStamped)
        assert twist.header.frame_id == (task if frame == 'LOCAL' else 'odom')
        t = twist.twist
        values = np.array([t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y,
                           t.angular.z])
        expected = expected_twists(talos, q, v, task)[frame]
        assert np.abs(values - expected).max() < 1e-6 * np.abs(expected).max()
        assert np.allclose(matrix[6 * i:6 * i + 6] @ v, values, atol=1e-9)


def test_drift_and_momentum_topics_carry_the_core_numbers(solo12):
    p, sink = processor(solo12, contact_frames=['FL_FOOT', 'HR_FOOT'], task_frames=['FR_FOOT'],
                        publish_drift=True, publish_momentum=True, publish_jacobians=True,
                        markers_rate=0.0)
    q, v = random_state(solo12, np.random.default_rng(6))
    feed(p, solo12, q, v)
    k = p.last_result.kinematics
    drift = last(sink, '~/contact_drift', Float64MultiArray)
    assert [(d.label, d.size) for d in drift.layout.dim] == [('contact', 2), ('component', 3)]
    assert np.array_equal(np.array(drift.data), k.contact_drift())
    task = last(sink, '~/task_drift', Float64MultiArray)
    assert np.array_equal(np.array(task.data), k.task_drift().reshape(-1))
    angular = last(sink, '~/angular_momentum', Vector3Stamped)
    assert angular.header.frame_id == 'odom'
    assert np.array_equal([angular.vector.x, angular.vector.y, angular.vector.z],
                          k.centroidal_momentum()[3:])
    matrix = np.array(last(sink, '~/centroidal_momentum_matrix', Float64MultiArray).data)
    assert np.allclose(matrix.reshape(6, -1) @ v, k.centroidal_momentum(), atol=1e-12)


def wrench(frame, force, at):
    msg = WrenchStamped()
    msg.header.frame_id, msg.header.stamp = frame, stamp(at)
    msg.wrench.force.z = float(force)
    return serialize_message(msg)


def standing_demo():
    q, v = DEMO.neutral(), np.zeros(DEMO.nv)
    q[2] = 0.9
    return q, v


def test_markers_show_the_com_the_support_polygon_arrows_by_state_and_task_axes():
    p, sink = processor(DEMO, contact_frames=SOLES + ['l_hand'], task_frames=HANDS,
                        contact_detection='wrench', slip_threshold=0.05)
    q, v = standing_demo()
    v[DEMO.joint_slots['r_knee'].idx_v] = 1.0
    for frame, load in (('l_sole', 300.0), ('r_sole', 300.0), ('l_hand', 0.0)):
        p.on_wrench(frame, wrench('base_link', load, 1.0))
    feed(p, DEMO, q, v)
    first, = arrays(sink)
    assert first.markers[0].action == Marker.DELETEALL
    markers = {(m.ns, m.id): m for m in first.markers[1:]}
    assert set(markers) == {('com', 0), ('com_projection', 0), ('support_polygon', 0),
                            ('contact_velocity', 0), ('contact_velocity', 1),
                            ('contact_velocity', 2), ('task_axes', 0), ('task_axes', 1),
                            ('task_axes', 2), ('task_axes', 3), ('task_axes', 4),
                            ('task_axes', 5)}
    for marker in first.markers[1:]:
        assert (marker.header.frame_id, marker.header.stamp) == ('odom', stamp(1.0))
    k = p.last_result.kinematics
    com = markers[('com', 0)].pose.position
    assert np.allclose([com.x, com.y, com.z], k.com())
    soles = np.array([placement(DEMO, q, sole).translation for sole in SOLES])
    hull = support_polygon(soles[:, :2])
    polygon = markers[('support_polygon', 0)]
    corners = np.array([[point.x, point.y, point.z] for point in polygon.points])
    assert polygon.type == Marker.LINE_STRIP and np.allclose(corners[0], corners[-1])
    assert {tuple(np.round(c, 12)) for c in corners[:-1, :2]} == {
        tuple(np.round(c, 12)) for c in hull}
    assert np.allclose(corners[:, 2], soles[:, 2].min())
    projection = markers[('com_projection', 0)].pose.position
    assert np.allclose([projection.x, projection.y, projection.z],
                       [*k.com()[:2], soles[:, 2].min()])
    colors = [rgba(markers[('contact_velocity', i)].color) for i in range(3)]
    assert colors == [rgba(GREEN), rgba(RED), rgba(GREY)]
    right = markers[('contact_velocity', 1)].points
    start, end = (np.array([point.x, point.y, point.z]) for point in right)
    assert np.allclose(start, soles[1])
    assert np.allclose((end - start) / np.linalg.norm(end - start),
                       k.contact_world_velocities()[1] / np.linalg.norm(
                           k.contact_world_velocities()[1]))
    x_axis = markers[('task_axes', 0)].points
    hand = placement(DEMO, q, 'l_hand')
    assert np.allclose([x_axis[1].x - x_axis[0].x, x_axis[1].y - x_axis[0].y,
                        x_axis[1].z - x_axis[0].z], 0.1 * hand.rotation[:, 0])
    margin = take_snapshot(p, 1.0, now_ns=0).contacts.values['CoM to support polygon edge [m]']
    a, b, c = soles[0, :2], soles[1, :2], k.com()[:2]
    t = np.clip(np.dot(c - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    assert float(margin) == pytest.approx(-np.linalg.norm(c - a - t * (b - a)), abs=1e-3)


def test_markers_keep_their_ids_honour_the_rate_and_start_anew_after_a_change():
    p, sink = processor(DEMO, contact_frames=SOLES, task_frames=HANDS, markers_rate=30.0)
    q, v = standing_demo()
    for i, receipt_ms in enumerate((0, 10, 20, 34, 40, 70)):
        feed(p, DEMO, q, v, at=1.0 + 0.001 * i, receipt_ns=receipt_ms * MS)
    sent = arrays(sink)
    assert [array.markers[-1].header.stamp for array in sent] == [
        stamp(1.0), stamp(1.003), stamp(1.005)]
    keys = [[(m.ns, m.id) for m in array.markers if m.action != Marker.DELETEALL]
            for array in sent]
    assert keys[0] == keys[1] == keys[2]
    assert [array.markers[0].action == Marker.DELETEALL for array in sent] == [
        True, False, False]
    p.reconfigure(config_from_values({**config_values(p.config), 'task_frames': ('l_hand',)}),
                  {'task_frames'})
    feed(p, DEMO, q, v, at=1.1, receipt_ns=200 * MS)
    p.use_model(RobotModel.from_file(DEMO_URDF))
    feed(p, DEMO, q, v, at=1.2, receipt_ns=400 * MS)
    after = arrays(sink)[3:]
    assert [array.markers[0].action for array in after] == [Marker.DELETEALL] * 2
    assert sum(m.ns == 'task_axes' for m in after[0].markers) == 3


def test_with_nothing_asked_for_no_controller_output_is_opened():
    p, sink = processor(DEMO, contact_frames=SOLES, markers_rate=0.0)
    q, v = standing_demo()
    feed(p, DEMO, q, v)
    topics = {topic for topic, _, _ in sink.sent}
    assert not any(t.startswith(('~/tasks', '~/task_', '~/contact_drift', '~/angular',
                                 '~/centroidal', '~/markers')) for t in topics)
    assert p.encoder.controller is None and p.encoder.markers is None


def test_with_no_contact_in_stance_the_com_projection_goes_with_the_polygon():
    p, sink = processor(DEMO, contact_frames=SOLES, contact_detection='wrench')
    q, v = standing_demo()
    feed(p, DEMO, q, v)
    markers = {(m.ns, m.id): m for m in arrays(sink)[-1].markers}
    assert markers[('support_polygon', 0)].action == Marker.DELETE
    assert markers[('com_projection', 0)].action == Marker.DELETE
    assert markers[('com', 0)].action == Marker.ADD
