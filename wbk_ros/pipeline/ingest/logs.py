# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The processor's log outside a node: Python logging, throttled the way rclpy throttles."""

import logging
import time


class ThrottledLog:
    """Logs through a `logging.Logger`; `throttle_duration_sec` holds back repeats of a line."""

    def __init__(self, logger: logging.Logger):
        self._logger = logger
        self._last: dict = {}

    def info(self, message: str, **kwargs) -> None:
        self._log(logging.INFO, message, **kwargs)

    def warning(self, message: str, **kwargs) -> None:
        self._log(logging.WARNING, message, **kwargs)

    def error(self, message: str, **kwargs) -> None:
        self._log(logging.ERROR, message, **kwargs)

    def _log(self, level: int, message: str, throttle_duration_sec: float = 0.0) -> None:
        key = (level, message.split(':', 1)[0])
        now = time.monotonic()
        if throttle_duration_sec and now - self._last.get(key, -1e9) < throttle_duration_sec:
            return
        self._last[key] = now
        self._logger.log(level, message)
