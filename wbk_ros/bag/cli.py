# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
wbk_bag: run wbk_node's pipeline over recorded bags, faster than real time, without ROS.

Every joint state produces the bytes the node would publish for it, written at its log time
under the node's topic names. Exit codes: 0 done; 1 refused before processing (options,
parameters, model, topics, existing output); 2 the bag is damaged: processed up to the damage,
and the output written up to there is a valid bag. Several bags (or a folder of them) are a
batch: each bag's outputs under OUTDIR/<bag name>/, a fleet summary, the worst exit code.
"""

import argparse
import gc
import logging
import os
from pathlib import Path
import sys
from typing import Optional

from wbk_ros.bag.batch import runner as batch
from wbk_ros.bag.batch.bags import IN_BAG_FOLDER, is_batch
from wbk_ros.bag.run.exits import EXIT_INTERRUPTED, EXIT_REFUSED
from wbk_ros.bag.run.settings import RunSettings
from wbk_ros.pipeline.ingest.interrupts import interrupted, note_interrupts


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


def parse_args(argv: list) -> RunSettings:
    """Return the settings the command line asks for; exit 1 with usage where it is unfit."""
    parser = _Parser(prog='wbk_bag', description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('inputs', type=Path, nargs='+', metavar='INPUT',
                        help='rosbag2 directory or .mcap file; several, or a folder of bags, '
                             'make a batch')
    parser.add_argument('-o', '--output', type=Path, required=True,
                        help='output rosbag2 directory (refused if it exists, see --overwrite); '
                             "for a batch, the folder each bag's outputs go under")
    parser.add_argument('--params-file', type=Path, action='append', default=[],
                        help='ROS params file (entries /**, wbk or /<namespace>/wbk)')
    parser.add_argument('-p', dest='assignments', action='append', default=[],
                        metavar='NAME:=VALUE', help="a node parameter, as ros2's -p takes it")
    parser.add_argument('--urdf', type=Path, help='URDF file (sets urdf_path)')
    parser.add_argument('--joint-states', help='JointState topic (default <ns>/joint_states)')
    parser.add_argument('--odom', help='Odometry topic (default <ns>/odom)')
    parser.add_argument('--imu', help='Imu topic, under base_source imu (default <ns>/imu)')
    parser.add_argument('--wrench-prefix', metavar='PREFIX',
                        help='contact wrenches on PREFIX/<frame token>/wrench '
                             '(default <ns>/contacts)')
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
    parser.add_argument('--report', type=Path, nargs='?', const=IN_BAG_FOLDER,
                        metavar='FILE.png',
                        help='plot per contact |J_c v|, CoM height and velocity (a batch: '
                             "no FILE, each in its bag's folder)")
    parser.add_argument('--csv', type=Path, nargs='?', const=IN_BAG_FOLDER,
                        help='write the per-update numbers the plot shows (a batch: no FILE)')
    parser.add_argument('--jobs', type=int, default=None,
                        help='cores to work on. One bag: 2 reads and writes in processes of '
                             'their own (default where the machine has 2), 1 keeps one core. '
                             "A batch: bags at once (default: the machine's cores)")
    parser.add_argument('--ray', nargs='?', const='', default=None, metavar='ADDRESS',
                        help='a batch as Ray tasks, one per bag, on the cluster at ADDRESS '
                             '(none: a local Ray instance of --jobs CPUs)')
    parser.add_argument('--resume', action='store_true',
                        help='a batch: skip the bags whose outputs in OUTPUT are complete')
    parser.add_argument('--quiet', action='store_true',
                        help='no progress bar, warnings or summary: only a refusal or damage')
    options = parser.parse_args(argv)
    if options.jobs is not None and options.jobs < 1:
        parser.error(f'--jobs must be at least 1, got {options.jobs}')
    batch_run = is_batch(options.inputs)
    cores = os.cpu_count() or 1
    fields = vars(options)
    fields.update(inputs=tuple(options.inputs), params_file=tuple(options.params_file),
                  assignments=tuple(options.assignments), batch=batch_run,
                  jobs=options.jobs or (cores if batch_run else min(2, cores)))
    return RunSettings(**fields)


def main(args: Optional[list] = None) -> int:
    """Run the pipeline over the bag; one line on stderr for a refusal or damage."""
    options = parse_args(sys.argv[1:] if args is None else args)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter('[%(levelname)s] [wbk_bag]: %(message)s'))
    logger = logging.getLogger('wbk_bag')
    logger.addHandler(handler)
    logger.setLevel(logging.ERROR if options.quiet else logging.WARNING)
    logger.propagate = False
    note_interrupts()
    try:
        if options.batch:
            return batch.run_batch(options)
        return _run(options)
    except Exception:  # noqa: B902 - an interrupt a library call turned into another error
        if not interrupted():
            raise
        return _interrupted()
    except KeyboardInterrupt:
        return _interrupted()
    finally:
        logger.removeHandler(handler)


def command() -> int:
    """
    Run main() as the `wbk_bag` command, for a process that ends with it.

    What is alive is frozen at the start and at the end: the collector does not scan the loaded
    libraries during the run, nor sweep them at exit (a fifth of a second with matplotlib).
    """
    gc.freeze()
    code = main()
    gc.freeze()
    return code


def _interrupted() -> int:
    print('wbk_bag: interrupted; outputs not finished were not written', file=sys.stderr)
    return EXIT_INTERRUPTED


def _run(options: RunSettings) -> int:
    for name in ('ray', 'resume'):
        if getattr(options, name) not in (None, False):
            print(f'wbk_bag: --{name} is for a batch (several bags, or a folder of them)',
                  file=sys.stderr)
            return EXIT_REFUSED
    for name in ('report', 'csv'):
        if getattr(options, name) == IN_BAG_FOLDER:
            print(f'wbk_bag: --{name} needs a FILE for one bag', file=sys.stderr)
            return EXIT_REFUSED
    from wbk_ros.bag.run.driver import run_one  # not at start: a batch forks before it loads
    code, line, _ = run_one(options)
    if line:
        print(f'wbk_bag: {line}', file=sys.stderr)
    return code


if __name__ == '__main__':
    sys.exit(command())
