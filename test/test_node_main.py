# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The wbk_node console script: bad start-up exits non-zero in one line; SIGTERM exits 0."""
from pathlib import Path
import signal
import subprocess
import sys
import time

from conftest import DEMO_URDF
import pytest


WBK_NODE = str(Path(sys.executable).parent / 'wbk_node')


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
