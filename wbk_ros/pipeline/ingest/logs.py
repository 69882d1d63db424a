# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
What the processor logs to, and how an input's unexpected error is logged instead of raised.

Live the log is an rclpy logger; offline it is Python logging, throttled the way rclpy throttles.
"""

import functools
import logging
import time
from typing import Callable, Protocol

from wbk_ros.pipeline.ingest.interrupts import interrupted

LOG_THROTTLE = 1.0
"""Seconds between two logs of the same input problem."""


class Log(Protocol):
    """What the processor logs to: an rclpy logger, or the bag tool's."""

    def info(self, message: str, **kwargs) -> None: ...
    def warning(self, message: str, **kwargs) -> None: ...
    def error(self, message: str, **kwargs) -> None: ...


def guarded(method: Callable) -> Callable:
    """Count (`internal_error`) and log an input's unexpected error instead of raising it."""
    @functools.wraps(method)
    def run(self, *args):
        try:
            return method(self, *args)
        except Exception as error:  # noqa: B902 - an input must never stop the node
            if interrupted():
                raise KeyboardInterrupt from None
            self.health.events['internal_error'] += 1
            self.log.error(f'{method.__name__} failed: {error!r}',
                           throttle_duration_sec=LOG_THROTTLE)
    return run


class ThrottledLog:
    """Logs through a `logging.Logger`; `throttle_duration_sec` holds back repeats of a line."""

    def __init__(self, logger: logging.Logger):
        self._logger = logger
        self._last: dict = {}
        self.last_error = ''
        """The last error logged (throttled or not)."""

    def info(self, message: str, **kwargs) -> None:
        self._log(logging.INFO, message, **kwargs)

    def warning(self, message: str, **kwargs) -> None:
        self._log(logging.WARNING, message, **kwargs)

    def error(self, message: str, **kwargs) -> None:
        self.last_error = message
        self._log(logging.ERROR, message, **kwargs)

    def _log(self, level: int, message: str, throttle_duration_sec: float = 0.0) -> None:
        key = (level, message.split(':', 1)[0])
        now = time.monotonic()
        if throttle_duration_sec and now - self._last.get(key, -1e9) < throttle_duration_sec:
            return
        self._last[key] = now
        self._logger.log(level, message)
