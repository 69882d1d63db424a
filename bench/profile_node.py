# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Profile wbk_node in its own process under the 1 kHz stream of the end-to-end stage.

By default each pipeline stage's thread CPU time is counted inside the node (stage_timer.py),
beside the CPU of the process's main thread, and again with the input callbacks made empty (the
executor alone). `--py-spy` samples the process with py-spy instead (`--native` for the C
frames); on this executor its samples put most of the callbacks' time in the executor's frame,
which the empty-callback run shows is not where it goes. `--pythonpath` profiles another
checkout of wbk_ros (a worktree of an earlier commit) the same way.
"""

import argparse
from collections import Counter
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile
import time

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / 'test'))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(os.getpid() % 90 + 5))

import end_to_end  # noqa: E402, I100 (after the sys.path set-up)
import run_bench  # noqa: E402
from support.messages import odometry  # noqa: E402
from support.robots import robot_urdf  # noqa: E402
from wbk_ros.core import RobotModel  # noqa: E402


def thread_cpu(pid: int) -> dict:
    """CPU seconds of each thread of a process, by thread id."""
    seconds = {}
    for tid in os.listdir(f'/proc/{pid}/task'):
        with open(f'/proc/{pid}/task/{tid}/stat') as stat:
            fields = stat.read().rsplit(')', 1)[1].split()
        seconds[tid] = (int(fields[11]) + int(fields[12])) / end_to_end.CLOCK_TICKS
    return seconds


class Target:
    """The node under the driver's stream for one measured window."""

    def __init__(self, robot: str, contacts: int, pythonpath: str = ''):
        path, _, all_contacts = run_bench.ROBOTS[robot]
        self.urdf = robot_urdf(path)
        model = RobotModel.from_file(self.urdf)
        q, v, names, positions, velocities = run_bench.inputs(model)
        self.driver_inputs = (list(names), positions.tolist(), velocities.tolist(),
                              odometry(q[:7], v[:6], 'base_link'), [])
        self.node_args = end_to_end.target_command(
            'node', 'events', self.urdf, all_contacts[:contacts], len(model.link_names), {})[1:]
        self.environment = {**os.environ, **({'PYTHONPATH': pythonpath} if pythonpath else {})}

    def run(self, command: list, seconds: float, during=None, environment: dict = None) -> tuple:
        """Drive `command` for `seconds`; return (main thread, whole process) CPU shares."""
        target = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                  env={**self.environment, **(environment or {})})
        driver = end_to_end.Driver(*self.driver_inputs)
        try:
            deadline = time.monotonic() + 30
            while not driver.pub_joints.get_subscription_count() and time.monotonic() < deadline:
                time.sleep(0.05)
            driver.drive(end_to_end.WARM_UP_S)
            before, started = thread_cpu(target.pid), time.monotonic()
            helper = during(target.pid) if during else None
            driver.drive(seconds)
            after, wall = thread_cpu(target.pid), time.monotonic() - started
            if helper is not None:
                helper.wait(timeout=60)
        finally:
            target.terminate()
            target.wait(timeout=10)
            driver.close()
        used = {tid: after[tid] - before.get(tid, 0.0) for tid in after}
        return max(used.values()) / wall, sum(used.values()) / wall


def stages(target: Target, seconds: float) -> None:
    """Print each stage's CPU per call and share of the main thread, and the executor alone."""
    work = Path(tempfile.mkdtemp(prefix='wbk_stages_'))
    try:
        timer = [sys.executable, str(HERE / 'stage_timer.py')]
        out = work / 'stages.json'
        main, process = target.run([*timer, str(out), *target.node_args], seconds)
        idle_main, idle_process = target.run([*timer, str(work / 'idle.json'),
                                              *target.node_args], seconds,
                                             environment={'WBK_STAGES_IDLE': '1'})
        totals = json.loads(out.read_text())
    finally:
        shutil.rmtree(work, ignore_errors=True)
    window = seconds + end_to_end.WARM_UP_S
    print(f'node process {100 * process:.1f} % of a core, main thread {100 * main:.1f} %; '
          f'with empty input callbacks {100 * idle_process:.1f} % and {100 * idle_main:.1f} %')
    print(f'{"stage (thread CPU, timer included)":<44}{"calls/s":>9}{"us/call":>9}'
          f'{"% main":>8}')
    for name, (calls, nanoseconds) in totals.items():
        if calls:
            print(f'{name:<44}{calls / window:>9.0f}{nanoseconds / calls / 1e3:>9.1f}'
                  f'{100 * nanoseconds / 1e9 / window / main:>8.1f}')


def py_spy(target: Target, seconds: float, native: bool, top: int) -> None:
    """Print py-spy's top entries by self and total share."""
    work = Path(tempfile.mkdtemp(prefix='wbk_profile_'))
    stacks = work / 'stacks.txt'
    spy = shutil.which('py-spy', path=str(Path(sys.executable).parent)) or 'py-spy'

    def record(pid: int) -> subprocess.Popen:
        return subprocess.Popen([spy, 'record', '--pid', str(pid), '--format', 'raw', '--rate',
                                 '250', '--duration', str(int(seconds) - 1), '--output',
                                 str(stacks), *(['--native'] if native else [])],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        target.run([str(Path(sys.executable).parent / 'wbk_node'), *target.node_args], seconds,
                   during=record)
        own, total, samples = collapsed_shares(stacks)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for title, counts in (('self', own), ('total', total)):
        print(f'py-spy, {samples} samples: top {top} by {title} share')
        for frame, count in counts.most_common(top):
            print(f'  {100 * count / samples:5.1f} %  {frame}')


def collapsed_shares(path: Path) -> tuple:
    """(self, total) sample counts per frame of py-spy's collapsed stacks, and the samples."""
    own, total, samples = Counter(), Counter(), 0
    for line in path.read_text().splitlines():
        stack, _, count = line.rpartition(' ')
        frames = [frame.split(' (')[0] for frame in stack.split(';')]
        samples += int(count)
        own[frames[-1]] += int(count)
        for frame in set(frames):
            total[frame] += int(count)
    return own, total, samples


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--robot', default='talos', choices=sorted(run_bench.ROBOTS))
    parser.add_argument('--contacts', type=int, default=2)
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--py-spy', action='store_true', help='sample with py-spy instead')
    parser.add_argument('--native', action='store_true', help='py-spy: the C frames too')
    parser.add_argument('--top', type=int, default=10)
    parser.add_argument('--pythonpath', default='', help='profile the wbk_ros found here')
    options = parser.parse_args()
    target = Target(options.robot, options.contacts, options.pythonpath)
    checkout = f', wbk_ros from {options.pythonpath}' if options.pythonpath else ''
    print(f'{options.robot}, {options.contacts} contacts, {options.seconds:g} s at 1 kHz '
          f'(joint states; odometry at 500 Hz){checkout}')
    if options.py_spy:
        py_spy(target, options.seconds, options.native, options.top)
    else:
        stages(target, options.seconds)
    return 0


if __name__ == '__main__':
    sys.exit(main())
