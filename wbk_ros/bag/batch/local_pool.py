# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch on this machine: one process per bag, `--jobs` at once.

Ctrl-C reaches the workers with the parent (one process group): each abandons its bag, leaving
nothing under a final name, no queued bag starts, and the batch ends with the interrupt.

The workers are forked with the parent's objects frozen, so their collectors never touch (and
copy) the parent's pages; where they draw reports, matplotlib is loaded once, before the fork.
"""

from concurrent.futures import as_completed, ProcessPoolExecutor
import gc
import multiprocessing
from typing import Iterator

from wbk_ros.bag.batch.bags import FAILED
from wbk_ros.bag.batch.tasks import run_bag
from wbk_ros.bag.report import fleet
from wbk_ros.bag.report.plotting import pyplot


def run_local(tasks: list, jobs: int) -> Iterator[tuple]:
    """Yield (task, row) as each bag finishes, `jobs` bags at once in processes of their own."""
    if jobs == 1 or len(tasks) <= 1:
        for task in tasks:
            yield task, run_bag(task)
        return
    if any(task.settings.report for task in tasks):
        pyplot()
    context = multiprocessing.get_context('fork')
    with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=context) as pool:
        try:
            futures = _submitted(pool, tasks)
            for future in as_completed(futures):
                task = futures[future]
                try:
                    yield task, future.result()
                except Exception as error:  # noqa: B902 - a worker that died is its bag's row
                    yield task, fleet.failed_row(task.name, task.source,
                                                 f'{FAILED}{type(error).__name__}: {error}')
        except KeyboardInterrupt:
            pool.shutdown(wait=True, cancel_futures=True)
            raise


def _submitted(pool: ProcessPoolExecutor, tasks: list) -> dict:
    """Submit every task (the first submission forks the workers); return {future: task}."""
    gc.freeze()
    try:
        return {pool.submit(run_bag, task): task for task in tasks}
    finally:
        gc.unfreeze()
