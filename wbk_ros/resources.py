# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
Files installed with the package: config/ in share/wbk_ros, found the way it was installed.

colcon (a ROS install) registers the share folder in the ament index; pip puts it under the
install prefix the package itself lies in (`<prefix>/lib/pythonX.Y/site-packages/wbk_ros`),
or beside the package with --target; a source tree keeps config/ beside the package.
"""

from pathlib import Path
import sys
from typing import Iterator

from ament_index_python.packages import get_package_share_directory

PACKAGE_DIR = Path(__file__).resolve().parent
SHARE = Path('share') / 'wbk_ros' / 'config'


def config_dirs() -> Iterator[Path]:
    """Yield the folders that may hold the package's config files, most specific first."""
    try:
        yield Path(get_package_share_directory('wbk_ros')) / 'config'
    except (LookupError, OSError, ValueError):
        pass
    if len(PACKAGE_DIR.parents) > 3:
        yield PACKAGE_DIR.parents[3] / SHARE
    yield PACKAGE_DIR.parent / SHARE
    yield Path(sys.prefix) / SHARE
    yield PACKAGE_DIR.parent / 'config'


def config_file(name: str) -> Path:
    """Path of a file of the package's config folder, wherever the install put it."""
    for folder in config_dirs():
        if (folder / name).is_file():
            return folder / name
    raise FileNotFoundError(f'config/{name} of wbk_ros is not installed (looked in '
                            f'{", ".join(str(folder) for folder in config_dirs())})')
