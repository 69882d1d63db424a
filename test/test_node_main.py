# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The wbk_node console script: bad start-up exits non-zero in one line; SIGTERM exits 0."""
from pathlib import Path
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import numpy as np
import pinocchio as pin
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from support.kinematics_reference import expected_twists, placement, random_state
from support.messages import joint_state_of, odometry
from support.robots import DEMO_URDF, robot_urdf
from wbk_ros.core import RobotModel


WBK_NODE = str(Path(sys.executable).parent / 'wbk_node')
ANYMAL_C = 'anymal_c_simple_description/urdf/anymal.urdf'


def run_node(*ros_args: str, timeout: float = 30) -> subprocess.CompletedProcess:
    return subprocess.run([WBK_NODE, '--ros-args', *ros_args], capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.parametrize('ros_args, named', [
    (['-p', 'contact_model:=line'], 'contact_model'),
    (['-p', 'reference_frame:=BODY'], 'reference_frame'),
    (['-p', 'publish_rate:=-5.0'], 'publish_rate'),
    (['-p', 'odom_timeout:=-0.1'], 'odom_timeout'),
    (['-p', 'contact_frames:=[l_sole, left_toe]'], 'contact_frames'),
    (['-p', 'links:=[nope]'], 'links'),
    (['-p', 'base_frame:=l_foot'], 'base_frame'),
])
def test_invalid_parameters_exit_non_zero_naming_the_parameter(ros_args, named):
    result = run_node('-p', f'urdf_path:={DEMO_URDF}', *ros_args)
    assert result.returncode == 1
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and f'"{named}"' in lines[0], result.stderr


def test_bad_model_exits_non_zero_with_one_line():
    result = run_node('-p', 'urdf_path:=/nonexistent/robot.urdf')
    assert result.returncode == 1
    assert result.stderr.strip().count('\n') == 0
    assert 'URDF file not found: /nonexistent/robot.urdf' in result.stderr


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT])
def test_signal_gives_a_clean_exit(sig):
    process = subprocess.Popen([WBK_NODE, '--ros-args', '-p', f'urdf_path:={DEMO_URDF}'],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 20
    line = ''
    while 'model' not in line and time.monotonic() < deadline:
        line = process.stderr.readline()
    assert 'wbk_demo_humanoid' in line
    time.sleep(0.5)  # spinning: rclpy itself can crash on a signal during its start-up
    process.send_signal(sig)
    assert process.wait(timeout=20) == 0, process.stderr.read()


ANYMAL_FEET = ['LF_FOOT', 'RF_FOOT', 'LH_FOOT', 'RH_FOOT']


def test_anymal_from_the_console_script_poses_and_foot_residuals():
    """Run the node on ANYmal C, whose links and joints share names (LF_HAA), end to end."""
    model = RobotModel.from_file(robot_urdf(ANYMAL_C))
    q, v = random_state(model, np.random.default_rng(4))
    joints = joint_state_of(model, q, v, at=3.0)
    odom = odometry(q[:7], v[:6], model.root_link, at=3.0)
    process = subprocess.Popen(
        [WBK_NODE, '--ros-args', '-p', f'urdf_path:={robot_urdf(ANYMAL_C)}',
         '-p', f'contact_frames:=[{", ".join(ANYMAL_FEET)}]'],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('anymal_tester', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    poses, residuals = [], []
    node.create_subscription(PoseArray, 'wbk/link_poses', poses.append, 10)
    node.create_subscription(Float64MultiArray, 'wbk/contact_residual', residuals.append, 10)
    pub_odom = node.create_publisher(Odometry, 'odom', 10)
    pub_joints = node.create_publisher(JointState, 'joint_states', 10)
    try:
        deadline = time.monotonic() + 30
        while not (poses and residuals) and time.monotonic() < deadline:
            assert process.poll() is None, process.stderr.read()
            if pub_joints.get_subscription_count() and pub_odom.get_subscription_count():
                pub_odom.publish(odom)
                executor.spin_once(timeout_sec=0.05)
                pub_joints.publish(joints)
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
        process.send_signal(signal.SIGINT)
        code = process.wait(timeout=20)
    assert poses and residuals, 'no output from wbk_node on ANYmal C'
    assert code == 0
    for name, pose in zip(model.link_names, poses[-1].poses):
        got = pin.XYZQUATToSE3(np.array([pose.position.x, pose.position.y, pose.position.z,
                                         pose.orientation.x, pose.orientation.y,
                                         pose.orientation.z, pose.orientation.w]))
        assert got.isApprox(placement(model, q, name), 1e-9), name
    residual = np.array(residuals[-1].data).reshape(4, 3)
    for row, foot in zip(residual, ANYMAL_FEET):
        expected = expected_twists(model, q, v, foot)['LOCAL_WORLD_ALIGNED'][:3]
        np.testing.assert_allclose(row, expected, atol=1e-6, err_msg=foot)
