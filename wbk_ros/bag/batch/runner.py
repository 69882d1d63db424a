# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch of bags: found in the inputs, run one per process (or per Ray task), summarized.

Each bag runs as `wbk_bag BAG -o OUTDIR/<name>/bag` runs alone, on one core (the batch's
processes are its parallelism), its report and CSV beside it in OUTDIR/<name>/. Its
`summary.json`, written last, holds its row of the fleet summary and marks it complete for
`--resume`. Bags are independent: one damaged or refused is reported and the others go on.
"""

import argparse
from concurrent.futures import as_completed, ProcessPoolExecutor
import json
import multiprocessing
from pathlib import Path
import sys
import time
from typing import Iterator, NamedTuple

from wbk_ros.bag.report import fleet
from wbk_ros.bag.run.driver import EXIT_REFUSED, run_one

IN_BAG_FOLDER = Path('<in the bag folder>')
"""--report or --csv without a FILE: in a batch, each bag's goes in its folder."""
BAG_NAME, REPORT_NAME, CSV_NAME, DONE_NAME = 'bag', 'report.png', 'updates.csv', 'summary.json'
"""What a bag's folder holds: the output bag, its report and CSV, its summary row."""


class BagTask(NamedTuple):
    """One bag of a batch: its name, input path, output folder and the run's options."""

    name: str
    source: str
    folder: str
    options: dict


class BatchRefused(Exception):
    """The batch cannot start; the text says why in one line."""


def is_bag(path: Path) -> bool:
    """Tell whether a path is one bag: a .mcap file, or a folder of metadata.yaml or bag files."""
    if path.is_file():
        return path.suffix == '.mcap'
    return path.is_dir() and ((path / 'metadata.yaml').is_file() or any(
        child.suffix in ('.mcap', '.db3') and child.is_file() for child in path.iterdir()))


def is_batch(inputs: list) -> bool:
    """Tell whether the inputs are a batch: several, or one folder that holds bags."""
    return len(inputs) > 1 or (inputs[0].is_dir() and not is_bag(inputs[0]))


def find_bags(inputs: list, output: Path) -> list:
    """Return (name, path) of every bag in the inputs, folders searched, OUTDIR left out."""
    found: list = []
    for path in inputs:
        if not path.exists():
            raise BatchRefused(f'{path} does not exist')
        _collect(path, output.resolve(), found)
    names: dict = {}
    for name, path in found:
        names.setdefault(name, []).append(str(path))
    twice = {name: paths for name, paths in names.items() if len(paths) > 1}
    if twice:
        name, paths = next(iter(twice.items()))
        raise BatchRefused(f'two bags are named {name} ({", ".join(paths)}): their outputs '
                           'would share OUTDIR/' + name)
    if not found:
        raise BatchRefused(f'no bag (a metadata.yaml or .mcap) in {", ".join(map(str, inputs))}')
    return found


def _collect(path: Path, output: Path, found: list) -> None:
    resolved = path.resolve()
    if resolved == output or output in resolved.parents:
        return
    if is_bag(path):
        found.append((path.stem if path.is_file() else resolved.name, path))
    elif path.is_dir():
        for child in sorted(path.iterdir()):
            if child.is_dir() or child.suffix == '.mcap':
                _collect(child, output, found)


def tasks_of(options: argparse.Namespace) -> list:
    """Return the batch's tasks, refusing an OUTDIR that holds other things than its outputs."""
    output = options.output
    bags = find_bags(options.inputs, output)
    for _, path in bags:
        resolved = path.resolve()
        if resolved == output.resolve() or resolved in output.resolve().parents:
            raise BatchRefused(f'OUTDIR {output} lies inside the input bag {path}')
    if output.exists() and not output.is_dir():
        raise BatchRefused(f'OUTDIR {output} is a file')
    if (output.exists() and any(output.iterdir()) and not options.resume
            and not options.overwrite):
        raise BatchRefused(f'OUTDIR {output} is not empty: --resume finishes the batch in it, '
                           '--overwrite runs every bag again')
    shared = {key: value for key, value in vars(options).items()
              if key not in ('inputs', 'input', 'output', 'ray', 'resume')}
    return [BagTask(name, str(path), str(output / name), shared) for name, path in bags]


def run_bag(task: BagTask) -> dict:
    """Run one bag of a batch into its folder; return (and keep) its summary row."""
    folder = Path(task.folder)
    folder.mkdir(parents=True, exist_ok=True)
    done = folder / DONE_NAME
    done.unlink(missing_ok=True)
    options = argparse.Namespace(**task.options)
    options.input, options.output = Path(task.source), folder / BAG_NAME
    options.report = folder / REPORT_NAME if options.report else None
    options.csv = folder / CSV_NAME if options.csv else None
    options.jobs, options.quiet, options.overwrite, options.tally = 1, True, True, True
    started = time.perf_counter()
    try:
        code, line, run = run_one(options)
    except Exception as error:  # noqa: B902 - one bag's failure is its row; the batch goes on
        code, line, run = EXIT_REFUSED, f'failed: {type(error).__name__}: {error}', None
    row = fleet.summary_row(task.name, task.source, code, line, run,
                            time.perf_counter() - started)
    staged = done.with_suffix('.json.part')
    staged.write_text(json.dumps(row))
    staged.replace(done)
    return row


def completed(task: BagTask) -> dict:
    """Return the row a previous run left for the bag, or {} if its outputs are not complete."""
    try:
        return json.loads((Path(task.folder) / DONE_NAME).read_text())
    except (OSError, ValueError):
        return {}


def run_local(tasks: list, jobs: int) -> Iterator[tuple]:
    """Yield (task, row) as each bag finishes, `jobs` bags at once in processes of their own."""
    if jobs == 1 or len(tasks) == 1:
        for task in tasks:
            yield task, run_bag(task)
        return
    context = multiprocessing.get_context('fork')
    with ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=context) as pool:
        futures = {pool.submit(run_bag, task): task for task in tasks}
        for future in as_completed(futures):
            task = futures[future]
            try:
                yield task, future.result()
            except Exception as error:  # noqa: B902 - a worker that died is its bag's row
                yield task, fleet.failed_row(task.name, task.source, f'{type(error).__name__}: '
                                             f'{error}')


def run_batch(options: argparse.Namespace) -> int:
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


def _ray_runs(tasks: list, options: argparse.Namespace) -> Iterator[tuple]:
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
