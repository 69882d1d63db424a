# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Entry point of the wbk_node executable.

Only the standard library is imported before main() has set its signal handlers: rclpy and
Pinocchio take a quarter second to import, and a Ctrl-C or SIGTERM then ends quietly with 0.
"""

import argparse
import signal
import sys


class _Stopped(Exception):
    """A SIGINT or SIGTERM arrived before rclpy took over the signals."""


_stopped = []
"""The signal that stopped start-up, once one did: a C extension's import may turn the exception
into another (`ImportError: initialization failed`)."""


def _stop(signum, frame) -> None:
    _stopped.append(signum)
    raise _Stopped()


def parse_args(argv: list, executors: list, default: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='wbk_node', description=__doc__.splitlines()[0])
    parser.add_argument('--executor', choices=executors, default=default,
                        help=f'rclpy executor to spin with (default {default})')
    return parser.parse_args(argv)


def main(args: list = None) -> int:
    """Run wbk_node until Ctrl-C or SIGTERM; exit 1 with one line on a bad start-up."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _stop)
    try:
        return _run(sys.argv if args is None else args)
    except Exception:  # noqa: B902 - whatever a stopped import became
        if _stopped:
            return 0
        raise


def _run(argv: list) -> int:
    """Spin the node; rclpy's signal handlers, installed by init, chain to `_stop`."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.impl.implementation_singleton import rclpy_implementation

    from wbk_ros.core import WbkError
    from wbk_ros.node.executors import DEFAULT_EXECUTOR, EXECUTORS, make_executor
    from wbk_ros.node.executors import spin_until_shutdown
    from wbk_ros.node.node import WbkNode

    options = parse_args(rclpy.utilities.remove_ros_args(argv)[1:], sorted(EXECUTORS),
                         DEFAULT_EXECUTOR)
    rclpy.init(args=argv)
    node = None
    try:
        executor = make_executor(options.executor)
        node = WbkNode(message_info=options.executor != 'events')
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
