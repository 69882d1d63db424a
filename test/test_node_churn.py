# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The node under a robot stack's churn: parameters as `ros2 param set` sends them, new robots."""
import math
import subprocess

import pytest
from rcl_interfaces.msg import ParameterType, ParameterValue
from std_msgs.msg import String
from support.harness import Harness
from support.messages import joint_state, odometry
from support.robots import DEMO_URDF, robot_urdf, SOLO12
from test_node_parameters import get_remote, set_remote, WBK_NODE
from wbk_ros.core import RobotModel
from wbk_ros.demo.gait import SteppingGait

DEMO = RobotModel.from_file(DEMO_URDF)
SOLO_FEET = ['FL_FOOT', 'FR_FOOT', 'HL_FOOT', 'HR_FOOT']


def double(value: float) -> ParameterValue:
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)


def string(value: str) -> ParameterValue:
    return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)


def strings(*values: str) -> ParameterValue:
    return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                          string_array_value=list(values))


def empty() -> ParameterValue:
    """`[]` as `ros2 param set` sends it: an empty bool array."""
    return ParameterValue(type=ParameterType.PARAMETER_BOOL_ARRAY)


def walk(h, t: float, gait=SteppingGait(DEMO), child: str = 'base_link', expect: bool = True):
    sample = gait.sample(t)
    return h.send(odometry(sample.base_pose, sample.base_twist, child, 1 + t),
                  joint_state(gait.joint_names, sample.joint_positions,
                              sample.joint_velocities, 1 + t), expect_poses=expect)


@pytest.mark.parametrize('name, value, reason', [
    ('odom_timeout', math.inf, 'parameter "odom_timeout" must be a finite duration [s] >= 0, '
                               'got inf'),
    ('odom_timeout', math.nan, 'parameter "odom_timeout" must be a finite duration [s] >= 0, '
                               'got nan'),
    ('slip_threshold', math.inf, 'parameter "slip_threshold" must be a finite speed [m/s] >= 0, '
                                 'got inf'),
    ('contact_force_on', math.inf, 'parameter "contact_force_on" must be a finite force [N] '
                                   '>= 0, got inf'),
    ('publish_rate', math.inf, 'parameter "publish_rate" must be a rate [Hz] from 0 to 1000, '
                               'got inf'),
    ('publish_rate', 1e6, 'parameter "publish_rate" must be a rate [Hz] from 0 to 1000, '
                          'got 1e+06'),
    ('markers_rate', math.inf, 'parameter "markers_rate" must be a rate [Hz] from 0 to 1000, '
                               'got inf'),
])
def test_a_double_is_judged_for_what_it_is_used_as(demo, name, value, reason):
    before = get_remote(demo, name).double_value
    result = set_remote(demo, name, double(value))
    assert (result.successful, result.reason) == (False, reason)
    assert get_remote(demo, name).double_value == before
    assert demo.node.health.events['internal_error'] == 0


def test_an_infinite_odom_timeout_leaves_wrench_detection_working(demo):
    assert not set_remote(demo, 'odom_timeout', double(math.inf)).successful
    assert set_remote(demo, 'contact_detection', string('wrench')).successful
    assert set_remote(demo, 'contact_detection', string('fixed')).successful
    assert set_remote(demo, 'contact_detection', string('wrench')).successful
    assert sorted(demo.node._wrench_subscriptions) == ['l_sole', 'r_sole']
    assert demo.node.processor.config.odom_timeout == 0.1
    assert demo.node.health.events['internal_error'] == 0
    assert set_remote(demo, 'publish_rate', double(1000.0)).successful


@pytest.mark.parametrize('name, value, said', [
    ('publish_rate', '.inf', 'parameter "publish_rate" must be a rate [Hz] from 0 to 1000'),
    ('publish_rate', '1e6', 'parameter "publish_rate" must be a rate [Hz] from 0 to 1000'),
    ('odom_timeout', '.inf', 'parameter "odom_timeout" must be a finite duration [s] >= 0'),
])
def test_an_unusable_double_at_start_up_exits_1_in_one_line(name, value, said):
    result = subprocess.run([WBK_NODE, '--ros-args', '-p', f'urdf_path:={DEMO_URDF}', '-p',
                             f'{name}:={value}'], capture_output=True, text=True, timeout=30)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 1 and len(lines) == 1, result.stderr
    assert said in lines[0]


def test_a_change_that_fails_while_it_is_applied_is_undone_whole(demo, monkeypatch):
    walk(demo, 0.0)
    processor = demo.node.processor
    before = processor.config

    def broken(config, changed):
        processor.config = config
        raise RuntimeError('a bug while applying')
    monkeypatch.setattr(processor, 'reconfigure', broken)
    result = set_remote(demo, 'slip_threshold', double(0.2))
    monkeypatch.undo()
    assert demo.node.health.events['internal_error'] == 1
    assert processor.config == before
    assert get_remote(demo, 'slip_threshold').double_value == 0.05, 'the stored value undone'
    assert result.successful
    assert walk(demo, 0.01) is not None


