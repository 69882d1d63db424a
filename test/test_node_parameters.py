# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Parameters as a robot stack and the ros2 command line send them, through the node's services."""
from pathlib import Path
import signal
import subprocess
import sys
import time

import pinocchio as pin
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import Parameter
from support.harness import Harness
from support.messages import joint_state, odometry
from support.robots import DEMO_URDF, fixture_urdf, robot_urdf, SOLO12
from wbk_ros.core import RobotModel

WBK_NODE = str(Path(sys.executable).parent / 'wbk_node')
MODEL = RobotModel.from_file(DEMO_URDF)
DEMO_WEIGHT_N = 9.81 * pin.computeTotalMass(
    pin.buildModelFromUrdf(str(DEMO_URDF), pin.JointModelFreeFlyer()))
"""m g of the demo robot, from Pinocchio's own reading of its URDF: on = m g / (2 n), n = 2."""
LEGS = [n for n in MODEL.joint_names if n.startswith(('l_', 'r_'))]
UPPER = [n for n in MODEL.joint_names if n not in LEGS]
POSE = [0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 1.0]


def call(h, service_type, name, request):
    client = h.tester.create_client(service_type, name)
    assert client.wait_for_service(timeout_sec=5)
    future = client.call_async(request)
    assert h.spin_until(future.done)
    return future.result()


def set_remote(h, name, value: ParameterValue):
    """Set a parameter through /wbk/set_parameters, as `ros2 param set` does."""
    request = SetParameters.Request(parameters=[ParameterMsg(name=name, value=value)])
    return call(h, SetParameters, '/wbk/set_parameters', request).results[0]


def get_remote(h, name) -> ParameterValue:
    """Get a parameter through /wbk/get_parameters, as `ros2 param get` does."""
    return call(h, GetParameters, '/wbk/get_parameters',
                GetParameters.Request(names=[name])).values[0]


def test_an_empty_list_of_any_type_resets_a_string_list(demo):
    assert get_remote(demo, 'links').type == ParameterType.PARAMETER_STRING_ARRAY
    result = set_remote(demo, 'links', ParameterValue(
        type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=['l_sole']))
    assert result.successful
    result = set_remote(demo, 'links', ParameterValue(type=ParameterType.PARAMETER_BOOL_ARRAY))
    assert result.successful, result.reason
    value = get_remote(demo, 'links')
    assert (value.type, list(value.string_array_value)) == (
        ParameterType.PARAMETER_STRING_ARRAY, [])
    assert demo.node.config.links == ()


def test_an_integer_is_taken_for_a_double_and_other_types_refused_naming_the_type(demo):
    result = set_remote(demo, 'publish_rate', ParameterValue(
        type=ParameterType.PARAMETER_INTEGER, integer_value=50))
    assert result.successful
    value = get_remote(demo, 'publish_rate')
    assert (value.type, value.double_value) == (ParameterType.PARAMETER_DOUBLE, 50.0)
    result = set_remote(demo, 'publish_rate', ParameterValue(
        type=ParameterType.PARAMETER_STRING, string_value='fast'))
    assert not result.successful
    assert result.reason == 'parameter "publish_rate" must be a double, got str \'fast\''


def test_contact_frames_whose_topics_collide_are_refused_naming_both():
    h = Harness({'urdf_path': str(fixture_urdf('token_collision.urdf'))})
    try:
        result = h.node.set_parameters([Parameter('contact_frames', value=['l_sole', 'l.sole'])])
        assert not result[0].successful
        assert '"l_sole" and "l.sole" both become topic token "l_sole"' in result[0].reason
    finally:
        h.close()


@pytest.mark.parametrize('frames, reason', [
    (['l_sole', 'l_sole'], 'parameter "task_frames" names "l_sole" twice'),
    (['l.sole', 'l_sole'], 'parameter "task_frames": task frame "l.sole" not found in robot '
                           'model "wbk_demo_humanoid"')])
def test_a_duplicate_or_a_missing_frame_is_said_before_any_token_check(demo, frames, reason):
    result = demo.node.set_parameters([Parameter('task_frames', value=frames)])
    assert not result[0].successful
    assert result[0].reason.startswith(reason), result[0].reason


def test_a_description_that_does_not_fit_the_frames_is_refused_and_counted(demo):
    result = demo.node.set_parameters([Parameter(
        'robot_description', value=robot_urdf(SOLO12).read_text())])
    assert not result[0].successful
    assert 'contact frame "l_sole" not found in robot model "solo"' in result[0].reason
    assert demo.node.health.events['description_rejected'] == 1
    assert demo.node.model.name == MODEL.name
    assert demo.diagnostics()['model'][2]['descriptions refused'] == '1'


