# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Offline stage: wbk_bag over a Talos bag against the copy floor, both timed as whole processes.

The copy floor reads the same bag with the same reader and writes the same number and sizes of
output messages (and the copied inputs) with the same writer, computing nothing. Peak memory is
compared between a bag and one ten times as long.
"""

import argparse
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

CONTACTS = '[left_sole_link, right_sole_link]'


def write_talos_bag(path: Path, seconds: float) -> Path:
    from support.bag_files import motion, write_bag
    from support.robots import robot_urdf, TALOS
    from wbk_ros.core import RobotModel
    model = RobotModel.from_file(robot_urdf(TALOS))
    return write_bag(path, motion(model, int(seconds * 1000)), 'mcap',
                     urdf=robot_urdf(TALOS).read_text())


def timed(command: list) -> float:
    """Run a process; return its wall time [s], imports included."""
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - started


def timed_any(command: list) -> float:
    """Run a process that may exit non-zero (a batch's worst bag); return its wall time [s]."""
    started = time.perf_counter()
    subprocess.run(command, stdout=subprocess.DEVNULL)
    return time.perf_counter() - started


def peak_rss_mb(command: list) -> float:
    """Peak RSS [MB] of one run of `command`, measured by a parent of its own."""
    probe = [sys.executable, '-c', (
        'import resource, subprocess, sys; subprocess.run(sys.argv[1:], '
        'stdout=subprocess.DEVNULL); '
        'print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)'), *command]
    return float(subprocess.run(probe, check=True, capture_output=True, text=True).stdout)


def wbk_bag_command(bag: Path, out: Path, jobs: int = 2) -> list:
    return [str(Path(sys.executable).parent / 'wbk_bag'), str(bag), '-o', str(out),
            '-p', f'contact_frames:={CONTACTS}', '--overwrite', '--quiet', '--jobs', str(jobs)]


def floor_command(bag: Path, out: Path, reference: Path) -> list:
    return [sys.executable, str(HERE / 'copy_floor.py'), str(bag), str(out), str(reference)]


def run(seconds: float, rounds: int = 2) -> dict:
    """Time wbk_bag and the copy floor in interleaved rounds; the lowest time of each."""
    work = Path(tempfile.mkdtemp(prefix='wbk_offline_'))
    try:
        bag = write_talos_bag(work / 'talos', seconds)
        long_bag = write_talos_bag(work / 'talos_long', seconds / 10)
        out, floor_out = work / 'out', work / 'floor'
        subprocess.run(wbk_bag_command(bag, out), check=True)
        tool, one_core, floor = [], [], []
        for _ in range(rounds):
            floor.append(timed(floor_command(bag, floor_out, out)))
            shutil.rmtree(floor_out, ignore_errors=True)
            tool.append(timed(wbk_bag_command(bag, out)))
            one_core.append(timed(wbk_bag_command(bag, out, jobs=1)))
        peak_long = peak_rss_mb(wbk_bag_command(bag, out))
        peak_short = peak_rss_mb(wbk_bag_command(long_bag, work / 'short_out'))
        return {'bag_seconds': seconds, 'wbk_bag_s': min(tool), 'floor_s': min(floor),
                'ratio': min(tool) / min(floor), 'real_time_factor': seconds / min(tool),
                'one_core_s': min(one_core), 'one_core_ratio': min(one_core) / min(floor),
                'floor_real_time_factor': seconds / min(floor), 'rounds_wbk_bag_s': tool,
                'rounds_floor_s': floor, 'peak_rss_mb': peak_long,
                'peak_rss_tenth_mb': peak_short, 'peak_growth_mb': peak_long - peak_short,
                'bag_mb': sum(f.stat().st_size for f in bag.iterdir()) / 2**20}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def print_result(result: dict) -> None:
    print(f'offline, Talos {result["bag_seconds"]:.0f} s bag ({result["bag_mb"]:.0f} MB, '
          '1 kHz joint states, 500 Hz odometry, 2 contacts), whole processes:')
    print(f'  copy floor {result["floor_s"]:6.2f} s ({result["floor_real_time_factor"]:.1f}x real '
          f'time)   wbk_bag {result["wbk_bag_s"]:6.2f} s ({result["real_time_factor"]:.1f}x real '
          f'time)   wbk_bag/floor {result["ratio"]:.2f}')
    print(f'  wbk_bag --jobs 1 {result["one_core_s"]:6.2f} s '
          f'({result["bag_seconds"] / result["one_core_s"]:.1f}x real time)   '
          f'wbk_bag --jobs 1/floor {result["one_core_ratio"]:.2f}')
    print(f'  peak RSS {result["peak_rss_mb"]:.0f} MB, {result["peak_rss_tenth_mb"]:.0f} MB for a '
          f'bag a tenth as long: growth {result["peak_growth_mb"]:.0f} MB for 10x the length')


def stage_main(description: str, run_stage, print_stage, seconds: float) -> int:
    """Run a stage alone from the command line (`--seconds` of bag); print it and its JSON."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('--seconds', type=float, default=seconds)
    options = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    result = run_stage(options.seconds)
    print_stage(result)
    print(json.dumps(result))
    return 0


def main() -> int:
    return stage_main(__doc__.splitlines()[1], run, print_result, 60.0)


if __name__ == '__main__':
    sys.exit(main())
