# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Where wbk_bag writes, checked before anything is read or touched.

The output bag is written under a temporary name beside OUTPUT and renamed when the run ends
(done or damaged), so OUTPUT is either absent or a whole bag; `--overwrite` removes only a
previous output bag (or an empty folder), and nothing that is, contains or lies inside the
input.
"""

import os
from pathlib import Path
import shutil
import tempfile
from typing import Optional


class PathRefused(Exception):
    """A path cannot be written as asked; the text says why in one line."""


class OutputPaths:
    """The output bag, CSV and report of one run: checked, staged, then put in place."""

    def __init__(self, input_path: Path, output: Path, csv: Optional[Path],
                 report: Optional[Path], overwrite: bool):
        self.output, self.overwrite = output, overwrite
        self._check_output(input_path.resolve(), output.resolve())
        files = [path for path in (csv, report) if path is not None]
        if len(files) == 2 and files[0].resolve() == files[1].resolve():
            raise PathRefused(f'--csv and --report name the same file {files[0]}')
        for path in files:
            self._check_file(path)
        self._staging_dir: Optional[Path] = None

    def _check_output(self, source: Path, target: Path) -> None:
        if overlaps(target, source):
            raise PathRefused(f'output {self.output} is, contains or lies inside the input; '
                              'choose an OUTPUT beside it')
        if target.exists() or target.is_symlink():
            if not self.overwrite:
                raise PathRefused(f'output {self.output} exists; pass --overwrite to replace it')
            if not replaceable(target):
                raise PathRefused(f'output {self.output} exists and is not a bag (no '
                                  'metadata.yaml): not removing it')
        _check_writable_folder(target.parent, self.output)

    def _check_file(self, path: Path) -> None:
        if path.exists() and not self.overwrite:
            raise PathRefused(f'{path} exists; pass --overwrite to replace it')
        if path.is_dir():
            raise PathRefused(f'cannot write {path}: it is a folder')
        _check_writable_folder(path.resolve().parent, path)

    def staging(self) -> Path:
        """Return where the bag is written until the run ends (a fresh folder beside OUTPUT)."""
        target = self.output.resolve()
        self._staging_dir = Path(tempfile.mkdtemp(prefix=f'.{target.name}.', suffix='.wbk_bag',
                                                  dir=target.parent))
        return self._staging_dir / target.name

    def commit(self) -> None:
        """Put the written bag in place of OUTPUT (a previous output bag is removed first)."""
        target = self.output.resolve()
        if target.exists() and replaceable(target):
            shutil.rmtree(target)
        os.rename(self._staging_dir / target.name, target)
        self.abandon()

    def abandon(self) -> None:
        """Remove what is staged (the run did not end)."""
        if self._staging_dir is not None:
            shutil.rmtree(self._staging_dir, ignore_errors=True)
            self._staging_dir = None


def overlaps(first: Path, second: Path) -> bool:
    """Tell whether resolved paths are the same, or one lies inside the other."""
    return first == second or first in second.parents or second in first.parents


def replaceable(path: Path) -> bool:
    """Tell whether `path` may be removed: a rosbag2 folder (metadata.yaml), or empty."""
    if not path.is_dir() or path.is_symlink():
        return False
    return (path / 'metadata.yaml').is_file() or not any(path.iterdir())


def _check_writable_folder(folder: Path, asked: Path) -> None:
    if not folder.is_dir():
        raise PathRefused(f'cannot write {asked}: {folder} is not a folder')
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PathRefused(f'cannot write {asked}: {folder} is not writable')