def test_a_parameter_change_keeps_the_held_state(demo):
    demo.send(odometry(POSE, [0] * 6, 'base_link', 1.0), None)
    demo.send(None, joint_state(UPPER, [0.1] * len(UPPER), [0.0] * len(UPPER), 1.0), False)
    demo.send(None, joint_state(LEGS, [0.1] * len(LEGS), [0.0] * len(LEGS), 1.0))
    for name, value in (('reference_frame', 'LOCAL'), ('contact_model', 'surface'),
                        ('contact_frames', ['l_sole']), ('links', ['l_sole'])):
        assert demo.node.set_parameters([Parameter(name, value=value)])[0].successful
        poses = demo.send(None, joint_state(LEGS, [0.2] * len(LEGS), [0.0] * len(LEGS), 2.0))
        assert poses.header.stamp.sec == 2, name


def test_diagnostics_carry_the_fully_qualified_node_name():
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from diagnostic_msgs.msg import DiagnosticArray
    from wbk_ros.node import WbkNode
    context = Context()
    rclpy.init(context=context)
    try:
        nodes = [WbkNode(namespace=ns, context=context, parameter_overrides=[
            Parameter('urdf_path', value=str(DEMO_URDF))]) for ns in ('/robot1', '/robot2')]
        tester = rclpy.create_node('tester', context=context)
        names = set()
        tester.create_subscription(DiagnosticArray, '/diagnostics', lambda msg: names.update(
            (s.name, s.hardware_id) for s in msg.status), 10)
        executor = SingleThreadedExecutor(context=context)
        for node in (*nodes, tester):
            executor.add_node(node)
        deadline = time.monotonic() + 5
        while len(names) < 8 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert {name for name, _ in names} == {f'/robot{i}/wbk: {part}' for i in (1, 2)
                                               for part in ('model', 'inputs', 'contacts',
                                                            'compute')}
        assert {hardware for _, hardware in names} == {MODEL.name}
    finally:
        rclpy.shutdown(context=context)


@pytest.mark.parametrize('ros_args, line', [
    (['-p', 'contact_frames:=l_sole'],
     'parameter "contact_frames" must be a string list, got str \'l_sole\''),
    (['-p', f'urdf_path:={fixture_urdf("token_collision.urdf")}',
      '-p', 'contact_frames:=[foot.left-1, foot_left_1]'],
     'parameter "contact_frames": "foot.left-1" and "foot_left_1" both become topic token '
     '"foot_left_1"'),
    (['-p', 'contact_frames:=[l_sole, r_sole]', '-p', 'contact_detection:=wrench',
      '-p', 'contact_force_off:=500.0'],
     'parameter "contact_force_off" (500 N) must be below "contact_force_on" (derived '
     f'{DEMO_WEIGHT_N / 4:.1f} N) for model "wbk_demo_humanoid"'),
])
def test_a_bad_type_at_start_up_exits_1_in_one_line(ros_args, line):
    result = subprocess.run([WBK_NODE, '--ros-args', '-p', f'urdf_path:={DEMO_URDF}',
                             *ros_args], capture_output=True, text=True, timeout=30)
    assert result.returncode == 1
    lines = [entry for entry in result.stderr.splitlines() if entry.strip()]
    assert len(lines) == 1 and lines[0].endswith(line), result.stderr


SPINNING = 0.5
"""Seconds after the model line by which the node spins: a SIGINT within the first few
milliseconds can end rclpy's events executor with SIGABRT (its own start-up race)."""


def test_an_integer_for_a_double_starts():
    process = subprocess.Popen([WBK_NODE, '--ros-args', '-p', f'urdf_path:={DEMO_URDF}',
                                '-p', 'publish_rate:=50'], stderr=subprocess.PIPE, text=True)
    try:
        assert 'model "wbk_demo_humanoid"' in process.stderr.readline()
        time.sleep(SPINNING)
    finally:
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=20)
    assert process.returncode == 0, err


def loaded(pid: int, library: str) -> bool:
    """Tell whether a process has mapped a shared library (its imports have reached it)."""
    try:
        return library in Path(f'/proc/{pid}/maps').read_text()
    except OSError:
        return False


@pytest.mark.parametrize('library, then', [('_rclpy_pybind11', 0.0), ('pinocchio', 0.0),
                                           ('_rclpy_pybind11', 0.1)])
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_imports_run_exits_quietly_with_0(sig, library, then):
    process = subprocess.Popen([WBK_NODE, '--ros-args', '-p', f'urdf_path:={DEMO_URDF}'],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 20
    while not loaded(process.pid, library) and time.monotonic() < deadline:
        time.sleep(0.001)
    time.sleep(then)
    process.send_signal(sig)
    _, err = process.communicate(timeout=20)
    assert process.returncode == 0 and 'Traceback' not in err, err
