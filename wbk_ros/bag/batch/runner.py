# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch of bags: its tasks run on this machine or on Ray, then the fleet summary.

Bags are independent: one damaged or refused is reported and the others go on. Bags are handed
out largest first, so no job is left with a long bag when the others end.
"""

from pathlib import Path
import sys
from typing import Iterator

from wbk_ros.bag.batch.bags import BagTask, BatchRefused, completed, tasks_of
from wbk_ros.bag.batch.summary_process import SummaryProcess
from wbk_ros.bag.report import fleet
from wbk_ros.bag.run.exits import EXIT_REFUSED
from wbk_ros.bag.run.settings import RunSettings


def run_batch(options: RunSettings) -> int:
    """Run every bag of the batch; write the fleet summary; return the worst exit code."""
    try:
        tasks = tasks_of(options)
    except BatchRefused as error:
        print(f'wbk_bag: {error}', file=sys.stderr)
        return EXIT_REFUSED
    rows = {task.name: completed(task) for task in tasks} if options.resume else {}
    todo = longest_first([task for task in tasks if not rows.get(task.name)])
    for task in tasks:
        if rows.get(task.name):
            print(fleet.bag_line(rows[task.name], resumed=True))
    summary = SummaryProcess() if draws_aside(todo, options) else None
    try:
        rows.update(_run_all(todo, options))
    except BaseException as error:
        if summary is not None:
            summary.stop()
        if not isinstance(error, BatchRefused):
            raise
        print(f'wbk_bag: {error}', file=sys.stderr)
        return EXIT_REFUSED
    ordered = [rows[task.name] for task in tasks]
    options.output.mkdir(parents=True, exist_ok=True)
    fleet.write_csv(ordered, options.output / 'summary.csv')
    if summary is None:
        fleet.write_png(ordered, options.output / 'summary.png')
    else:
        summary.write_png(ordered, options.output / 'summary.png')
    return max(row['exit'] for row in ordered)


def _run_all(tasks: list, options: RunSettings) -> dict:
    """Run the bags, a line each as it ends; return {name: row}."""
    rows = {}
    progress = BatchProgress(tasks, options.quiet)
    try:
        for task, row in _runs(tasks, options):
            rows[task.name] = row
            progress.done(task)
            print(fleet.bag_line(row), flush=True)
    finally:
        progress.close()
    return rows


def draws_aside(tasks: list, options: RunSettings) -> bool:
    """
    Tell whether the summary is drawn by a process of its own: bags run in local processes.

    Not where the workers draw reports (they load matplotlib before the fork), nor for one job.
    """
    return (options.ray is None and options.jobs > 1 and len(tasks) > 1
            and not options.report)


def longest_first(tasks: list) -> list:
    """Order the bags largest first."""
    return sorted(tasks, key=lambda task: _size(Path(task.source)), reverse=True)


def _runs(tasks: list, options: RunSettings) -> Iterator[tuple]:
    """Yield (task, row) per bag; the bag libraries load here, after the summary's fork."""
    if options.ray is None:
        from wbk_ros.bag.batch.local_pool import run_local
        yield from run_local(tasks, options.jobs)
        return
    from wbk_ros.bag.batch.ray_pool import RayMissing, run_on_ray
    try:
        yield from run_on_ray(tasks, options.ray, options.jobs)
    except RayMissing as error:
        raise BatchRefused(str(error)) from None


class BatchProgress:
    """One bar over the batch on a terminal: bytes of the bags done, and bags done of all."""

    def __init__(self, tasks: list, quiet: bool):
        self._sizes = {task.name: _size(Path(task.source)) for task in tasks}
        self._count, self._done = len(tasks), 0
        self.bar = None
        if not quiet and tasks and sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=sum(self._sizes.values()), unit='B', unit_scale=True,
                            desc=f'bags 0/{self._count}', file=sys.stderr, leave=False)

    def done(self, task: BagTask) -> None:
        """Count a bag done."""
        self._done += 1
        if self.bar is not None:
            self.bar.set_description(f'bags {self._done}/{self._count}')
            self.bar.update(self._sizes[task.name])

    def close(self) -> None:
        """End the bar."""
        if self.bar is not None:
            self.bar.close()


def _size(path: Path) -> int:
    """Bytes of a bag: its file, or the files of its folder."""
    if path.is_file():
        return path.stat().st_size
    return sum(child.stat().st_size for child in path.rglob('*') if child.is_file())
