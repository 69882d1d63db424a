# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
A batch's bags: those found in the inputs, the task of each, and what a previous run left.

Each bag runs into OUTDIR/<name>/: its output bag, its report and CSV, and its `summary.json`,
written last, which holds its row of the fleet summary and marks it complete for `--resume`.
Nothing here loads the bag libraries: the batch starts its summary process before they load.
"""

import json
from pathlib import Path
from typing import NamedTuple

from wbk_ros.bag.output.paths import overlaps
from wbk_ros.bag.run.settings import RunSettings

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
