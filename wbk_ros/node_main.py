# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Entry point of the wbk_node executable."""

import argparse
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation

from wbk_ros.core import WbkError
from wbk_ros.executors import (
    DEFAULT_EXECUTOR,
    EXECUTORS,
    make_executor,
    spin_until_shutdown,
)
from wbk_ros.node import WbkNode


def parse_args(argv: list) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='wbk_node', description=__doc__)
    parser.add_argument('--executor', choices=sorted(EXECUTORS), default=DEFAULT_EXECUTOR,
                        help=f'rclpy executor to spin with (default {DEFAULT_EXECUTOR})')
    return parser.parse_args(argv)


def main(args: list = None) -> int:
    """Run wbk_node until Ctrl-C or SIGTERM; exit 1 with one line on a bad start-up."""
    argv = sys.argv if args is None else args
    options = parse_args(rclpy.utilities.remove_ros_args(argv)[1:])
    rclpy.init(args=argv)
    node = None
    try:
        executor = make_executor(options.executor)
        node = WbkNode()
        executor.add_node(node)
        spin_until_shutdown(executor)
    except WbkError as error:
        rclpy.logging.get_logger('wbk').fatal(str(error))
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except rclpy_implementation.RCLError:
        if rclpy.ok():
            raise  # a real failure, not a signal that arrived during start-up
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
