# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The fleet summary's plot drawn in a process of its own, forked before the bag libraries load.

matplotlib takes about as long to load as the pipeline's libraries; forked first, this process
loads it on the core the parent's imports leave idle, then waits for the rows. The plot, and any
error writing it, are the ones `fleet.write_png` gives in the parent.
"""

import multiprocessing
from pathlib import Path
import signal

from wbk_ros.bag.report import fleet


class SummaryProcess:
    """A forked process that loads matplotlib now and draws the fleet summary when given rows."""

    def __init__(self):
        context = multiprocessing.get_context('fork')
        self._connection, child_end = context.Pipe()
        self._process = context.Process(target=_draw_when_given, args=(child_end,),
                                        name='wbk_bag summary', daemon=True)
        self._process.start()
        child_end.close()

    def write_png(self, rows: list, path: Path) -> None:
        """Draw the rows into `path`; raise what drawing raised (OSError for a full disk)."""
        try:
            self._connection.send((rows, str(path)))
            error = self._connection.recv()
        except (EOFError, OSError):
            error = None
            fleet.write_png(rows, path)
        finally:
            self.stop()
        if error is not None:
            raise error

    def stop(self) -> None:
        """End the process (Ctrl-C, a refused batch, or the plot written)."""
        self._connection.close()
        if self._process.is_alive():
            self._process.terminate()
        self._process.join()


def _draw_when_given(connection) -> None:
    """Load matplotlib, wait for (rows, path), draw, send back None or the exception raised."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent ends it on Ctrl-C, silently
    from wbk_ros.bag.report.plotting import pyplot
    pyplot()
    try:
        rows, path = connection.recv()
    except EOFError:
        return
    try:
        fleet.write_png(rows, Path(path))
        connection.send(None)
    except Exception as error:  # noqa: B902 - the parent raises it as its own write would
        connection.send(error)
