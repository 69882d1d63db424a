# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Core, estimation and demo gait never import rclpy; wire, pipeline and bag never rclpy.node."""
import subprocess
import sys

import pytest
from support.robots import PACKAGE_DIR

BLOCK_RCLPY = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name == "rclpy" or name.startswith("rclpy."):
            raise ImportError("rclpy is blocked in this test")
sys.meta_path.insert(0, Block())
import wbk_ros.core, wbk_ros.demo.gait, wbk_ros.estimation.invariant_ekf
from wbk_ros.core import RobotModel, RobotState, WholeBodyKinematics
model = RobotModel.from_file("config/demo_humanoid.urdf")
WholeBodyKinematics(model).update(RobotState(model).q)
assert not any(m.startswith("rclpy") for m in sys.modules)
print("core ok")
"""


BLOCK_RCLPY_NODE = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name in ("rclpy.node", "rclpy.executors") or name.startswith("wbk_ros.node"):
            raise ImportError(name + " is blocked in this test")
sys.meta_path.insert(0, Block())
import wbk_ros.wire.inputs, wbk_ros.wire.templates, wbk_ros.pipeline.ingest.processor
import wbk_ros.pipeline.health.diagnostics, wbk_ros.bag.cli, wbk_ros.bag.run.driver
import wbk_ros.demo.record
assert not any(m in sys.modules for m in ("rclpy.node", "rclpy.executors"))
print("layers ok")
"""


def run_blocked(script: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-c', script], cwd=PACKAGE_DIR, capture_output=True,
                          text=True, timeout=60)


@pytest.mark.parametrize('script, printed', [(BLOCK_RCLPY, 'core ok'),
                                             (BLOCK_RCLPY_NODE, 'layers ok')],
                         ids=['core without rclpy', 'wire, pipeline, bag without rclpy.node'])
def test_layers_import_and_run_without_what_they_must_not_use(script, printed):
    result = run_blocked(script)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == printed


@pytest.mark.parametrize('script, first', [
    (BLOCK_RCLPY, ('import wbk_ros.core,', 'import rclpy, wbk_ros.core,')),
    (BLOCK_RCLPY_NODE, ('import wbk_ros.wire.inputs,',
                        'import wbk_ros.node.node, wbk_ros.wire.inputs,'))])
def test_each_block_really_blocks(script, first):
    result = run_blocked(script.replace(*first))
    assert result.returncode != 0 and 'blocked' in result.stderr
