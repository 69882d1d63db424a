# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""Files installed with the package: config/ in share/wbk_ros, or beside the source tree."""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory

SOURCE_CONFIG = Path(__file__).resolve().parent.parent / 'config'


def config_file(name: str) -> Path:
    """Path of a file in the package's config folder (share/wbk_ros/config when installed)."""
    try:
        installed = Path(get_package_share_directory('wbk_ros')) / 'config' / name
    except (LookupError, OSError):
        return SOURCE_CONFIG / name
    return installed if installed.is_file() else SOURCE_CONFIG / name
