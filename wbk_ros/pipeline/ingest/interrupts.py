# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Ctrl-C noted as it arrives, so that it stays an interrupt whatever a library makes of it.

rclpy's pybind11 calls report a KeyboardInterrupt raised inside them as "Unable to convert
function return value"; a C extension's import, as "initialization failed".
"""

import signal

_noted: list = []


def _note(signum, frame) -> None:
    _noted.append(signum)
    raise KeyboardInterrupt


def note_interrupts() -> None:
    """Let SIGINT raise KeyboardInterrupt, as by default, and remember that it came."""
    signal.signal(signal.SIGINT, _note)


def interrupted() -> bool:
    """Tell whether a SIGINT came since note_interrupts."""
    return bool(_noted)
