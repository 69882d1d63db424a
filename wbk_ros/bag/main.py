# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
wbk_bag: run wbk_node's pipeline over a recorded bag, faster than real time, without ROS.

Every joint state produces the bytes the node would publish for it, written at its log time
under the node's topic names. Exit codes: 0 done; 1 refused before processing (options,
parameters, model, topics, existing output); 2 the bag is damaged: processed up to the damage,
and the output written up to there is a valid bag.
"""

import argparse
import logging
import os
from pathlib import Path
import sys
from typing import Optional

from wbk_ros.bag.records import BagDamage
from wbk_ros.bag.run import BagRun, Refused

EXIT_REFUSED, EXIT_DAMAGED = 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:
        self.print_usage(sys.stderr)
        self.exit(EXIT_REFUSED, f'{self.prog}: {message}\n')


def _absolute(namespace: str) -> str:
    """Return a namespace as ROS takes it: `robot1` means `/robot1`."""
    return '/' + namespace.strip('/') if namespace.strip('/') else ''


def _rate(text: str) -> float:
    """Return a rate [Hz] >= 0."""
    value = float(text)
    if not value >= 0.0:
        raise argparse.ArgumentTypeError(f'a rate must be >= 0, got {text}')
    return value


def parse_args(argv: list) -> argparse.Namespace:
    parser = _Parser(prog='wbk_bag', description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('input', type=Path, help='rosbag2 directory, or a single .mcap file')
    parser.add_argument('-o', '--output', type=Path, required=True,
                        help='output rosbag2 directory (refused if it exists, see --overwrite)')
    parser.add_argument('--params-file', type=Path, action='append', default=[],
                        help='ROS params file (entries /**, wbk or /<namespace>/wbk)')
    parser.add_argument('-p', dest='assignments', action='append', default=[],
                        metavar='NAME:=VALUE', help="a node parameter, as ros2's -p takes it")
    parser.add_argument('--urdf', type=Path, help='URDF file (sets urdf_path)')
    parser.add_argument('--joint-states', help='JointState topic (default <ns>/joint_states)')
    parser.add_argument('--odom', help='Odometry topic (default <ns>/odom)')
    parser.add_argument('--namespace', default='', type=_absolute,
                        help='the node namespace: outputs under <ns>/wbk/..., inputs in <ns>')
    parser.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap',
                        help='output storage (default mcap)')
    parser.add_argument('--tf', type=_rate, default=30.0, metavar='RATE',
                        help='write /tf and /tf_static at RATE Hz of log time (0: off)')
    parser.add_argument('--copy-all', action='store_true',
                        help='copy every topic of the input (images, /tf, IMU) into the output')
    parser.add_argument('--no-copy-inputs', action='store_true',
                        help='leave the input messages out of the output')
    parser.add_argument('--overwrite', action='store_true', help='replace an existing OUTPUT')
    parser.add_argument('--report', type=Path, metavar='FILE.png',
                        help='plot per contact |J_c v|, CoM height and velocity')
    parser.add_argument('--csv', type=Path, help='write the per-update numbers the plot shows')
    parser.add_argument('--jobs', type=int, default=min(2, os.cpu_count() or 1),
                        help='cores to work on: 2 writes the output bag in a process of its own '
                             '(default: 2 where the machine has them); 1 keeps one core')
    parser.add_argument('--quiet', action='store_true',
                        help='no progress bar, warnings or summary: only a refusal or damage')
    return parser.parse_args(argv)


def main(args: Optional[list] = None) -> int:
    """Run the pipeline over the bag; one line on stderr for a refusal or damage."""
    options = parse_args(sys.argv[1:] if args is None else args)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter('[%(levelname)s] [wbk_bag]: %(message)s'))
    logger = logging.getLogger('wbk_bag')
    logger.addHandler(handler)
    logger.setLevel(logging.ERROR if options.quiet else logging.WARNING)
    logger.propagate = False
    try:
        return _run(options)
    finally:
        logger.removeHandler(handler)


def _run(options: argparse.Namespace) -> int:
    try:
        run = BagRun.prepare(options)
    except Refused as error:
        print(f'wbk_bag: {error}', file=sys.stderr)
        return EXIT_REFUSED
    except BagDamage as damage:
        print(f'wbk_bag: {damage}; no output written', file=sys.stderr)
        return EXIT_DAMAGED
    try:
        damage = run.process()
    except Refused as error:
        run.abandon()
        print(f'wbk_bag: {error}', file=sys.stderr)
        return EXIT_REFUSED
    except BaseException:
        run.abandon()
        raise
    nothing = run.finish()
    if damage is not None:
        print(f'wbk_bag: {damage.said()}', file=sys.stderr)
        return EXIT_DAMAGED
    if nothing is not None:
        print(f'wbk_bag: {nothing}', file=sys.stderr)
        return EXIT_REFUSED
    return 0


if __name__ == '__main__':
    sys.exit(main())
