# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Where wbk_bag writes, checked before anything is read or touched.

The output bag is written under a temporary name beside OUTPUT and renamed when the run ends
(done or damaged), so OUTPUT is either absent or a whole bag. `--overwrite` removes only a bag
wbk_bag wrote (its metadata.yaml's custom_data holds OUTPUT_MARK) or an empty folder. No output
(the bag, the CSV, the report) may be, contain or lie inside the input, a link to it included.
"""

import os
from pathlib import Path
import shutil
import tempfile
from typing import Optional

from wbk_ros.bag.input.metadata import bag_information, MetadataError

OUTPUT_MARK = 'wbk_bag'
"""The custom_data key of a bag wbk_bag wrote; its value names the tool."""
OUTPUT_MARK_VALUE = 'wbk_ros whole-body kinematics'


class PathRefused(Exception):
    """A path cannot be written as asked; the text says why in one line."""


class OutputFailed(Exception):
    """Writing an output failed (a full disk): the path and the system's reason, one line."""

    def __init__(self, path: Path, error: OSError):
        super().__init__(f'cannot write {path}: {error.strerror or error}')


class OutputPaths:
    """The output bag, CSV and report of one run: checked, staged, then put in place."""

    def __init__(self, input_path: Path, output: Path, csv: Optional[Path],
                 report: Optional[Path], overwrite: bool):
        self.output, self.overwrite = output, overwrite
        source = input_path.resolve()
        self._check_output(source, output.resolve())
        files = [(flag, path) for flag, path in (('--csv', csv), ('--report', report))
                 if path is not None]
        if len(files) == 2 and files[0][1].resolve() == files[1][1].resolve():
            raise PathRefused(f'--csv and --report name the same file {files[0][1]}')
        for flag, path in files:
            if overlaps(path.resolve(), source):
                raise PathRefused(f'{flag} {path} is, or lies inside, the input {input_path}')
            if flag == '--report' and path.suffix.lower() != '.png':
                raise PathRefused(f'--report {path} must end in .png')
            if overlaps(path.resolve(), output.resolve()):
                raise PathRefused(f'{flag} {path} is, or lies inside, the output {output}: '
                                  'name a file beside it')
            self._check_file(path)
        self._staging_dir: Optional[Path] = None
        self._staged_files: dict = {}
        """Final path -> the hidden file beside it that is written until the run ends."""

    def _check_output(self, source: Path, target: Path) -> None:
        if overlaps(target, source):
            raise PathRefused(f'output {self.output} is, contains or lies inside the input; '
                              'choose an OUTPUT beside it')
        if target.exists() or target.is_symlink():
            if not self.overwrite:
                raise PathRefused(f'output {self.output} exists; pass --overwrite to replace it')
            if not (target / 'metadata.yaml').is_file() and not replaceable(target):
                raise PathRefused(f'output {self.output} exists and is not a bag (no '
                                  'metadata.yaml): not removing it')
            if not replaceable(target):
                raise PathRefused(f'output {self.output} is a bag wbk_bag did not write: not '
                                  'removing it')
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

    def staged_file(self, path: Path) -> Path:
        """Return where the CSV or report `path` is written until the run ends (beside it)."""
        handle, staged = tempfile.mkstemp(prefix=f'.{path.name}.', suffix='.wbk_bag',
                                          dir=path.resolve().parent)
        os.close(handle)
        self._staged_files[path] = Path(staged)
        return Path(staged)

    def commit(self) -> None:
        """Put the bag in place of OUTPUT (a previous output bag removed first), then the files."""
        target = self.output.resolve()
        if target.exists() and replaceable(target):
            shutil.rmtree(target)
        os.rename(self._staging_dir / target.name, target)
        for path, staged in self._staged_files.items():
            os.replace(staged, path)
        self._staged_files = {}
        self.abandon()

    def abandon(self) -> None:
        """Remove what is staged (the run did not end)."""
        for staged in self._staged_files.values():
            staged.unlink(missing_ok=True)
        self._staged_files = {}
        if self._staging_dir is not None:
            shutil.rmtree(self._staging_dir, ignore_errors=True)
            self._staging_dir = None


def overlaps(first: Path, second: Path) -> bool:
    """Tell whether resolved paths are the same, or one lies inside the other."""
    return first == second or first in second.parents or second in first.parents


def replaceable(path: Path) -> bool:
    """Tell whether `path` may be removed: a bag wbk_bag wrote, or an empty folder."""
    if not path.is_dir() or path.is_symlink():
        return False
    return written_by_wbk_bag(path) or not any(path.iterdir())


def written_by_wbk_bag(path: Path) -> bool:
    """Tell whether the rosbag2 folder `path` carries wbk_bag's mark in its metadata.yaml."""
    try:
        information = bag_information(path)
        return (information.get('custom_data') or {}).get(OUTPUT_MARK) == OUTPUT_MARK_VALUE
    except (OSError, MetadataError, KeyError, TypeError, AttributeError):
        return False


def _check_writable_folder(folder: Path, asked: Path) -> None:
    if not folder.is_dir():
        raise PathRefused(f'cannot write {asked}: {folder} is not a folder')
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PathRefused(f'cannot write {asked}: {folder} is not writable')
