# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch of bags: its tasks run on this machine or on Ray, then the fleet summary.

Bags are independent: one damaged or refused is reported and the others go on.
"""

from pathlib import Path
import sys
from typing import Iterator

from wbk_ros.bag.batch.local_pool import run_local
from wbk_ros.bag.batch.ray_pool import RayMissing, run_on_ray
from wbk_ros.bag.batch.tasks import BagTask, BatchRefused, completed, tasks_of
from wbk_ros.bag.report import fleet
from wbk_ros.bag.run.driver import EXIT_REFUSED
from wbk_ros.bag.run.settings import RunSettings


def run_batch(options: RunSettings) -> int:
    """Run every bag of the batch; write the fleet summary; return the worst exit code."""
    try:
        tasks = tasks_of(options)
    except BatchRefused as error:
        print(f'wbk_bag: {error}', file=sys.stderr)
        return EXIT_REFUSED
    rows = {task.name: completed(task) for task in tasks} if options.resume else {}
    todo = [task for task in tasks if not rows.get(task.name)]
    for task in tasks:
        if rows.get(task.name):
            print(fleet.bag_line(rows[task.name], resumed=True))
    progress = BatchProgress(todo, options.quiet)
    try:
        finished = (_ray_runs(todo, options) if options.ray is not None
                    else run_local(todo, options.jobs))
        for task, row in finished:
            rows[task.name] = row
            progress.done(task)
            print(fleet.bag_line(row), flush=True)
    except BatchRefused as error:
        print(f'wbk_bag: {error}', file=sys.stderr)
        return EXIT_REFUSED
    finally:
        progress.close()
    ordered = [rows[task.name] for task in tasks]
    options.output.mkdir(parents=True, exist_ok=True)
    fleet.write_csv(ordered, options.output / 'summary.csv')
    fleet.write_png(ordered, options.output / 'summary.png')
    return max(row['exit'] for row in ordered)


def _ray_runs(tasks: list, options: RunSettings) -> Iterator[tuple]:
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
