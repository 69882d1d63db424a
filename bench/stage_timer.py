# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Run wbk_node with the CPU time of its pipeline stages counted; written to a file at exit.

`python stage_timer.py OUT [wbk_node arguments]`. Each stage (a method below) is wrapped to add
the thread CPU time it took (`time.thread_time_ns`, about 1.4 us per reading here) and its
calls. With `WBK_STAGES_IDLE=1` the two input callbacks return at once: what remains is the
executor taking the messages.
"""

import atexit
import importlib
import json
import os
import sys
import time

STAGES = (
    'wbk_ros.pipeline.ingest.processor:InputProcessor.on_joint_state',
    'wbk_ros.pipeline.ingest.processor:InputProcessor.on_odometry',
    'wbk_ros.wire.inputs:JointStateReader.read',
    'wbk_ros.core.state:RobotState.set_joints',
    'wbk_ros.wire.inputs:OdometryReader.read',
    'wbk_ros.core.state:RobotState.set_base',
    'wbk_ros.pipeline.ingest.processor:InputProcessor._publish',
    'wbk_ros.pipeline.estimate.estimator:Estimator.kinematics_of',
    'wbk_ros.core.kinematics:WholeBodyKinematics.update',
    'wbk_ros.pipeline.encode.encoder:OutputEncoder.send_link_poses',
    'wbk_ros.pipeline.estimate.estimator:Estimator.judge',
    'wbk_ros.pipeline.estimate.contact_tracker:ContactTracker.update',
    'wbk_ros.pipeline.encode.encoder:OutputEncoder.send',
    'wbk_ros.pipeline.encode.markers:MarkerOutput.send',
)
"""module:Class.method of each stage timed, outermost first; one a checkout lacks is skipped."""


def wrap(spec: str, totals: dict) -> None:
    """Replace the method named by `spec` with one that counts its calls and CPU time."""
    module_name, _, qualified = spec.partition(':')
    class_name, _, method_name = qualified.partition('.')
    owner = getattr(importlib.import_module(module_name), class_name)
    method = getattr(owner, method_name, None)
    if method is None:
        return
    counts = totals[qualified] = [0, 0]
    clock = time.thread_time_ns

    def timed(*args, **kwargs):
        started = clock()
        try:
            return method(*args, **kwargs)
        finally:
            counts[0] += 1
            counts[1] += clock() - started
    setattr(owner, method_name, timed)


def idle() -> None:
    """Make both input callbacks return at once."""
    from wbk_ros.pipeline.ingest.processor import InputProcessor
    InputProcessor.on_joint_state = lambda self, *args: None
    InputProcessor.on_odometry = lambda self, *args: None


def main() -> int:
    out, argv = sys.argv[1], [sys.argv[0], *sys.argv[2:]]
    totals: dict = {}
    if os.environ.get('WBK_STAGES_IDLE'):
        idle()
    else:
        for spec in STAGES:
            wrap(spec, totals)
    atexit.register(lambda: open(out, 'w').write(json.dumps(totals)))
    from wbk_ros.node.main import main as node_main
    return node_main(argv)


if __name__ == '__main__':
    sys.exit(main())
