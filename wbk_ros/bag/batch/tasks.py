# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch's task: one bag run into its folder.

Each bag runs as `wbk_bag BAG -o OUTDIR/<name>/bag` runs alone, on one core (the batch's
processes are its parallelism), its report and CSV beside it in OUTDIR/<name>/.
"""

import dataclasses
import json
from pathlib import Path
import time

from wbk_ros.bag.batch.bags import (
    BAG_NAME, BagTask, CSV_NAME, DONE_NAME, FAILED, REPORT_NAME)
from wbk_ros.bag.report import fleet
from wbk_ros.bag.run.driver import run_one
from wbk_ros.bag.run.exits import EXIT_REFUSED
from wbk_ros.pipeline.ingest.interrupts import interrupted


def run_bag(task: BagTask) -> dict:
    """Run one bag of a batch into its folder; return (and keep) its summary row."""
    folder = Path(task.folder)
    folder.mkdir(parents=True, exist_ok=True)
    done = folder / DONE_NAME
    done.unlink(missing_ok=True)
    settings = task.settings
    options = dataclasses.replace(
        settings, inputs=(Path(task.source),), output=folder / BAG_NAME,
        report=folder / REPORT_NAME if settings.report else None,
        csv=folder / CSV_NAME if settings.csv else None, jobs=1, quiet=True, overwrite=True,
        tally=True, batch=False, ray=None, resume=False)
    started = time.perf_counter()
    try:
        code, line, run = run_one(options)
    except Exception as error:  # noqa: B902 - one bag's failure is its row; the batch goes on
        if interrupted():
            raise KeyboardInterrupt from None
        code, line, run = EXIT_REFUSED, f'{FAILED}{type(error).__name__}: {error}', None
    row = fleet.summary_row(task.name, task.source, code, line, run,
                            time.perf_counter() - started)
    staged = done.with_suffix('.json.part')
    staged.write_text(json.dumps(row))
    staged.replace(done)
    return row
