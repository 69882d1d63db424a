# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The core and the demo gait never import rclpy."""

import subprocess
import sys

from conftest import PACKAGE_DIR

BLOCK_RCLPY = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name == "rclpy" or name.startswith("rclpy."):
            raise ImportError("rclpy is blocked in this test")
sys.meta_path.insert(0, Block())
import wbk_ros.core, wbk_ros.demo.gait
from wbk_ros.core import RobotModel, RobotState, WholeBodyKinematics
model = RobotModel.from_file("config/demo_humanoid.urdf")
WholeBodyKinematics(model).update(RobotState(model).q)
assert not any(m.startswith("rclpy") for m in sys.modules)
print("core ok")
"""


def test_core_imports_and_runs_without_rclpy():
    result = subprocess.run([sys.executable, '-c', BLOCK_RCLPY], cwd=PACKAGE_DIR,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == 'core ok'


def test_the_block_really_blocks():
    result = subprocess.run([sys.executable, '-c', BLOCK_RCLPY.replace(
        'import wbk_ros.core,', 'import rclpy, wbk_ros.core,')], cwd=PACKAGE_DIR,
        capture_output=True, text=True, timeout=60)
    assert result.returncode != 0 and 'blocked' in result.stderr


BLOCK_RCLPY_NODE = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name in ("rclpy.node", "rclpy.executors") or name.startswith("wbk_ros.node"):
            raise ImportError(name + " is blocked in this test")
sys.meta_path.insert(0, Block())
import wbk_ros.wire.inputs, wbk_ros.wire.templates, wbk_ros.pipeline.processor
import wbk_ros.pipeline.diagnostics, wbk_ros.bag.main, wbk_ros.bag.run, wbk_ros.demo.record
assert not any(m in sys.modules for m in ("rclpy.node", "rclpy.executors"))
print("layers ok")
"""


def test_wire_pipeline_and_bag_need_no_rclpy_node():
    result = subprocess.run([sys.executable, '-c', BLOCK_RCLPY_NODE], cwd=PACKAGE_DIR,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == 'layers ok'


def test_the_layer_block_really_blocks():
    result = subprocess.run([sys.executable, '-c', BLOCK_RCLPY_NODE.replace(
        'import wbk_ros.wire.inputs,', 'import wbk_ros.node.node, wbk_ros.wire.inputs,')],
        cwd=PACKAGE_DIR, capture_output=True, text=True, timeout=60)
    assert result.returncode != 0 and 'blocked' in result.stderr
