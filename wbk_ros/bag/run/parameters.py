# Copyright 2026 wbk_ros developers
# SPDX-License-Identifier: Apache-2.0
"""
The node's parameters for wbk_bag: a ROS params file and `-p NAME:=VALUE`, as in ros2.

A params file is read by rclpy's own reader (nested names flattened, `ros__parameters`
required), from the entries that name this node.
"""

from pathlib import Path

from rclpy.parameter import parameter_dict_from_yaml_file, parameter_value_to_python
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
    """Read the parameters of every entry that names this node, the wildcard `/**` first."""
    try:
        document = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError(f'params file {path}: {error}') from None
    keys = NODE_KEYS + (f'{namespace.rstrip("/")}/wbk',) if namespace else NODE_KEYS
    entries = [key for key in keys if isinstance(document, dict) and key in document]
    if not entries:
        return {}
    try:
        parameters = parameter_dict_from_yaml_file(str(path), target_nodes=entries)
    except (RuntimeError, OSError, yaml.YAMLError) as error:
        raise ConfigError(f'params file {path}: {str(error).strip()}') from None
    return {name: parameter_value_to_python(message.value)
            for name, message in parameters.items()}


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
