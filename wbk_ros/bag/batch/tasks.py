# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch's tasks: the bags found in the inputs, and running one of them into its folder.

Each bag runs as `wbk_bag BAG -o OUTDIR/<name>/bag` runs alone, on one core (the batch's
processes are its parallelism), its report and CSV beside it in OUTDIR/<name>/. Its
`summary.json`, written last, holds its row of the fleet summary and marks it complete for
`--resume`.
"""

import dataclasses
import json
from pathlib import Path
import time
from typing import NamedTuple

from wbk_ros.bag.output.paths import overlaps
from wbk_ros.bag.report import fleet
from wbk_ros.bag.run.driver import EXIT_REFUSED, run_one
from wbk_ros.bag.run.settings import RunSettings
from wbk_ros.pipeline.ingest.interrupts import interrupted

IN_BAG_FOLDER = Path('<in the bag folder>')
"""--report or --csv without a FILE: in a batch, each bag's goes in its folder."""
FAILED = 'failed: '
"""How the row of a bag whose run raised begins what it said: --resume runs it again."""
BAG_NAME, REPORT_NAME, CSV_NAME, DONE_NAME = 'bag', 'report.png', 'updates.csv', 'summary.json'
"""What a bag's folder holds: the output bag, its report and CSV, its summary row."""


class BagTask(NamedTuple):
    """One bag of a batch: its name, input path, output folder and the batch's settings."""

    name: str
    source: str
    folder: str
    settings: RunSettings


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
        if path.resolve() == output.resolve() or output.resolve() in path.resolve().parents:
            raise BatchRefused(f'OUTDIR {output} is, or lies inside, the input {path}')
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


def tasks_of(options: RunSettings) -> list:
    """Return the batch's tasks, refusing an OUTDIR that holds other things than its outputs."""
    output = options.output
    bags = find_bags(options.inputs, output)
    for _, path in bags:
        if overlaps(output.resolve(), path.resolve()):
            raise BatchRefused(f'OUTDIR {output} is, or lies inside, the input {path}')
    if output.exists() and not output.is_dir():
        raise BatchRefused(f'OUTDIR {output} is a file')
    if (output.exists() and any(output.iterdir()) and not options.resume
            and not options.overwrite):
        raise BatchRefused(f'OUTDIR {output} is not empty: --resume finishes the batch in it, '
                           '--overwrite runs every bag again')
    return [BagTask(name, str(path), str(output / name), options) for name, path in bags]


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


def completed(task: BagTask) -> dict:
    """
    Return the row a previous run left for the bag, or {} where it is to run again.

    Run again: a bag without its row (interrupted, killed) or one that failed (an error, not
    the bag's own refusal or damage).
    """
    try:
        row = json.loads((Path(task.folder) / DONE_NAME).read_text())
    except (OSError, ValueError):
        return {}
    return {} if str(row.get('said', '')).startswith(FAILED) else row