@pytest.mark.parametrize('name, value, reason', [
    ('links', strings('l_sole', 'l_sole'), 'parameter "links" names "l_sole" twice'),
    ('world_frame', string('/odom'), 'parameter "world_frame": a frame id does not start with '
                                     '"/" (tf2 refuses "/odom")'),
    ('world_frame', string('has space'), 'parameter "world_frame": a frame id holds no white '
                                         'space (tf2 refuses "has space")'),
    ('base_frame', string('/base_link'), 'parameter "base_frame": a frame id does not start '
                                         'with "/" (tf2 refuses "/base_link")'),
    ('contact_model', string('plane'), 'parameter "contact_model": "plane" is not one of point, '
                                       'surface'),
])
def test_one_rule_for_duplicates_frame_ids_and_enums(demo, name, value, reason):
    result = set_remote(demo, name, value)
    assert (result.successful, result.reason) == (False, reason)


@pytest.mark.parametrize('name, sent, stored', [
    ('contact_detection', 'WRENCH', 'wrench'), ('contact_model', 'Surface', 'surface'),
    ('reference_frame', 'local', 'LOCAL'), ('reference_frame', 'World', 'WORLD'),
])
def test_every_enum_takes_any_case_and_stores_its_documented_spelling(demo, name, sent, stored):
    result = set_remote(demo, name, string(sent))
    assert result.successful, result.reason
    assert get_remote(demo, name).string_value == stored


def test_a_new_robot_that_fits_no_frame_parameter_is_reached_one_parameter_at_a_time():
    h = Harness({'contact_frames': ['l_sole', 'r_sole'], 'task_frames': ['l_hand']})
    try:
        h.pub_description.publish(String(data=DEMO_URDF.read_text()))
        assert h.spin_until(lambda: h.node.processor.state is not None)
        h.pub_description.publish(String(data=robot_urdf(SOLO12).read_text()))
        assert h.spin_until(lambda: h.node.model is not None and h.node.model.name == 'solo')
        level, message, _ = h.diagnostics()['model']
        assert level == 2 and 'parameter "contact_frames"' in message, message
        assert 'parameter "task_frames"' in message, message
        result = set_remote(h, 'contact_frames', strings(*SOLO_FEET))
        assert result.successful, result.reason
        assert h.node.processor.state is None, 'task_frames still does not fit'
        result = set_remote(h, 'task_frames', empty())
        assert result.successful, result.reason
        assert h.node.processor.state is not None and h.node.processor.model_problem == ''
        assert h.diagnostics()['model'][0] == 0
    finally:
        h.close()


def test_an_identical_description_changes_nothing_and_a_changed_one_keeps_the_held_state():
    h = Harness({'contact_frames': ['l_sole', 'r_sole']})
    try:
        xml = DEMO_URDF.read_text()
        h.pub_description.publish(String(data=xml))
        assert h.spin_until(lambda: h.node.processor.state is not None)
        assert h.connected()
        walk(h, 0.0)
        state, models = h.node.processor.state, h.events.counts['model']
        h.pub_description.publish(String(data=xml))
        h.spin_for(0.3)
        assert h.events.counts['model'] == models and h.node.processor.state is state
        q, v = state.q.copy(), state.v.copy()
        renamed = xml.replace('name="wbk_demo_humanoid"', 'name="wbk_demo_humanoid_v2"', 1)
        h.pub_description.publish(String(data=renamed))
        assert h.spin_until(lambda: h.events.counts['model'] == models + 1)
        held = h.node.processor.state
        assert held is not state and held.base_known and held.joints_complete
        assert (held.q == q).all() and (held.v == v).all()
        before = len(h.received['poses'])
        h.pub_joints.publish(joint_state(['head_yaw'], [0.2], [0.0], 1.01))
        assert h.spin_until(lambda: len(h.received['poses']) == before + 1), 'no pause'
    finally:
        h.close()


def test_when_joint_states_stop_the_inputs_say_so_and_what_needs_updates_goes_stale(demo):
    walk(demo, 0.0)
    demo.spin_for(2.2)
    statuses = demo.diagnostics()
    level, message, _ = statuses['inputs']
    assert level == 1 and message.startswith('no joint states for '), message
    for part in ('contacts', 'compute'):
        assert statuses[part][0] == 3, statuses[part]
        assert statuses[part][1].startswith('no joint states for '), statuses[part]


def test_odometry_refused_for_its_child_frame_is_named_first(demo):
    walk(demo, 0.0)
    reports, t = len(demo.received['diagnostics']), 0.0
    while len(demo.received['diagnostics']) < reports + 2 and t < 5.0:
        t += 0.02
        walk(demo, t, child='imu_link')
        demo.spin_for(0.01)
    inputs, contacts = demo.received['diagnostics'][-1].status[1:3]
    assert ord(inputs.level) == 1 and inputs.message.startswith(
        'odometry refused: child_frame_id "imu_link", expected base_frame "base_link"'), (
        inputs.message)
    values = {kv.key: kv.value for kv in inputs.values}
    assert float(values['odom rate [Hz]']) > 10 and int(values['rejected: wrong_child_frame'])
    assert ord(contacts.level) == 3 and contacts.message.startswith('odometry refused: '), (
        contacts.message)
