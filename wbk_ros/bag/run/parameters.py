# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""The node's parameters for wbk_bag: a ROS params file and `-p NAME:=VALUE`, as in ros2."""

from pathlib import Path

from wbk_ros.core import ConfigError
import yaml

NODE_KEYS = ('/**', 'wbk', '/wbk', '/**/wbk')
"""Params-file entries that apply to the node: any node, or one named wbk (in any namespace)."""
RCLPY_PARAMETERS = ('use_sim_time',)
RCLPY_PREFIXES = ('qos_overrides.',)


def is_rclpy_parameter(name: str) -> bool:
    """Tell whether `name` is one of rclpy's own parameters, which no node spec declares."""
    return name in RCLPY_PARAMETERS or name.startswith(RCLPY_PREFIXES)


def from_params_file(path: Path, namespace: str = '') -> dict:
    """Read the `ros__parameters` of every entry that names this node, in file order."""
    try:
        document = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError(f'params file {path}: {error}') from None
    keys = NODE_KEYS + (f'{namespace.rstrip("/")}/wbk',) if namespace else NODE_KEYS
    values = {}
    for key, entry in document.items() if isinstance(document, dict) else ():
        if key in keys and isinstance(entry, dict):
            values.update(entry.get('ros__parameters') or {})
    return values


def from_assignments(assignments: list) -> dict:
    """Parse `NAME:=VALUE` assignments; VALUE is YAML, as on the ros2 command line."""
    values = {}
    for assignment in assignments:
        name, separator, text = assignment.partition(':=')
        if not separator or not name:
            raise ConfigError(f'-p takes NAME:=VALUE, got "{assignment}"')
        try:
            values[name] = yaml.safe_load(text) if text else ''
        except yaml.YAMLError:
            values[name] = text
    return values
