# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The node against the bare transport of its own outputs, alone: interleaved 10 s rounds at 1 kHz.

The end-to-end stage of `make bench` for one robot, without the other stages: quicker to
repeat while profiling.
"""

import argparse
import os
from pathlib import Path
import sys

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / 'test'))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(os.getpid() % 90 + 5))

import run_bench  # noqa: E402, I100 (after the sys.path set-up)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--robot', default='talos', choices=sorted(run_bench.ROBOTS))
    parser.add_argument('--rounds', type=int, default=2)
    parser.add_argument('--seconds', type=float, default=10.0)
    options = parser.parse_args()
    result = run_bench.transport_stage(options.robot, options.rounds, options.seconds)
    run_bench.print_end_to_end(result, options.seconds)
    return 0


if __name__ == '__main__':
    sys.exit(main())
